#include "scene/mesh_utils.h"

#include <fstream>
#include <iterator>

#include "rtwave/error.h"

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

std::vector<Vec3> computeVertexNormals(const Mesh& mesh) {
  std::vector<Vec3> sum(mesh.positions.size(), Vec3{0, 0, 0});
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    // The cross product's length is twice the area: the weighting comes for free.
    const Vec3 n = cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    sum[a] = sum[a] + n;
    sum[b] = sum[b] + n;
    sum[c] = sum[c] + n;
  }
  for (Vec3& n : sum) {
    const float len = length(n);
    n = len > 0 ? n / len : Vec3{0, 1, 0};
  }
  return sum;
}

Camera defaultCameraFor(const Scene& scene) {
  const Aabb bounds = scene.worldBounds();
  Camera camera;
  if (bounds.empty()) return camera;
  const Vec3 centre = bounds.center();
  const float radius = std::max(0.5f * length(bounds.extent()), 1e-3f);
  camera.fovYDegrees = 45.0f;
  // Far enough that the bounding sphere fits the vertical field of view.
  const float distance = radius / std::sin(camera.fovYDegrees * 0.5f * 3.14159265f / 180.0f);
  camera.target = centre;
  camera.eye = centre + normalize(Vec3{0.6f, 0.45f, 1.0f}) * distance;
  camera.up = {0, 1, 0};
  return camera;
}

Scene flattenInstances(const Scene& scene) {
  Scene out;
  out.name = scene.name + " (flattened)";
  out.materials = scene.materials;
  out.textures = scene.textures;
  out.sun = scene.sun;
  out.environment = scene.environment;
  out.lights = scene.lights;
  out.camera = scene.camera;
  Mesh mesh;
  mesh.name = out.name;
  bool anyColors = false;
  for (const Instance& inst : scene.instances) anyColors = anyColors || !scene.meshes[inst.mesh].colors.empty();
  for (const Instance& inst : scene.instances) {
    const Mesh& m = scene.meshes[inst.mesh];
    const uint32_t base = uint32_t(mesh.positions.size());
    // Normals go through the inverse transpose: the transpose of the inverse's 3x3 part.
    const Mat3x4 inv = inst.objectToWorld.inverse();
    for (size_t v = 0; v < m.positions.size(); ++v) {
      mesh.positions.push_back(inst.objectToWorld.transformPoint(m.positions[v]));
      if (!m.normals.empty()) {
        const Vec3 n = m.normals[v];
        const Vec3 w{inv.m[0][0] * n.x + inv.m[1][0] * n.y + inv.m[2][0] * n.z,
                     inv.m[0][1] * n.x + inv.m[1][1] * n.y + inv.m[2][1] * n.z,
                     inv.m[0][2] * n.x + inv.m[1][2] * n.y + inv.m[2][2] * n.z};
        mesh.normals.push_back(normalize(w));
      }
      mesh.uvs.push_back(m.uvs.empty() ? Vec2{} : m.uvs[v]);
      if (anyColors) mesh.colors.push_back(m.colors.empty() ? Vec4{1, 1, 1, 1} : m.colors[v]);
    }
    for (uint32_t i : m.indices) mesh.indices.push_back(base + i);
    mesh.triangleMaterial.insert(mesh.triangleMaterial.end(), m.triangleMaterial.begin(), m.triangleMaterial.end());
  }
  if (mesh.normals.size() != mesh.positions.size()) mesh.normals = computeVertexNormals(mesh);
  out.meshes.push_back(std::move(mesh));
  out.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  return out;
}

}  // namespace rtwave
