// Deterministic random rays through a scene: half from random points in its (enlarged) bounds in
// random directions, half aimed at random points of random instanced triangles, so that both misses
// and hits are plentiful.
#pragma once

#include <random>
#include <vector>

#include "rtwave/accel/scene_accel.h"
#include "rtwave/camera.h"

namespace rtwave::test {

inline std::vector<Ray> randomRays(const Scene& scene, size_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Aabb bounds = scene.worldBounds();
  const Vec3 pad = bounds.extent() * 0.1f + Vec3{0.01f, 0.01f, 0.01f};
  bounds.lo = bounds.lo - pad;
  bounds.hi = bounds.hi + pad;
  auto inBounds = [&] {
    return Vec3{bounds.lo.x + unit(rng) * (bounds.hi.x - bounds.lo.x), bounds.lo.y + unit(rng) * (bounds.hi.y - bounds.lo.y),
                bounds.lo.z + unit(rng) * (bounds.hi.z - bounds.lo.z)};
  };
  std::vector<Ray> rays(count);
  for (size_t i = 0; i < count; ++i) {
    Ray& r = rays[i];
    r.origin = inBounds();
    if (i % 2 == 0) {
      const float z = 2 * unit(rng) - 1, phi = 6.2831853f * unit(rng), s = std::sqrt(std::max(0.0f, 1 - z * z));
      r.direction = {s * std::cos(phi), s * std::sin(phi), z};
    } else {
      const Instance& inst = scene.instances[rng() % scene.instances.size()];
      const Mesh& mesh = scene.meshes[inst.mesh];
      const size_t tri = rng() % mesh.triangleCount();
      float u = unit(rng), v = unit(rng);
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      const Vec3 a = mesh.positions[mesh.indices[3 * tri]], b = mesh.positions[mesh.indices[3 * tri + 1]],
                 c = mesh.positions[mesh.indices[3 * tri + 2]];
      const Vec3 target = inst.objectToWorld.transformPoint(a + (b - a) * u + (c - a) * v);
      const Vec3 d = target - r.origin;
      r.direction = length(d) > 0 ? normalize(d) : Vec3{0, 1, 0};
    }
  }
  return rays;
}

}  // namespace rtwave::test
