// The top-level acceleration structure, CPU twin of the GPU build (SPEC §3). Every frame:
//   instance world bounds -> 30-bit Morton codes of their centres -> sort of (code, index) over the
//   padded power-of-two count, padding sentinels last -> a complete binary "sweep" tree of depth
//   log2(paddedCount) over the sorted leaves -> bottom-up refit of the bounds.
// The tree is implicit (heap order): inner node k has children 2k+1 and 2k+2; heap index
// h >= paddedCount - 1 is leaf slot h - (paddedCount - 1). A single instance is a valid tree
// (paddedCount = 1, depth 0, no inner node: the root is the leaf).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtwave/accel/bvh_layout.h"
#include "rtwave/math.h"
#include "rtwave/scene.h"  // kMaxInstances

namespace rtwave {

inline constexpr uint32_t kSentinel = 0xFFFFFFFFu;  // sort key and instance of a padding leaf
inline constexpr uint32_t kMortonBitsPerAxis = 10;

struct TlasBuild {
  uint32_t instanceCount = 0;
  uint32_t paddedCount = 0;  // next power of two >= instanceCount (1 for one instance)
  uint32_t depth = 0;        // log2(paddedCount)
  // Quantisation: q[a] = min(1023, u32(max((centre[a] - centroidLo[a]) * centroidScale[a], 0))).
  Vec3 centroidLo;
  Vec3 centroidScale;
  std::vector<Aabb> worldBounds;         // per instance, padded (padBounds); empty unless Aabb::finite()
  std::vector<uint32_t> mortonCodes;     // per instance
  std::vector<uint32_t> sortedCodes;     // paddedCount; kSentinel past instanceCount
  std::vector<uint32_t> sortedInstances; // paddedCount; kSentinel past instanceCount
  std::vector<BvhNode> nodes;            // paddedCount - 1 inner nodes, heap order
};

// Scale that maps a centroid extent into the 1024 Morton cells of an axis: the power of two
// 2^(10 - e) for extent = m * 2^e, m in [0.5, 1), so (centre - lo) * scale < 1024 and every product is
// exact: the GPU computes the same codes bit for bit, without a division (whose WGSL precision is
// 2.5 ulp). It uses between 512 and 1024 of the cells. 0 for a flat axis or an extent that overflows
// float (whose cells are then all 0).
float mortonScale(float extent);
uint32_t mortonCode(Vec3 centre, Vec3 centroidLo, Vec3 centroidScale);
uint32_t nextPowerOfTwo(uint32_t n);

// `objectToWorld[i]` places an object whose bounds are `objectBounds[i]`. Throws rtwave::Error over
// kMaxInstances or for no instance.
TlasBuild buildTlas(std::span<const Mat3x4> objectToWorld, std::span<const Aabb> objectBounds);

}  // namespace rtwave
