#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>
#include <random>

#include "rtwave/accel/scene_accel.h"
#include "rtwave/error.h"
#include "support/scenes.h"

namespace rtwave {
namespace {

bool inside(const Aabb& inner, const Aabb& outer) { return inner.empty() || outer.contains(inner); }

// Points of triangle `t` of `mesh`: its vertices, points along its edges and across its inside.
std::vector<Vec3> trianglePoints(const Mesh& mesh, size_t t) {
  const Vec3 v0 = mesh.positions[mesh.indices[3 * t]], v1 = mesh.positions[mesh.indices[3 * t + 1]],
             v2 = mesh.positions[mesh.indices[3 * t + 2]];
  std::vector<Vec3> points;
  constexpr int kSteps = 8;
  for (int i = 0; i <= kSteps; ++i)
    for (int j = 0; i + j <= kSteps; ++j) {
      const float b1 = float(i) / kSteps, b2 = float(j) / kSteps;
      points.push_back(i + j == 0 ? v0 : i == kSteps ? v1 : j == kSteps ? v2 : v0 * (1.0f - b1 - b2) + v1 * b1 + v2 * b2);
    }
  return points;
}

// Leaf ranges covering the triangle array once, child bounds inside parent bounds, every triangle in
// a leaf, and every point of a triangle inside the box of one of its leaves. Without spatial splits
// each triangle is in exactly one leaf, whose box holds it whole.
void checkBlas(const Blas& blas, const Mesh& mesh, const std::string& what, bool spatialSplits) {
  const size_t n = mesh.triangleCount();
  if (spatialSplits) ASSERT_GE(blas.triangles.size(), n) << what;
  else ASSERT_EQ(blas.triangles.size(), n) << what;
  std::vector<int> leafOf(n, 0);
  for (const BvhTriangle& t : blas.triangles) {
    ASSERT_LT(t.primitive, n) << what;
    ++leafOf[t.primitive];
  }
  for (size_t i = 0; i < n; ++i) {
    if (spatialSplits) ASSERT_GE(leafOf[i], 1) << what << ": triangle " << i << " is in no leaf";
    else ASSERT_EQ(leafOf[i], 1) << what << ": triangle " << i << " is in " << leafOf[i] << " leaves";
  }

  std::vector<int> covered(blas.triangles.size(), 0);
  std::vector<std::vector<Aabb>> leafBoxes(n);  // per triangle, the boxes of the leaves it is in
  struct Item {
    uint32_t node;
    Aabb box;  // the bounds the parent stores for this node
    uint32_t depth;
  };
  std::vector<Item> stack{{0, blas.bounds, 0}};
  uint32_t leaves = 0;
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    ASSERT_LT(item.node, blas.nodes.size()) << what;
    const BvhWideNode& node = blas.nodes[item.node];
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      const uint32_t ref = node.ref[c], count = node.meta[c];
      float lo[3], hi[3];
      wideChildBounds(node, c, lo, hi);
      const bool inverted = lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2];
      if (node.meta[c] == kWideEmpty) {
        ASSERT_TRUE(inverted) << what << ": an empty child with a box";
        continue;
      }
      ASSERT_FALSE(inverted) << what;
      const Aabb box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
      // Grid boxes round outwards, so a child pokes out of its parent's grid box by at most one step.
      Aabb parent = item.box;
      for (int a = 0; a < 3; ++a) {
        parent.lo[a] -= wideStep(node, a);
        parent.hi[a] += wideStep(node, a);
      }
      ASSERT_TRUE(inside(box, parent)) << what << ": node " << item.node << " child " << c << " pokes out of its parent";
      ASSERT_LE(count, kMaxLeafTriangles) << what;
      if (count > 0) {
        ++leaves;
        ASSERT_LE(size_t(ref) + count, blas.triangles.size()) << what;
        for (uint32_t i = ref; i < ref + count; ++i) {
          ++covered[i];
          leafBoxes[blas.triangles[i].primitive].push_back(box);
        }
      } else {
        ASSERT_GT(ref, item.node) << what << ": children come after their parent (no cycles)";
        stack.push_back({ref, box, item.depth + 1});
      }
    }
  }
  for (size_t i = 0; i < covered.size(); ++i) ASSERT_EQ(covered[i], 1) << what << ": slot " << i << " covered " << covered[i] << " times";
  // The sample points are rounded barycentric combinations: allow them a few ulps of the triangle.
  for (size_t t = 0; t < n; ++t) {
    const std::vector<Vec3> points = trianglePoints(mesh, t);
    float scale = 0;
    for (const Vec3& p : points) scale = std::max({scale, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    const float slack = scale * 0x1p-21f;
    for (const Vec3& p : points) {
      const bool held = std::any_of(leafBoxes[t].begin(), leafBoxes[t].end(), [&](const Aabb& b) {
        for (int a = 0; a < 3; ++a)
          if (p[a] < b.lo[a] - slack || p[a] > b.hi[a] + slack) return false;
        return true;
      });
      ASSERT_TRUE(held) << what << ": a point of triangle " << t << " (" << p.x << ", " << p.y << ", " << p.z
                        << ") is in none of its " << leafBoxes[t].size() << " leaves";
      if (!spatialSplits) {
        const Aabb& b = leafBoxes[t][0];
        ASSERT_TRUE(p.x >= b.lo.x && p.y >= b.lo.y && p.z >= b.lo.z && p.x <= b.hi.x && p.y <= b.hi.y && p.z <= b.hi.z)
            << what << ": the leaf of triangle " << t << " does not hold it";
      }
    }
  }
  EXPECT_EQ(leaves, blas.leafCount) << what;
  EXPECT_GT(blas.sahCost, 0) << what;
}

class BvhInvariants : public ::testing::TestWithParam<std::string> {};

TEST_P(BvhInvariants, EveryMeshBlasIsValid) {
  const Scene scene = loadScene(GetParam());
  for (const bool spatial : {true, false}) {
    BlasBuildSettings settings;
    settings.spatialSplits = spatial;
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      checkBlas(buildBlas(scene.meshes[m], settings), scene.meshes[m],
                test::shortName(GetParam()) + " mesh " + std::to_string(m) + (spatial ? "" : " (no spatial splits)"), spatial);
  }
}

// The records the traversal reads hold each mesh's BLAS as built: every node with its boxes, every
// leaf's triangles, each record reached from its mesh's root exactly once and none left over.
TEST_P(BvhInvariants, EveryMeshBlasIsLaidOutAsTraversed) {
  const Scene scene = loadScene(GetParam());
  const SceneAccel accel = buildSceneAccel(scene);
  std::vector<int> reached(accel.blasRecords.size(), 0);
  size_t built = 0;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Blas& blas = accel.blas[m];
    if (blas.nodes.empty()) continue;
    built += blas.nodes.size() + blas.triangles.size();
    std::vector<std::pair<uint32_t, uint32_t>> stack{{0u, accel.meshRoot[m]}};  // (node in blas.nodes, record)
    while (!stack.empty()) {
      const auto [index, record] = stack.back();
      stack.pop_back();
      ASSERT_LT(record, accel.blasRecords.size());
      ++reached[record];
      const BvhWideNode& wide = blas.nodes[index];
      const BlasNode& node = accel.blasRecords[record].node;
      ASSERT_EQ(std::memcmp(static_cast<const WideChildren*>(&node), static_cast<const WideChildren*>(&wide),
                            sizeof(WideChildren)), 0)
          << "mesh " << m << " node " << index;
      for (uint32_t c = 0; c < kBlasWidth; ++c) {
        if (wide.meta[c] == kWideEmpty) continue;
        const uint32_t child = blasChildRecord(node, c);
        if (wide.meta[c] == 0) {
          stack.push_back({wide.ref[c], child});
          continue;
        }
        for (uint32_t t = 0; t < wide.meta[c]; ++t) {
          ASSERT_LT(child + t, accel.blasRecords.size());
          ++reached[child + t];
          EXPECT_EQ(std::memcmp(&accel.blasRecords[child + t].triangle, &blas.triangles[wide.ref[c] + t], sizeof(BvhTriangle)), 0)
              << "mesh " << m << " node " << index << " slot " << c;
        }
      }
    }
  }
  EXPECT_EQ(accel.blasRecords.size(), built);
  for (size_t r = 0; r < reached.size(); ++r) ASSERT_EQ(reached[r], 1) << "record " << r;
}

