// The light tree's build (src/accel/light_tree.h): every emitter in one leaf that its trail leads to,
// nodes that bound what is under them, and the depth limit held however the emitters lie.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "accel/light_tree.h"

namespace rtwave {
namespace {

std::vector<LightBounds> randomTriangles(size_t n, uint32_t seed, float spread) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<LightBounds> lights;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 c{u(rng) * spread, u(rng) * spread, u(rng) * spread};
    const Vec3 p1 = c + Vec3{u(rng), u(rng), u(rng)} * 0.2f, p2 = c + Vec3{u(rng), u(rng), u(rng)} * 0.2f;
    lights.push_back(triangleLightBounds(c, p1, p2, std::exp(3 * u(rng)), i % 3 == 0));
  }
  return lights;
}

bool contains(const Aabb& outer, const Aabb& inner) {
  for (int a = 0; a < 3; ++a)
    if (inner.lo[a] < outer.lo[a] || inner.hi[a] > outer.hi[a]) return false;
  return true;
}

// The angle between two unit vectors, as the tree's cones measure it.
double angle(Vec3 a, Vec3 b) { return std::acos(std::clamp(double(dot(a, b)), -1.0, 1.0)); }

// Checks the subtree at `node` and returns the lights under it.
size_t checkSubtree(const LightTree& tree, const std::vector<LightBounds>& lights, uint32_t node, uint32_t depth,
                    std::vector<int>& seen) {
  const LightTree::Node& n = tree.nodes.at(node);
  if (n.leaf) {
    EXPECT_LT(n.link, lights.size());
    ++seen.at(n.link);
    EXPECT_LE(depth, tree.depth);
    // Its trail leads from the root to this leaf.
    uint32_t at = 0;
    for (uint32_t k = 0; !tree.nodes[at].leaf; ++k) at = (tree.trails[n.link] >> k & 1u) ? tree.nodes[at].link : at + 1;
    EXPECT_EQ(at, node);
    return 1;
  }
  EXPECT_GT(n.link, node + 1);
  const size_t under = checkSubtree(tree, lights, node + 1, depth + 1, seen) + checkSubtree(tree, lights, n.link, depth + 1, seen);
  for (uint32_t child : {node + 1, n.link}) {
    const LightBounds& c = tree.nodes[child].bounds;
    EXPECT_TRUE(contains(n.bounds.bounds, c.bounds));
    // The cone holds the child's cone (up to rounding).
    if (n.bounds.cosTheta > -1) EXPECT_LE(angle(n.bounds.w, c.w) + std::acos(double(c.cosTheta)), std::acos(double(n.bounds.cosTheta)) + 1e-3);
    EXPECT_TRUE(!c.twoSided || n.bounds.twoSided);
  }
  EXPECT_NEAR(n.bounds.phi, tree.nodes[node + 1].bounds.phi + tree.nodes[n.link].bounds.phi, 1e-5 * n.bounds.phi);
  return under;
}

TEST(LightTree, EveryEmitterIsInOneLeafItsTrailReachesAndNodesBoundTheirChildren) {
  for (size_t n : {1, 2, 3, 64, 1000}) {
    const std::vector<LightBounds> lights = randomTriangles(n, uint32_t(n), 10);
    const LightTree tree = buildLightTree(lights);
    ASSERT_EQ(tree.nodes.size(), 2 * n - 1);
    ASSERT_EQ(tree.trails.size(), n);
    std::vector<int> seen(n, 0);
    EXPECT_EQ(checkSubtree(tree, lights, 0, 0, seen), n);
    for (int s : seen) EXPECT_EQ(s, 1);
    double total = 0;
    for (const LightBounds& l : lights) total += l.phi;
    EXPECT_NEAR(tree.nodes[0].bounds.phi, total, 1e-5 * total);
  }
}

TEST(LightTree, SplitsPlaceFarApartGroupsInDifferentSubtrees) {
  // Two clusters 100 apart: the root's children are the clusters.
  std::vector<LightBounds> lights = randomTriangles(50, 1, 1);
  for (LightBounds b : randomTriangles(50, 2, 1)) {
    b.bounds.lo = b.bounds.lo + Vec3{100, 0, 0};
    b.bounds.hi = b.bounds.hi + Vec3{100, 0, 0};
    lights.push_back(b);
  }
  const LightTree tree = buildLightTree(lights);
  const Aabb& first = tree.nodes[1].bounds.bounds;
  const Aabb& second = tree.nodes[tree.nodes[0].link].bounds.bounds;
  EXPECT_TRUE(first.hi.x < 50 || first.lo.x > 50);
  EXPECT_TRUE(second.hi.x < 50 || second.lo.x > 50);
  EXPECT_NE(first.hi.x < 50, second.hi.x < 50);
}

TEST(LightTree, CoincidentOrTinyPowerEmittersStayWithinTheDepthLimit) {
  // 100k emitters at one point (no split separates them) and powers over 60 orders of magnitude.
  std::vector<LightBounds> same(100000, triangleLightBounds({0, 0, 0}, {1e-3f, 0, 0}, {0, 1e-3f, 0}, 1, false));
  std::vector<LightBounds> skewed = randomTriangles(20000, 7, 10);
  for (size_t i = 0; i < skewed.size(); ++i) skewed[i].phi = std::pow(10.0f, float(i % 61) - 30);
  for (const auto* lights : {&same, &skewed}) {
    const LightTree tree = buildLightTree(*lights);
    EXPECT_LE(tree.depth, kMaxLightTreeDepth);
    std::vector<int> seen(lights->size(), 0);
    EXPECT_EQ(checkSubtree(tree, *lights, 0, 0, seen), lights->size());
  }
}

TEST(LightTree, ConesOfOppositeNormalsCoverTheSphere) {
  const LightBounds up = triangleLightBounds({0, 0, 0}, {1, 0, 0}, {0, 0, -1}, 1, false);    // normal +y
  const LightBounds down = triangleLightBounds({0, 0, 0}, {0, 0, -1}, {1, 0, 0}, 1, false);  // normal -y
  EXPECT_NEAR(up.w.y, 1, 1e-6);
  EXPECT_NEAR(down.w.y, -1, 1e-6);
  EXPECT_LE(unionBounds(up, down).cosTheta, -1 + 1e-6);
  const LightBounds side = triangleLightBounds({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1, false);   // normal +x
  const LightBounds u = unionBounds(up, side);
  EXPECT_NEAR(std::acos(double(u.cosTheta)), 3.14159265 / 4, 1e-4);  // half of the right angle between them
  EXPECT_NEAR(dot(u.w, normalize(Vec3{1, 1, 0})), 1, 1e-4);
}

}  // namespace
}  // namespace rtwave
