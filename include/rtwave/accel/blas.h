// The bottom-level acceleration structure of one mesh: a binned-SAH BVH built on the CPU.
//
// Binned SAH after I. Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies",
// IEEE Symposium on Interactive Ray Tracing 2007: at each node the triangles' centroid bounds are cut
// into `bins` equal bins along every axis, and the cut with the lowest surface-area cost wins.
// With spatial splits (M. Stich, H. Friedrich, A. Dietrich, "Spatial Splits in Bounding Volume
// Hierarchies", HPG 2009) a node may instead be cut by a plane through its triangles: those crossing it
// go to both sides, each clipped to its side, so large and long triangles no longer make sibling boxes
// overlap. A triangle then has a record in every leaf it was split into.
#pragma once

#include <cstdint>
#include <vector>

#include "rtwave/accel/bvh_layout.h"
#include "rtwave/scene.h"

namespace rtwave {

// The entries of the traversal stacks (CPU and GPU). A binary tree deeper than this is rejected at
// build time; the collapse to wide nodes keeps every path's pushes within it.
inline constexpr uint32_t kMaxBlasDepth = 64;

struct BlasBuildSettings {
  // Most triangles in one leaf. 4 balances node fetches against triangle tests on GPUs; a node with
  // more is always split, one with fewer becomes a leaf when splitting would not lower the cost.
  uint32_t maxLeafSize = 4;
  // Bins per axis. 16 comes within a few percent of a full sweep SAH (Wald 2007) at a fraction of the cost.
  uint32_t bins = 16;
  // SAH cost of traversing one node and of testing one triangle, in the same units.
  float traversalCost = 1.0f;
  float intersectionCost = 1.0f;
  // Spatial splits, tried (with spatialBins slabs per axis) only at nodes whose best object split leaves
  // halves overlapping by more than spatialSplitAlpha of the root's surface area (or does not beat a
  // leaf), and only while the triangle records they add stay within spatialSplitBudget times the
  // mesh's triangles (shared out between subtrees by their triangles).
  bool spatialSplits = true;
  // 8 slabs came within 1.5% of 16's traversal work (CPU twin, atrium and 2CylinderEngine) in 10-30%
  // less build time.
  uint32_t spatialBins = 8;
  float spatialSplitAlpha = 1e-3f;
  float spatialSplitBudget = 1.0f;
  // The most bytes a scene's BLAS records may take (0: no limit but kMaxBlasRecords), e.g. the device's
  // maxStorageBufferBindingSize. Where spatial splits' records pass it, buildSceneAccel builds every
  // BLAS again without them (and says so in SceneAccel::notes), so a scene that fits without them still does.
  uint64_t maxRecordBytes = 0;
};

struct Blas {
  // nodes[0] is the root; a mesh that fits one leaf has a root with that leaf as its only child.
  std::vector<BvhWideNode> nodes;
  std::vector<BvhTriangle> triangles;  // in leaf order; a triangle cut by spatial splits is in each of its leaves
  Aabb bounds;                         // of the whole mesh, object space, padded (padBounds)
  // Expected cost of a random ray that hits the root box: sum over inner nodes of
  // traversalCost * area / rootArea, plus over leaves of intersectionCost * count * area / rootArea.
  double sahCost = 0;
  uint32_t leafCount = 0;
  uint32_t maxDepth = 0;  // edges from the root to the deepest leaf, in the binary tree
};

// Builds the BVH of `mesh` (binary, binned SAH) and collapses it into kBlasWidth-wide nodes. A mesh
// with no triangles gives a root without children.
Blas buildBlas(const Mesh& mesh, const BlasBuildSettings& settings = {});

// Appends `blas` to `records` in the layout the traversal reads (BlasNode): nodes breadth first, the
// children of each node in one run of records. Returns the record of its root.
uint32_t appendBlasRecords(const Blas& blas, std::vector<BlasRecord>& records);

}  // namespace rtwave
