// Builds meshes from boxes and parametric surfaces, for the procedural scenes. Faces are
// counter-clockwise seen from the front (normal = cross(b - a, c - a)); normals are area-weighted
// per vertex when the mesh is taken, so faces that share no vertices stay flat.
#pragma once

#include <functional>
#include <string>

#include "rtwave/scene.h"

namespace rtwave {

class MeshBuilder {
 public:
  explicit MeshBuilder(std::string name) { mesh_.name = std::move(name); }

  uint32_t vertex(Vec3 p, Vec2 uv);
  void triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t material);
  // p0..p3 counter-clockwise seen from the front; UVs span (0,0)..uvScale.
  void quad(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t material, Vec2 uvScale = {1, 1});
  // Six outward faces.
  void box(const Aabb& box, uint32_t material, float uvPerMetre = 1.0f);
  // A grid of (nu + 1) x (nv + 1) vertices at f(u, v), u, v in [0, 1]; front side where
  // cross(df/du, df/dv) points.
  void surface(int nu, int nv, const std::function<Vec3(float u, float v)>& f, uint32_t material,
               Vec2 uvScale = {1, 1});
  // A surface of revolution about the vertical axis through `base`: profile(v) = (radius, height).
  void lathe(Vec3 base, int segments, int rings, const std::function<Vec2(float v)>& profile, uint32_t material,
             Vec2 uvScale = {1, 1});

  [[nodiscard]] size_t triangleCount() const { return mesh_.indices.size() / 3; }
  Mesh take();

 private:
  Mesh mesh_;
};

}  // namespace rtwave
