// The node and triangle records the GPU traverses (and the CPU reference reads the same way).
// Both are arrays of vec4<f32>/vec4<u32>-sized rows, so WGSL reads them without padding rules.
#pragma once

#include <cstdint>

#include "rtwave/math.h"

namespace rtwave {

// One BVH node holds the bounds of BOTH its children, so one 64-byte fetch decides which to visit.
// BLAS child reference: count == 0 -> ref is an inner node index; count > 0 -> a leaf of `count`
// triangles starting at triangle `ref`; ref == kEmptyChild -> no child (bounds inverted, never hit).
// TLAS nodes use the same record with the children implicit (heap order) and ref / count unused.
struct BvhNode {
  float leftLo[3];
  uint32_t leftRef;
  float leftHi[3];
  uint32_t leftCount;
  float rightLo[3];
  uint32_t rightRef;
  float rightHi[3];
  uint32_t rightCount;
};
static_assert(sizeof(BvhNode) == 64);

inline constexpr uint32_t kEmptyChild = 0xFFFFFFFFu;
// Bounds of an empty child: inverted and finite, so the slab test rejects them without NaNs.
inline constexpr float kEmptyLo = 1e30f, kEmptyHi = -1e30f;

// A triangle in leaf order: its three vertices in object space; v0w carries the triangle's index in
// its mesh (bit pattern of a u32), the other w lanes are zero.
struct BvhTriangle {
  float v0[3];
  uint32_t primitive;
  float v1[3];
  uint32_t pad1;
  float v2[3];
  uint32_t pad2;
};
static_assert(sizeof(BvhTriangle) == 48);

inline void setChild(BvhNode& node, int side, const Aabb& box, uint32_t ref, uint32_t count) {
  float* lo = side == 0 ? node.leftLo : node.rightLo;
  float* hi = side == 0 ? node.leftHi : node.rightHi;
  const bool empty = box.empty();
  for (int a = 0; a < 3; ++a) {
    lo[a] = empty ? kEmptyLo : box.lo[a];
    hi[a] = empty ? kEmptyHi : box.hi[a];
  }
  (side == 0 ? node.leftRef : node.rightRef) = ref;
  (side == 0 ? node.leftCount : node.rightCount) = count;
}

inline Aabb childBounds(const BvhNode& node, int side) {
  const float* lo = side == 0 ? node.leftLo : node.rightLo;
  const float* hi = side == 0 ? node.leftHi : node.rightHi;
  if (lo[0] > hi[0]) return {};
  return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
}

}  // namespace rtwave
