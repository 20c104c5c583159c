// The top-level acceleration structure, CPU twin of the GPU build (SPEC §3). Every frame:
//   instance world bounds -> 30-bit Morton codes of their centres -> sort of (code, index) over the
//   padded power-of-two count, padding sentinels last -> a tree over the sorted instances, by one of:
//   - TlasBuilder::Ploc (the default): locally-ordered agglomerative clustering (PLOC: D. Meister,
//     J. Bittner, "Parallel Locally-Ordered Clustering for Bounding Volume Hierarchy Construction",
//     IEEE TVCG 2018). Each round every cluster finds the neighbour within kPlocRadius places of the
//     sorted order whose union with it has the least surface area; mutual neighbours merge into a new
//     node at the lower place; the survivors are compacted in order. Small instances close together
//     merge first and large ones near the root, which the sweep tree cannot do.
//   - TlasBuilder::Lbvh: the complete binary "sweep" tree of depth log2(paddedCount) over the sorted
//     leaves (heap order: inner node k has children 2k+1 and 2k+2, heap index h >= paddedCount - 1 is
//     leaf slot h - (paddedCount - 1)), refitted bottom up.
// Both write the same explicit binary nodes, root first: a child with count 0 is the inner node `ref`,
// with count 1 the instance `ref`, with ref kEmptyChild nothing. One instance gives one root whose
// right child is empty (the single-instance LBVH still has paddedCount = 1 and depth 0).
// The traversal reads the tree widened: wide node k holds binary node k's children, an inner child
// replaced by its own two (so every other level is skipped), and slots still free (where a child was
// an instance) filled by opening the inner slot of largest surface area, in the BLAS's quantized
// BvhWideNode (meta 0: wide node `ref`, 1: instance `ref`). Only some nodes' wide forms are reached.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rtwave/accel/bvh_layout.h"
#include "rtwave/math.h"
#include "rtwave/scene.h"  // kMaxInstances

namespace rtwave {

inline constexpr uint32_t kSentinel = 0xFFFFFFFFu;  // sort key and instance of a padding leaf
inline constexpr uint32_t kMortonBitsPerAxis = 10;
// Neighbours searched on each side in the PLOC build (the paper's r). 8 builds the atrium in half the time
// of 16 for the same TRACE time (BENCHMARKS.md).
inline constexpr uint32_t kPlocRadius = 8;
// The deepest binary TLAS, in edges from the root to a leaf: its widened form pushes at most 3 entries
// per two levels, 63 in all, within the traversal stacks' 64. PLOC merges only up to
// kMaxTlasDepth - ceil(log2(n)) and, when no pair is left within that, pairs the remaining clusters in
// order, so no input makes a deeper tree.
inline constexpr uint32_t kMaxTlasDepth = 42;
// The most entries a TLAS traversal keeps pushed: 3 per wide node on a path, each of which descends two
// binary levels or more. The GPU's stacks hold RT_STACK = 64 (rt_scene.wgsl).
inline constexpr uint32_t kTlasStackEntries = 3 * ((kMaxTlasDepth + 1) / 2);
static_assert(kTlasStackEntries <= 64, "the TLAS stack bound exceeds RT_STACK in rt_scene.wgsl");

enum class TlasBuilder : uint32_t { Ploc = 0, Lbvh = 1 };

struct TlasBuild {
  TlasBuilder builder = TlasBuilder::Ploc;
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
  std::vector<BvhNode> nodes;            // root first; Lbvh: max(1, paddedCount - 1), Ploc: max(1, n - 1)
  std::vector<BvhWideNode> wideNodes;    // one per binary node, what the traversal reads
  uint32_t height = 0;                   // edges from the root to the deepest instance
  uint32_t plocRounds = 0;               // Ploc: rounds of clustering until one cluster was left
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
TlasBuild buildTlas(std::span<const Mat3x4> objectToWorld, std::span<const Aabb> objectBounds,
                    TlasBuilder builder = TlasBuilder::Ploc);

// The PLOC merge cost of a box: its half surface area from extents truncated to 12 significant bits
// (and at least 2^-60), so that every product is exact and a GPU that fuses a multiply into an add
// computes the same float. Empty boxes are (kEmptyLo, kEmptyHi) triples as in BvhNode.
float plocCost(const float lo[3], const float hi[3]);
// "lbvh" or "ploc"; parseTlasBuilder throws rtwave::Error naming the choices for anything else.
const char* tlasBuilderName(TlasBuilder builder);
TlasBuilder parseTlasBuilder(const std::string& name);

}  // namespace rtwave