// Every instance is one leaf, every node but the root has one parent, each stored child box is the
// union of that child's boxes (or the instance's world bounds), and the height is what TlasBuild says.
void expectValidTlasTree(const TlasBuild& t) {
  ASSERT_FALSE(t.nodes.empty());
  std::vector<uint32_t> leafSeen(t.instanceCount, 0), parents(t.nodes.size(), 0);
  struct Item {
    uint32_t node, depth;
  };
  std::vector<Item> stack{{0, 0}};
  uint32_t height = 0;
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const BvhNode& node = t.nodes[item.node];
    for (int side = 0; side < 2; ++side) {
      const uint32_t ref = childRef(node, side), count = childCount(node, side);
      const Aabb got = childBounds(node, side);
      Aabb expect;
      if (ref == kEmptyChild) {
        ASSERT_TRUE(got.empty()) << "node " << item.node;
        continue;
      }
      if (count == 1) {
        ASSERT_LT(ref, t.instanceCount) << "node " << item.node;
        ++leafSeen[ref];
        expect = t.worldBounds[ref];
        height = std::max(height, item.depth + 1);
      } else {
        ASSERT_EQ(count, 0u) << "node " << item.node;
        ASSERT_LT(ref, t.nodes.size()) << "node " << item.node;
        ASSERT_NE(ref, 0u) << "the root is nobody's child";
        ASSERT_EQ(parents[ref]++, 0u) << "node " << ref << " has two parents";
        expect = childBounds(t.nodes[ref], 0);
        expect.grow(childBounds(t.nodes[ref], 1));
        stack.push_back({ref, item.depth + 1});
      }
      ASSERT_EQ(got.empty(), expect.empty()) << "node " << item.node;
      if (!got.empty()) {
        ASSERT_TRUE(got.lo == expect.lo && got.hi == expect.hi) << "node " << item.node << " side " << side;
      }
    }
  }
  for (uint32_t count : leafSeen) ASSERT_EQ(count, 1u);
  for (size_t k = 1; k < t.nodes.size(); ++k) ASSERT_EQ(parents[k], 1u) << "node " << k << " is unreachable";
  EXPECT_EQ(height, t.height);
  EXPECT_LE(t.height, kMaxTlasDepth);
}

