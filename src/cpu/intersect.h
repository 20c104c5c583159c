// The ray/box and ray/triangle tests of the CPU reference. The WGSL traversal uses the same
// expressions in the same order, so both agree to the rounding the tests state.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "rtwave/accel/bvh_layout.h"
#include "rtwave/camera.h"

namespace rtwave::cpu {

inline constexpr uint32_t kNoHit = 0xFFFFFFFFu;

struct Hit {
  float t = std::numeric_limits<float>::infinity();
  uint32_t instance = kNoHit;
  uint32_t primitive = kNoHit;  // the triangle's index in its mesh
  float b1 = 0, b2 = 0;         // barycentric weights of vertices 1 and 2 (vertex 0: 1 - b1 - b2)
  [[nodiscard]] bool hit() const { return instance != kNoHit; }
};

// Whether a candidate beats `best`: nearer, or as near with a lower (instance, primitive). The tie rule
// makes the closest hit independent of the order in which a traversal meets the triangles.
inline bool beats(float t, uint32_t instance, uint32_t primitive, const Hit& best) {
  if (t != best.t) return t < best.t;
  return instance != best.instance ? instance < best.instance : primitive < best.primitive;
}

// A ray prepared for box tests: the reciprocal direction with zeros replaced by a tiny signed value,
// so no slab computes 0 * inf.
struct BoxRay {
  float o[3];
  float inv[3];
  float tMin;
};

inline BoxRay prepareBoxRay(const Vec3& o, const Vec3& d, float tMin) {
  BoxRay r;
  for (int a = 0; a < 3; ++a) {
    const float da = d[a];
    r.o[a] = o[a];
    r.inv[a] = 1.0f / (std::abs(da) > 1e-30f ? da : std::copysign(1e-30f, da));
  }
  r.tMin = tMin;
  return r;
}

// 1 + 2 * gamma(3): the far slab distance is widened by this factor so that rounding never culls a
// box the ray touches (Ize, "Robust BVH Ray Traversal", JCGT 2013).
inline constexpr float kBoxWiden = 1.0000003576f;

// Entry distance into the box, or +inf when the ray misses it within [tMin, tMax]; `exit` gets the
// (widened) exit distance. Each axis takes its near and far planes by the direction's sign (not
// min/max of both), so an inverted (empty) box is always missed.
inline float intersectBox(const BoxRay& r, const float lo[3], const float hi[3], float tMax, float& exit) {
  float tNear = r.tMin, tFar = tMax;
  for (int a = 0; a < 3; ++a) {
    const bool positive = r.inv[a] >= 0;
    const float nearPlane = positive ? lo[a] : hi[a], farPlane = positive ? hi[a] : lo[a];
    tNear = std::max(tNear, (nearPlane - r.o[a]) * r.inv[a]);
    tFar = std::min(tFar, (farPlane - r.o[a]) * r.inv[a] * kBoxWiden);
  }
  exit = tFar;
  return tNear <= tFar ? tNear : std::numeric_limits<float>::infinity();
}

// The order in which a wide node's hit children are visited: by this key, ascending. Nearest entry
// distance first; ties go by slot, except for closest-hit queries among boxes the ray starts in (entry
// distance tMin), which go by exit distance: a large box around the ray's origin (an enclosing mesh)
// then waits behind the small ones in front, whose hits cull it. A distance is mapped to an unsigned
// integer of the same order; bit 31 is clear for a box the ray starts in, bits 2..30 hold the top of
// the mapped entry (or exit) distance, bits 0..1 the slot, so distances within eight ulps go by slot
// (rtVisitKeys in src/trace/rt_scene.wgsl).
static_assert(kBlasWidth == 4, "wideVisitKey keeps the slot in two bits");
// -0 as +0: they compare equal, and a GPU may make either (lavapipe ignores the sign of zero).
inline uint32_t orderedBits(float t) {
  const uint32_t bits = t == 0.0f ? 0u : std::bit_cast<uint32_t>(t);
  return bits >= 0x80000000u ? ~bits : bits | 0x80000000u;
}

inline uint32_t wideVisitKey(bool anyHit, float tMin, float entry, float exit, uint32_t slot) {
  const bool startsIn = entry <= tMin;
  const uint32_t rank = (startsIn && !anyHit) ? orderedBits(exit) : orderedBits(entry);
  return (startsIn ? 0u : 0x80000000u) | ((rank >> 1) & 0x7FFFFFFCu) | slot;
}

// A ray prepared for the watertight triangle test: the axis permutation and shear of
// S. Woop, C. Benthin, I. Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
struct TriangleRay {
  float o[3];
  int kx, ky, kz;
  float sx, sy, sz;
};

inline TriangleRay prepareTriangleRay(const Vec3& o, const Vec3& d) {
  TriangleRay r;
  for (int a = 0; a < 3; ++a) r.o[a] = o[a];
  const float ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  r.kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
  r.kx = (r.kz + 1) % 3;
  r.ky = (r.kx + 1) % 3;
  if (d[r.kz] < 0) std::swap(r.kx, r.ky);  // keeps the winding, so the sign tests stay valid
  r.sx = d[r.kx] / d[r.kz];
  r.sy = d[r.ky] / d[r.kz];
  r.sz = 1.0f / d[r.kz];
  return r;
}

// Intersects one triangle; on a hit in (tMin, tMax] returns true and sets t, b1, b2 (tMax is
// inclusive so that a hit as near as the best so far reaches the tie rule of beats()). Edges and
// vertices shared by two triangles are hit by at least one of them (both faces are tested).
inline bool intersectTriangle(const TriangleRay& r, const BvhTriangle& tri, float tMin, float tMax, float& t,
                              float& b1, float& b2) {
  const float ax = tri.v0[r.kx] - r.o[r.kx], ay = tri.v0[r.ky] - r.o[r.ky], az = tri.v0[r.kz] - r.o[r.kz];
  const float bx = tri.v1[r.kx] - r.o[r.kx], by = tri.v1[r.ky] - r.o[r.ky], bz = tri.v1[r.kz] - r.o[r.kz];
  const float cx = tri.v2[r.kx] - r.o[r.kx], cy = tri.v2[r.ky] - r.o[r.ky], cz = tri.v2[r.kz] - r.o[r.kz];
  const float Ax = ax - r.sx * az, Ay = ay - r.sy * az;
  const float Bx = bx - r.sx * bz, By = by - r.sy * bz;
  const float Cx = cx - r.sx * cz, Cy = cy - r.sy * cz;
  const float U = Cx * By - Cy * Bx;
  const float V = Ax * Cy - Ay * Cx;
  const float W = Bx * Ay - By * Ax;
  if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)) return false;
  const float det = U + V + W;
  if (det == 0) return false;
  // t from the barycentrics, not as (U az + V bz + W cz) / det: that numerator grows as the cube of the
  // coordinates and overflows floats at ~7e12; this stays finite while U, V, W do (~1.8e19, past
  // kMaxSceneCoordinate). The GPU twin (rtIntersectTriangle) computes the same, in the same order.
  const float invDet = 1.0f / det;
  const float b0 = U * invDet;
  b1 = V * invDet;
  b2 = W * invDet;
  const float tHit = r.sz * (b0 * az + b1 * bz + b2 * cz);
  if (!(tHit > tMin && tHit <= tMax)) return false;
  t = tHit;
  return true;
}

// The ray in an instance's object space (direction not renormalised, so t carries over).
inline void toObjectSpace(const float w2o[3][4], const Ray& ray, Vec3& o, Vec3& d) {
  for (int r = 0; r < 3; ++r) {
    o[r] = w2o[r][0] * ray.origin.x + w2o[r][1] * ray.origin.y + w2o[r][2] * ray.origin.z + w2o[r][3];
    d[r] = w2o[r][0] * ray.direction.x + w2o[r][1] * ray.direction.y + w2o[r][2] * ray.direction.z;
  }
}

}  // namespace rtwave::cpu
