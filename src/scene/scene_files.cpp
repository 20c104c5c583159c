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

Scene loadGltf(const std::filesystem::path& file, LoadWarnings* warnings) {
  const std::string bytes = readSceneFile(file);
  std::string baseDir = file.parent_path().string();
  if (baseDir.empty()) baseDir = ".";
  return parseGltf({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, file.string(), baseDir, warnings);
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
