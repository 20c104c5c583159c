#include "scene/mesh_builder.h"

#include <cmath>

#include "scene/mesh_utils.h"

namespace rtwave {

uint32_t MeshBuilder::vertex(Vec3 p, Vec2 uv) {
  mesh_.positions.push_back(p);
  mesh_.uvs.push_back(uv);
  return uint32_t(mesh_.positions.size() - 1);
}

void MeshBuilder::triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t material) {
  mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  mesh_.triangleMaterial.push_back(material);
}

void MeshBuilder::quad(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t material, Vec2 uvScale) {
  const uint32_t a = vertex(p0, {0, 0}), b = vertex(p1, {uvScale.x, 0}), c = vertex(p2, {uvScale.x, uvScale.y}),
                 d = vertex(p3, {0, uvScale.y});
  triangle(a, b, c, material);
  triangle(a, c, d, material);
}

void MeshBuilder::box(const Aabb& bx, uint32_t material, float uvPerMetre) {
  const Vec3 l = bx.lo, h = bx.hi, e = bx.extent() * uvPerMetre;
  quad({l.x, l.y, h.z}, {h.x, l.y, h.z}, {h.x, h.y, h.z}, {l.x, h.y, h.z}, material, {e.x, e.y});  // +z
  quad({h.x, l.y, l.z}, {l.x, l.y, l.z}, {l.x, h.y, l.z}, {h.x, h.y, l.z}, material, {e.x, e.y});  // -z
  quad({h.x, l.y, h.z}, {h.x, l.y, l.z}, {h.x, h.y, l.z}, {h.x, h.y, h.z}, material, {e.z, e.y});  // +x
  quad({l.x, l.y, l.z}, {l.x, l.y, h.z}, {l.x, h.y, h.z}, {l.x, h.y, l.z}, material, {e.z, e.y});  // -x
  quad({l.x, h.y, h.z}, {h.x, h.y, h.z}, {h.x, h.y, l.z}, {l.x, h.y, l.z}, material, {e.x, e.z});  // +y
  quad({l.x, l.y, l.z}, {h.x, l.y, l.z}, {h.x, l.y, h.z}, {l.x, l.y, h.z}, material, {e.x, e.z});  // -y
}

void MeshBuilder::surface(int nu, int nv, const std::function<Vec3(float, float)>& f, uint32_t material,
                          Vec2 uvScale) {
  const uint32_t first = uint32_t(mesh_.positions.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float u = float(i) / float(nu), v = float(j) / float(nv);
      vertex(f(u, v), {u * uvScale.x, v * uvScale.y});
    }
  const uint32_t row = uint32_t(nu + 1);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const uint32_t a = first + uint32_t(j) * row + uint32_t(i);
      triangle(a, a + 1, a + row + 1, material);
      triangle(a, a + row + 1, a + row, material);
    }
}

void MeshBuilder::lathe(Vec3 base, int segments, int rings, const std::function<Vec2(float)>& profile,
                        uint32_t material, Vec2 uvScale) {
  // u runs clockwise seen from above so that cross(df/du, df/dv) points outwards.
  surface(segments, rings,
          [&](float u, float v) {
            const Vec2 rh = profile(v);
            // u == 1 closes the ring exactly on u == 0's vertices, so the surface has no crack.
            const float a = u >= 1.0f ? 0.0f : -u * 2.0f * 3.14159265f;
            return Vec3{base.x + rh.x * std::cos(a), base.y + rh.y, base.z + rh.x * std::sin(a)};
          },
          material, uvScale);
}

Mesh MeshBuilder::take() {
  mesh_.normals = computeVertexNormals(mesh_);
  return std::move(mesh_);
}

}  // namespace rtwave
