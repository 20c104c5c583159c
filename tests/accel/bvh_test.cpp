#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "rtwave/accel/scene_accel.h"
#include "rtwave/error.h"
#include "support/scenes.h"

namespace rtwave {
namespace {

bool inside(const Aabb& inner, const Aabb& outer) { return inner.empty() || outer.contains(inner); }

// Every triangle in exactly one leaf, leaf ranges covering the triangle array, child bounds inside
// parent bounds, leaf bounds containing their triangles.
void checkBlas(const Blas& blas, const Mesh& mesh, const std::string& what) {
  const size_t n = mesh.triangleCount();
  ASSERT_EQ(blas.triangles.size(), n) << what;
  std::vector<int> leafOf(n, 0);
  for (const BvhTriangle& t : blas.triangles) {
    ASSERT_LT(t.primitive, n) << what;
    ++leafOf[t.primitive];
  }
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(leafOf[i], 1) << what << ": triangle " << i << " is in " << leafOf[i] << " leaves";

  std::vector<int> covered(n, 0);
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
    const BvhNode& node = blas.nodes[item.node];
    for (int side = 0; side < 2; ++side) {
      const uint32_t ref = side == 0 ? node.leftRef : node.rightRef;
      const uint32_t count = side == 0 ? node.leftCount : node.rightCount;
      const Aabb box = childBounds(node, side);
      if (ref == kEmptyChild) {
        ASSERT_TRUE(box.empty()) << what << ": an empty child with bounds";
        continue;
      }
      ASSERT_TRUE(inside(box, item.box)) << what << ": node " << item.node << " child " << side << " pokes out of its parent";
      if (count > 0) {
        ++leaves;
        ASSERT_LE(size_t(ref) + count, n) << what;
        for (uint32_t i = ref; i < ref + count; ++i) {
          ++covered[i];
          const BvhTriangle& t = blas.triangles[i];
          Aabb tb;
          tb.grow(Vec3{t.v0[0], t.v0[1], t.v0[2]});
          tb.grow(Vec3{t.v1[0], t.v1[1], t.v1[2]});
          tb.grow(Vec3{t.v2[0], t.v2[1], t.v2[2]});
          ASSERT_TRUE(box.contains(tb)) << what << ": leaf at " << ref << " does not contain triangle " << i;
        }
      } else {
        ASSERT_GT(ref, item.node) << what << ": children come after their parent (no cycles)";
        stack.push_back({ref, box, item.depth + 1});
      }
    }
  }
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(covered[i], 1) << what << ": slot " << i << " covered " << covered[i] << " times";
  EXPECT_EQ(leaves, blas.leafCount) << what;
  EXPECT_GT(blas.sahCost, 0) << what;
}

class BvhInvariants : public ::testing::TestWithParam<std::string> {};

TEST_P(BvhInvariants, EveryMeshBlasIsValid) {
  const Scene scene = loadScene(GetParam());
  const SceneAccel accel = buildSceneAccel(scene);
  for (size_t m = 0; m < scene.meshes.size(); ++m)
    checkBlas(accel.blas[m], scene.meshes[m], test::shortName(GetParam()) + " mesh " + std::to_string(m));
}

TEST_P(BvhInvariants, TlasIsACompleteSortedRefittedTree) {
  const Scene scene = loadScene(GetParam());
  const SceneAccel accel = buildSceneAccel(scene);
  const TlasBuild& t = accel.tlas;
  ASSERT_EQ(t.instanceCount, scene.instances.size());
  EXPECT_EQ(t.paddedCount, nextPowerOfTwo(t.instanceCount));
  EXPECT_EQ(1u << t.depth, t.paddedCount);
  ASSERT_EQ(t.nodes.size(), t.paddedCount - 1);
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
  // Refit: each stored child box is the union of that child's boxes (or the leaf's world bounds).
  const uint32_t inner = t.paddedCount - 1;
  for (uint32_t k = 0; k < inner; ++k) {
    for (int side = 0; side < 2; ++side) {
      const uint32_t child = 2 * k + 1 + side;
      Aabb expect;
      if (child >= inner) {
        const uint32_t instance = t.sortedInstances[child - inner];
        if (instance != kSentinel) expect = t.worldBounds[instance];
      } else {
        expect = childBounds(t.nodes[child], 0);
        expect.grow(childBounds(t.nodes[child], 1));
      }
      const Aabb got = childBounds(t.nodes[k], side);
      ASSERT_EQ(got.empty(), expect.empty()) << "node " << k;
      if (!got.empty()) ASSERT_TRUE(got.lo == expect.lo && got.hi == expect.hi) << "node " << k << " side " << side;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, BvhInvariants, ::testing::ValuesIn(test::testSceneNames()), test::SceneParamName());

TEST(Tlas, PaddedCountsAndDepths) {
  for (uint32_t n : {1u, 2u, 3u, 512u, 4097u, 8000u, 65536u}) {
    std::vector<Mat3x4> xf(n);
    std::vector<Aabb> bounds(n, Aabb{{0, 0, 0}, {1, 1, 1}});
    for (uint32_t i = 0; i < n; ++i) xf[i] = Mat3x4::translation({float(i % 97), float(i / 97 % 31), float(i / 3007)});
    const TlasBuild t = buildTlas(xf, bounds);
    EXPECT_EQ(t.paddedCount, nextPowerOfTwo(n)) << n;
    EXPECT_EQ(t.nodes.size(), t.paddedCount - 1) << n;
    EXPECT_EQ(1u << t.depth, t.paddedCount) << n;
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

TEST(SceneAccel, LeavesLargerThanTheGpuStackPacksAreRejected) {
  BlasBuildSettings settings;
  settings.maxLeafSize = kMaxLeafTriangles + 1;
  EXPECT_THROW(buildSceneAccel(loadScene("triangle"), settings), Error);
}

}  // namespace
}  // namespace rtwave
