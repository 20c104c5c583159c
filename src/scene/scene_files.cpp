// Everything that reads scene files from disk: the native build's loaders by path. The browser build
// has no file system and loads scenes from bytes (loadGltfFromMemory) instead.
#include <fstream>
#include <iterator>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "scene/gltf_loader.h"
#include "scene/mesh_utils.h"

namespace rtwave {

std::string readSceneFile(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw SceneError(name + ": no such file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(name + ": cannot be read");
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw SceneError(name + ": cannot be read");
  return bytes;
}

namespace {

// A glTF's external buffer or image, already resolved against the glTF's folder.
bool readExternalFile(const std::string& path, std::vector<unsigned char>& out, std::string& why) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return why = "does not exist", false;
  if (std::filesystem::is_directory(status)) return why = "is a directory, not a file", false;
  if (!std::filesystem::is_regular_file(status)) return why = "is not a regular file", false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return why = "cannot be opened", false;
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) return why = "cannot be read", false;
  return true;
}

}  // namespace

Scene loadGltf(const std::filesystem::path& file, LoadWarnings* warnings) {
  const std::string bytes = readSceneFile(file);
  std::string baseDir = file.parent_path().string();
  if (baseDir.empty()) baseDir = ".";
  return parseGltf({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, file.string(), baseDir, readExternalFile,
                   warnings);
}

Scene loadScene(std::string_view nameOrPath, LoadWarnings* warnings) {
  if (isProceduralScene(nameOrPath)) return makeProceduralScene(nameOrPath);
  const std::filesystem::path path(nameOrPath);
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".gltf" || ext == ".glb") return loadGltf(path, warnings);
  if (ext == ".obj") return loadObj(path, warnings);
  return makeProceduralScene(nameOrPath);  // throws the "unknown scene" message
}

}  // namespace rtwave