TEST_P(BvhInvariants, TlasIsASortedTreeOverEveryInstance) {
  const Scene scene = loadScene(GetParam());
  for (TlasBuilder builder : {TlasBuilder::Ploc, TlasBuilder::Lbvh}) {
    SCOPED_TRACE(tlasBuilderName(builder));
    const SceneAccel accel = buildSceneAccel(scene, {}, builder);
    const TlasBuild& t = accel.tlas;
    ASSERT_EQ(t.instanceCount, scene.instances.size());
    EXPECT_EQ(t.paddedCount, nextPowerOfTwo(t.instanceCount));
    EXPECT_EQ(1u << t.depth, t.paddedCount);
    // Sorted by (code, index); each instance once; sentinels last.
    std::vector<uint32_t> seen(t.instanceCount, 0);
    for (uint32_t i = 0; i < t.paddedCount; ++i) {
      if (i > 0) {
        const auto prev = std::pair{t.sortedCodes[i - 1], t.sortedInstances[i - 1]};
        const auto here = std::pair{t.sortedCodes[i], t.sortedInstances[i]};
        if (i < t.instanceCount) ASSERT_LT(prev, here) << "slot " << i;
        else ASSERT_LE(prev, here) << "slot " << i;  // the padding sentinels are all alike
      }
      if (i < t.instanceCount) {
        ASSERT_LT(t.sortedInstances[i], t.instanceCount);
        ++seen[t.sortedInstances[i]];
        EXPECT_EQ(t.sortedCodes[i], t.mortonCodes[t.sortedInstances[i]]);
      } else {
        EXPECT_EQ(t.sortedInstances[i], kSentinel);
      }
    }
    for (uint32_t count : seen) ASSERT_EQ(count, 1u);
    expectValidTlasTree(t);
    if (builder == TlasBuilder::Lbvh) {  // the complete tree in heap order
      ASSERT_EQ(t.nodes.size(), std::max(1u, t.paddedCount - 1));
      const uint32_t inner = t.paddedCount - 1;
      for (uint32_t k = 0; k < inner; ++k) {
        for (int side = 0; side < 2; ++side) {
          const uint32_t child = 2 * k + 1 + side, ref = childRef(t.nodes[k], side);
          const uint32_t want = child < inner ? child
                                : t.sortedInstances[child - inner] == kSentinel ? kEmptyChild
                                                                                : t.sortedInstances[child - inner];
          ASSERT_EQ(ref, want) << "node " << k << " side " << side;
        }
      }
    } else {
      ASSERT_EQ(t.nodes.size(), std::max<size_t>(1, t.instanceCount - 1));
    }
  }
}

