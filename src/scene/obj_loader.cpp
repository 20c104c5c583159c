// Wavefront OBJ/MTL loading through tinyobjloader (Debian's libtinyobjloader-dev).
#include <tiny_obj_loader.h>

#include <algorithm>
#include <map>
#include <tuple>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "scene/image_io.h"
#include "scene/mesh_utils.h"

namespace rtwave {

Scene loadObj(const std::filesystem::path& file, LoadWarnings* warnings) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw SceneError(name + ": no such file");
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  config.mtl_search_path = file.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(name, config)) {
    std::string err = reader.Error();
    while (!err.empty() && err.back() == '\n') err.pop_back();
    throw SceneError(name + ": " + (err.empty() ? "not a valid OBJ file" : err));
  }
  if (warnings != nullptr && !reader.Warning().empty()) warnings->messages.push_back(name + ": " + reader.Warning());
  const tinyobj::attrib_t& attrib = reader.GetAttrib();

  Scene scene;
  scene.name = file.stem().string();
  std::map<std::string, int32_t> textureByPath;
  for (const tinyobj::material_t& m : reader.GetMaterials()) {
    Material out;
    out.name = m.name;
    out.baseColorFactor = {m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve};
    out.emissive = {m.emission[0], m.emission[1], m.emission[2]};
    if (m.dissolve < 1.0f) out.alphaMode = AlphaMode::Blend;
    if (!m.diffuse_texname.empty()) {
      // MTL files written on Windows use backslashes; texture paths are relative to the OBJ.
      std::string relative = m.diffuse_texname;
      std::replace(relative.begin(), relative.end(), '\\', '/');
      const std::filesystem::path texPath = file.parent_path() / relative;
      auto it = textureByPath.find(texPath.string());
      if (it == textureByPath.end()) {
        std::error_code exists;
        if (!std::filesystem::is_regular_file(texPath, exists)) {
          // MTL texture paths are often not portable: a missing one leaves the material untextured.
          if (warnings != nullptr)
            warnings->messages.push_back(name + ": material \"" + m.name + "\": texture " + texPath.string() +
                                         " not found; using the diffuse colour");
          scene.materials.push_back(std::move(out));
          continue;
        }
        Texture tex = loadTextureFile(texPath, "material \"" + m.name + "\" of " + name);
        it = textureByPath.emplace(texPath.string(), int32_t(scene.textures.size())).first;
        scene.textures.push_back(std::move(tex));
      }
      out.baseColorTexture = it->second;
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
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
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
  if (mesh.indices.empty()) throw SceneError(name + ": no faces");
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
  scene.camera = defaultCameraFor(scene);
  return scene;
}

}  // namespace rtwave
