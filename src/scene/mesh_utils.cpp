#include "scene/mesh_utils.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

#include "rtwave/error.h"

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

std::vector<Vec4> computeVertexTangents(const Mesh& mesh) {
  const size_t n = mesh.positions.size();
  std::vector<Vec3> tan(n, Vec3{0, 0, 0}), bitan(n, Vec3{0, 0, 0});
  if (mesh.uvs.size() == n) {
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
      const Vec3 e1 = mesh.positions[i1] - mesh.positions[i0], e2 = mesh.positions[i2] - mesh.positions[i0];
      const float du1 = mesh.uvs[i1].x - mesh.uvs[i0].x, dv1 = mesh.uvs[i1].y - mesh.uvs[i0].y;
      const float du2 = mesh.uvs[i2].x - mesh.uvs[i0].x, dv2 = mesh.uvs[i2].y - mesh.uvs[i0].y;
      const float det = du1 * dv2 - du2 * dv1;
      if (!(std::abs(det) > 1e-20f)) continue;
      // Area-weighted: the unnormalized gradients scale with the triangle.
      const Vec3 tu = (e1 * dv2 - e2 * dv1) * (1.0f / det), tv = (e2 * du1 - e1 * du2) * (1.0f / det);
      for (uint32_t i : {i0, i1, i2}) {
        tan[i] = tan[i] + tu;
        bitan[i] = bitan[i] + tv;
      }
    }
  }
  std::vector<Vec4> out(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 nrm = i < mesh.normals.size() ? mesh.normals[i] : Vec3{0, 1, 0};
    Vec3 t = tan[i] - nrm * dot(nrm, tan[i]);  // Gram-Schmidt against the normal
    if (!(length(t) > 1e-12f) || !isFinite(t)) t = cross(nrm, std::abs(nrm.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
    t = normalize(t);
    const float w = dot(cross(nrm, t), bitan[i]) < 0 ? -1.0f : 1.0f;
    out[i] = {t.x, t.y, t.z, w};
  }
  return out;
}

void refuseOutOfRangeCoordinates(const Scene& scene, const std::string& name) {
  auto farthest = [](const Aabb& b) {
    return std::max({std::fabs(b.lo.x), std::fabs(b.lo.y), std::fabs(b.lo.z), std::fabs(b.hi.x), std::fabs(b.hi.y), std::fabs(b.hi.z)});
  };
  auto refuse = [&](const std::string& what, float reach) {
    char text[160];
    std::snprintf(text, sizeof text, " reaches %.3g units from the origin, past the %.0e that rtwave traces in float precision", double(reach),
                  double(kMaxSceneCoordinate));
    throw SceneError(name + ": " + what + text + "; scale the model down (a node scale, or the exporter's units)");
  };
  for (const Mesh& mesh : scene.meshes) {
    Aabb b;
    for (const Vec3& p : mesh.positions) b.grow(p);
    if (!mesh.positions.empty() && !(farthest(b) <= kMaxSceneCoordinate)) refuse("mesh \"" + mesh.name + "\"", farthest(b));
  }
  if (scene.instances.empty()) return;
  const Aabb world = scene.worldBounds();
  if (!(farthest(world) <= kMaxSceneCoordinate)) refuse("the placed scene", farthest(world));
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
  bool anyColors = false, anyTangents = false;
  for (const Instance& inst : scene.instances) {
    anyColors = anyColors || !scene.meshes[inst.mesh].colors.empty();
    anyTangents = anyTangents || !scene.meshes[inst.mesh].tangents.empty();
  }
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
      if (anyTangents) {
        const Vec4 t = m.tangents.empty() ? Vec4{1, 0, 0, 1} : m.tangents[v];
        const Vec3 w = normalize(inst.objectToWorld.transformVector({t.x, t.y, t.z}));
        mesh.tangents.push_back({w.x, w.y, w.z, t.w * (inst.objectToWorld.determinant() < 0 ? -1.0f : 1.0f)});
      }
    }
    for (uint32_t i : m.indices) mesh.indices.push_back(base + i);
    for (Mesh::VariantMaterials run : m.variantMaterials) {
      run.firstTriangle += uint32_t(mesh.triangleMaterial.size());
      mesh.variantMaterials.push_back(std::move(run));
    }
    mesh.triangleMaterial.insert(mesh.triangleMaterial.end(), m.triangleMaterial.begin(), m.triangleMaterial.end());
  }
  if (mesh.normals.size() != mesh.positions.size()) mesh.normals = computeVertexNormals(mesh);
  out.meshes.push_back(std::move(mesh));
  out.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  return out;
}

}  // namespace rtwave