// PLOC clusters small neighbours first: on the atrium (large floors and walls among small columns)
// its tree has a lower SAH cost than the sweep tree, and rays visit fewer TLAS nodes.
TEST(Tlas, PlocTreeCostsLessThanTheSweepTree) {
  const Scene scene = loadScene("atrium");
  auto sah = [](const TlasBuild& t) {
    double cost = 0;
    for (const BvhNode& node : t.nodes)
      for (int side = 0; side < 2; ++side) cost += childBounds(node, side).area();
    return cost;
  };
  const double ploc = sah(buildSceneAccel(scene, {}, TlasBuilder::Ploc).tlas);
  const double lbvh = sah(buildSceneAccel(scene, {}, TlasBuilder::Lbvh).tlas);
  EXPECT_LT(ploc, 0.5 * lbvh) << "PLOC " << ploc << " vs sweep tree " << lbvh;
}

// Nested boxes each twice the last make every greedy merge a chain; the height cap and the final
// pairing in order keep the tree within the traversal stacks.
TEST(Tlas, PlocHeightStaysWithinTheStacks) {
  for (uint32_t n : {70u, 300u, 5000u}) {
    std::vector<Mat3x4> xf(n);
    std::vector<Aabb> bounds(n, Aabb{{-1, -1, -1}, {1, 1, 1}});
    for (uint32_t i = 0; i < n; ++i) {
      const float s = std::ldexp(1.0f, int(i % 200) - 100);
      xf[i] = Mat3x4::translation({float(i / 200), 0, 0}) * Mat3x4::scale({s, s, s});
    }
    const TlasBuild t = buildTlas(xf, bounds, TlasBuilder::Ploc);
    expectValidTlasTree(t);
    EXPECT_LE(t.height, kMaxTlasDepth) << n;
    EXPECT_GE(t.height, kMaxTlasDepth - uint32_t(std::ceil(std::log2(double(n))))) << n << ": the input is meant to reach the cap";
    // The widened tree's worst stack: a wide node pushes all its slots but one, on every path.
    std::function<uint32_t(uint32_t)> worstStack = [&](uint32_t w) {
      const BvhWideNode& node = t.wideNodes[w];
      uint32_t slots = 0, below = 0;
      for (uint32_t c = 0; c < kBlasWidth; ++c) {
        if (node.meta[c] == kWideEmpty) continue;
        ++slots;
        if (node.meta[c] == 0) below = std::max(below, worstStack(node.ref[c]));
      }
      return (slots > 0 ? slots - 1 : 0) + below;
    };
    EXPECT_LE(worstStack(0), kTlasStackEntries) << n;
  }
}

