#include "scene/mesh_utils.h"

namespace rtwave {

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

}  // namespace rtwave
