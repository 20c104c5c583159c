// Wavefront OBJ/MTL loading through tinyobjloader (Debian's libtinyobjloader-dev, compiled in here).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "image/image_decode.h"
#include "rtwave/image/image_io.h"
#include "scene/mesh_utils.h"

namespace rtwave {

namespace {

// Calls `visit(offset, row, line)` for each line of OBJ text, split as tinyobjloader splits it (at
// "\n", "\r\n" and a lone "\r"): `row` is the line from its first character that is not a space or a
// tab, at byte `offset` of `text`; `line` counts from 1. Stops when `visit` returns true.
template <typename Visit>
void forEachLine(std::string_view text, Visit&& visit) {
  size_t line = 1;
  for (size_t at = 0; at < text.size(); ++line) {
    const size_t end = std::min(text.find_first_of("\r\n", at), text.size());
    const size_t start = std::min(text.find_first_not_of(" \t", at), end);
    if (visit(start, text.substr(start, end - start), line)) return;
    at = end + (text.compare(end, 2, "\r\n") == 0 ? 2 : 1);
  }
}

// True when `row` is a statement `keyword` (followed by a space or a tab).
bool isStatement(std::string_view row, std::string_view keyword) {
  return row.size() > keyword.size() && row.compare(0, keyword.size(), keyword) == 0 &&
         (row[keyword.size()] == ' ' || row[keyword.size()] == '\t');
}

// The line of the `k`-th (0-based) statement `keyword` ("v", "vn", "vt") in OBJ text; 0 if none.
size_t lineOfStatement(std::string_view text, std::string_view keyword, size_t k) {
  size_t seen = 0, found = 0;
  forEachLine(text, [&](size_t, std::string_view row, size_t line) {
    if (isStatement(row, keyword) && seen++ == k) found = line;
    return found != 0;
  });
  return found;
}

// Every coordinate of `values` (groups of `width`) must be finite: a NaN or an overflowing number
// ("v 1e40 0 0") is an error naming the line, as the glTF loader rejects non-finite attributes.
void requireFinite(const std::vector<tinyobj::real_t>& values, size_t width, std::string_view keyword,
                   std::string_view text, const std::string& name) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) continue;
    const size_t line = lineOfStatement(text, keyword, i / width);
    throw SceneError(name + (line ? ":" + std::to_string(line) : "") + ": " + std::string(keyword) + " " +
                     std::to_string(i / width + 1) + " has a coordinate that is not a finite float");
  }
}

void requireFinite(const tinyobj::material_t& m, const std::string& name) {
  const float values[] = {m.diffuse[0],  m.diffuse[1],  m.diffuse[2],  m.emission[0], m.emission[1],
                          m.emission[2], m.specular[0], m.specular[1], m.specular[2], m.dissolve};
  for (float v : values)
    if (!std::isfinite(v)) throw SceneError(name + ": material \"" + m.name + "\" has a Kd, Ke, Ks or d value that is not finite");
}

// `text` with its vertex-weight (`vw`) statements turned into comments, line numbers kept. rtwave has
// no use for skin weights, and tinyobjloader converts a joint id to int without a range check
// (undefined for "vw 0 3e10 1": found by fuzz_obj).
std::string withoutVertexWeights(std::string_view text) {
  std::string out(text);
  forEachLine(text, [&](size_t offset, std::string_view row, size_t) {
    if (isStatement(row, "vw")) out[offset] = '#';
    return false;
  });
  return out;
}