// Coincident instances (a glTF node graph places 2^20 copies on one spot in a few bytes) cost the
// same to merge with any neighbour: the ties pair them off two by two, a complete tree in log2(n)
// rounds, not chains that merge a few clusters a round until the height cap forces the sweep.
TEST(Tlas, CoincidentInstancesPairOffInLogRounds) {
  for (uint32_t n : {2u, 3u, 1000u, 65536u}) {
    const std::vector<Mat3x4> xf(n, Mat3x4::identity());
    const std::vector<Aabb> bounds(n, Aabb{{0, 0, 0}, {1, 1, 0}});
    const TlasBuild t = buildTlas(xf, bounds, TlasBuilder::Ploc);
    expectValidTlasTree(t);
    const uint32_t log2n = uint32_t(std::ceil(std::log2(double(n))));
    EXPECT_EQ(t.height, log2n) << n;
    EXPECT_EQ(t.plocRounds, log2n) << n;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, BvhInvariants, ::testing::ValuesIn(test::testSceneNames()), test::SceneParamName());

TEST(Tlas, PaddedCountsAndDepths) {
  for (uint32_t n : {1u, 2u, 3u, 512u, 4097u, 8000u, 65536u}) {
    std::vector<Mat3x4> xf(n);
    std::vector<Aabb> bounds(n, Aabb{{0, 0, 0}, {1, 1, 1}});
    for (uint32_t i = 0; i < n; ++i) xf[i] = Mat3x4::translation({float(i % 97), float(i / 97 % 31), float(i / 3007)});
    const TlasBuild t = buildTlas(xf, bounds, TlasBuilder::Lbvh);
    EXPECT_EQ(t.paddedCount, nextPowerOfTwo(n)) << n;
    EXPECT_EQ(t.nodes.size(), std::max(1u, t.paddedCount - 1)) << n;
    EXPECT_EQ(1u << t.depth, t.paddedCount) << n;
    EXPECT_EQ(t.height, std::max(1u, t.depth)) << n;
  }
}

TEST(Tlas, OverTheInstanceLimitIsAnError) {
  std::vector<Mat3x4> xf(kMaxInstances + 1);
  std::vector<Aabb> bounds(kMaxInstances + 1, Aabb{{0, 0, 0}, {1, 1, 1}});
  EXPECT_THROW(buildTlas(xf, bounds), Error);
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

// A wide node's grid holds every child box, decodes exactly (origin + q * step in float is the exact
// value), and follows the extent: its step exceeds extent / 255 by at most the 25% between two
// neighbouring steps (a grid of powers of two alone would waste up to 100%).
TEST(WideNode, GridsHoldTheirBoxesExactlyAndFollowTheExtent) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  float worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const float scale = std::ldexp(1.0f, int(rng() % 40) - 20), offset = (unit(rng) - 0.5f) * scale * 200.0f;
    Aabb boxes[kBlasWidth];
    uint8_t meta[kBlasWidth];
    uint32_t refs[kBlasWidth];
    Aabb all;
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      for (int a = 0; a < 3; ++a) {
        const float x = offset + unit(rng) * scale, y = offset + unit(rng) * scale;
        boxes[c].lo[a] = std::min(x, y);
        boxes[c].hi[a] = std::max(x, y);
      }
      meta[c] = c == 3 && trial % 2 ? kWideEmpty : 0;
      refs[c] = c;
      if (meta[c] != kWideEmpty) all.grow(boxes[c]);
    }
    const BvhWideNode node = makeWideNode(boxes, meta, refs);
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      if (meta[c] == kWideEmpty) continue;
      float lo[3], hi[3];
      wideChildBounds(node, c, lo, hi);
      for (int a = 0; a < 3; ++a) {
        ASSERT_LE(lo[a], boxes[c].lo[a]) << "trial " << trial;
        ASSERT_GE(hi[a], boxes[c].hi[a]) << "trial " << trial;
        const double step = wideStep(node, a);
        ASSERT_EQ(double(lo[a]), double(node.origin[a]) + double(node.qlo[a][c]) * step) << "trial " << trial;
        ASSERT_EQ(double(hi[a]), double(node.origin[a]) + double(node.qhi[a][c]) * step) << "trial " << trial;
      }
    }
    for (int a = 0; a < 3; ++a) {
      const float extent = all.hi[a] - all.lo[a];
      if (extent > 0) worst = std::max(worst, wideStep(node, a) / (extent / 255.0f));
    }
  }
  EXPECT_LE(worst, 1.26f);
}

TEST(SceneAccel, LeavesLargerThanTheGpuStackPacksAreRejected) {
  BlasBuildSettings settings;
  settings.maxLeafSize = kMaxLeafTriangles + 1;
  EXPECT_THROW(buildSceneAccel(loadScene("triangle"), settings), Error);
}

}  // namespace
}  // namespace rtwave