// `textureDir` empty: texture maps cannot be loaded (the OBJ came as text).
Scene buildObjScene(std::string_view text, tinyobj::MaterialReader& materialReader, const std::string& name,
                    const std::filesystem::path& textureDir, LoadWarnings* warnings) {
  if (text.size() >= 2 && ((uint8_t(text[0]) == 0xFE && uint8_t(text[1]) == 0xFF) || (uint8_t(text[0]) == 0xFF && uint8_t(text[1]) == 0xFE)))
    throw SceneError(name + ": the file is UTF-16 text; rtwave reads OBJ files as ASCII or UTF-8 (save it as UTF-8)");
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  std::istringstream in{withoutVertexWeights(text)};
  bool ok = false;
  try {
    ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &materialReader, true, false);
  } catch (const std::exception& e) {
    throw SceneError(name + ": malformed OBJ (" + e.what() + ")");
  }
  if (!ok) {
    while (!err.empty() && err.back() == '\n') err.pop_back();
    throw SceneError(name + ": " + (err.empty() ? "not a valid OBJ file" : err));
  }
  while (!warn.empty() && warn.back() == '\n') warn.pop_back();
  if (warnings != nullptr && !warn.empty()) warnings->messages.push_back(name + ": " + warn);
  requireFinite(attrib.vertices, 3, "v", text, name);
  requireFinite(attrib.normals, 3, "vn", text, name);
  requireFinite(attrib.texcoords, 2, "vt", text, name);

  Scene scene;
  scene.name = std::filesystem::path(name).stem().string();
  std::map<std::string, int32_t> textureByPath;
  ImageBudget imageBudget;  // what all of the file's textures may decode to
  for (const tinyobj::material_t& m : materials) {
    requireFinite(m, name);
    Material out;
    out.name = m.name;
    out.baseColorFactor = {m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve};
    out.emissive = {m.emission[0], m.emission[1], m.emission[2]};
    // Ks -> the specular layer's weight (its mean), Ns (Phong exponent) -> GGX roughness through the
    // usual match of Beckmann/Phong lobes: alpha = sqrt(2 / (Ns + 2)), roughness = sqrt(alpha).
    out.specular = std::clamp((m.specular[0] + m.specular[1] + m.specular[2]) / 3.0f, 0.0f, 1.0f);
    const float ns = std::isfinite(m.shininess) ? std::max(m.shininess, 0.0f) : 0.0f;
    out.roughness = std::sqrt(std::sqrt(2.0f / (ns + 2.0f)));
    if (m.dissolve < 1.0f) out.alphaMode = AlphaMode::Blend;
    if (!m.diffuse_texname.empty()) {
      // MTL files written on Windows use backslashes; texture paths are relative to the OBJ.
      std::string relative = m.diffuse_texname;
      std::replace(relative.begin(), relative.end(), '\\', '/');
      const std::filesystem::path texPath = textureDir / relative;
      auto it = textureByPath.find(texPath.string());
      if (it == textureByPath.end()) {
        std::error_code exists;
        if (textureDir.empty() || !std::filesystem::is_regular_file(texPath, exists)) {
          // MTL texture paths are often not portable: a missing one leaves the material untextured.
          if (warnings != nullptr)
            warnings->messages.push_back(name + ": material \"" + m.name + "\": texture " +
                                         (textureDir.empty() ? relative : texPath.string()) +
                                         " not found; using the diffuse colour");
          scene.materials.push_back(std::move(out));
          continue;
        }
        Texture tex = loadTextureFile(texPath, "material \"" + m.name + "\" of " + name, imageBudget);
        it = textureByPath.emplace(texPath.string(), int32_t(scene.textures.size())).first;
        scene.textures.push_back(std::move(tex));
      }
      out.baseColorTexture.index = it->second;
    }
    scene.materials.push_back(std::move(out));
  }
  const uint32_t defaultMaterial = uint32_t(scene.materials.size());
  bool needDefault = false;

  Mesh mesh;
  mesh.name = scene.name;
  const size_t vertexCount = attrib.vertices.size() / 3;
  const size_t normalCount = attrib.normals.size() / 3;
  const size_t uvCount = attrib.texcoords.size() / 2;
  bool hasNormals = normalCount > 0, hasUvs = uvCount > 0;
  std::map<std::tuple<int, int, int>, uint32_t> unique;
  for (const tinyobj::shape_t& shape : shapes) {
    const auto& ids = shape.mesh.indices;
    if (ids.size() % 3 != 0) throw SceneError(name + ": shape \"" + shape.name + "\" did not triangulate");
    for (size_t i = 0; i < ids.size(); ++i) {
      const tinyobj::index_t& idx = ids[i];
      if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= vertexCount ||
          (idx.normal_index >= 0 && size_t(idx.normal_index) >= normalCount) ||
          (idx.texcoord_index >= 0 && size_t(idx.texcoord_index) >= uvCount))
        throw SceneError(name + ": shape \"" + shape.name + "\" face " + std::to_string(i / 3) +
                         " refers to a vertex, normal or texture coordinate that does not exist");
      if (idx.normal_index < 0) hasNormals = false;
      auto key = std::make_tuple(idx.vertex_index, idx.normal_index, idx.texcoord_index);
      auto [it, inserted] = unique.emplace(key, uint32_t(mesh.positions.size()));
      if (inserted) {
        const float* v = &attrib.vertices[3 * size_t(idx.vertex_index)];
        mesh.positions.push_back({v[0], v[1], v[2]});
        if (idx.normal_index >= 0) {
          const float* n = &attrib.normals[3 * size_t(idx.normal_index)];
          mesh.normals.push_back({n[0], n[1], n[2]});
        } else {
          mesh.normals.push_back({0, 0, 0});
        }
        if (idx.texcoord_index >= 0) {
          const float* t = &attrib.texcoords[2 * size_t(idx.texcoord_index)];
          mesh.uvs.push_back({t[0], t[1]});
        } else {
          mesh.uvs.push_back({0, 0});
        }
      }
      mesh.indices.push_back(it->second);
    }
    for (int materialId : shape.mesh.material_ids) {
      if (materialId < 0 || size_t(materialId) >= defaultMaterial) {
        needDefault = true;
        mesh.triangleMaterial.push_back(defaultMaterial);
      } else {
        mesh.triangleMaterial.push_back(uint32_t(materialId));
      }
    }
  }
  if (mesh.indices.empty()) {
    const bool pointsOrLines = std::any_of(shapes.begin(), shapes.end(), [](const tinyobj::shape_t& shape) {
      return !shape.points.indices.empty() || !shape.lines.indices.empty();
    });
    if (pointsOrLines) throw SceneError(name + ": no faces, only points or lines (rtwave traces triangles)");
    throw SceneError(name + ": no faces (" + std::to_string(attrib.vertices.size() / 3) + " vertices, no f lines)");
  }
  if (!hasNormals) mesh.normals = computeVertexNormals(mesh);
  if (!hasUvs) mesh.uvs.clear();
  if (needDefault) {
    Material m;
    m.name = "default";
    m.baseColorFactor = {0.8f, 0.8f, 0.8f, 1.0f};
    scene.materials.push_back(m);
  }
  scene.meshes.push_back(std::move(mesh));
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  refuseOutOfRangeCoordinates(scene, name);
  scene.camera = defaultCameraFor(scene);
  scene.cameraFramesBounds = true;
  return scene;
}

}  // namespace

Scene loadObj(const std::filesystem::path& file, LoadWarnings* warnings) {
  const std::string text = readSceneFile(file);
  std::filesystem::path dir = file.parent_path();
  if (dir.empty()) dir = ".";
  tinyobj::MaterialFileReader materials(dir.string() + "/");
  return buildObjScene(text, materials, file.string(), dir, warnings);
}

Scene loadObjFromMemory(std::string_view obj, std::string_view mtl, const std::string& name, LoadWarnings* warnings) {
  std::istringstream mtlStream{std::string(mtl)};
  tinyobj::MaterialStreamReader materials(mtlStream);
  return buildObjScene(obj, materials, name, {}, warnings);
}

}  // namespace rtwave
