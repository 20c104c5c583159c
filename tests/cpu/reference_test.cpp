#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <thread>

#include "cpu/reference_tracer.h"
#include "scene/mesh_builder.h"
#include "support/random_rays.h"
#include "support/scenes.h"

namespace rtwave {
namespace {

using cpu::Hit;

// Runs f(i) for i in [0, n) on both cores.
template <typename F>
void parallelFor(size_t n, F f) {
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (size_t i = t; i < n; i += threads) f(i);
    });
  for (auto& th : pool) th.join();
}

// Relative difference in t below which two different hits count as a tie (see below).
constexpr double kTieTolerance = 1e-6;  // about 8 ulps

class ReferenceVsBruteForce : public ::testing::TestWithParam<std::string> {};

// The BVH traversal and the brute force use the same triangle test on the same object-space ray and
// the same tie rule (nearer, then lower instance, then lower primitive), so they agree exactly (same
// instance, same primitive, bit-identical t) except for ties within rounding. Any other difference
// is printed and fails.
TEST_P(ReferenceVsBruteForce, FortyThousandRandomRays) {
  const Scene scene = loadScene(GetParam());
  const SceneAccel accel = buildSceneAccel(scene);
  const cpu::BruteForceTracer brute(accel);
  const std::vector<Ray> rays = test::randomRays(scene, 40000, 42);
  std::vector<Hit> got(rays.size()), want(rays.size());
  std::vector<char> any(rays.size());
  parallelFor(rays.size(), [&](size_t i) {
    got[i] = cpu::traceClosest(accel, rays[i]);
    want[i] = brute.traceClosest(rays[i]);
    any[i] = cpu::traceAny(accel, rays[i]) ? 1 : 0;
  });
  size_t hits = 0, ties = 0, mismatches = 0, anyMismatches = 0;
  double worstTie = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    hits += want[i].hit();
    const bool same = got[i].instance == want[i].instance && got[i].primitive == want[i].primitive &&
                      (got[i].t == want[i].t || !want[i].hit());
    // A tie: both hit, at distances equal within kTieTolerance. These are rays through coincident
    // surfaces (touching boxes of the atrium's walls): the two triangles' t differ by an ulp or two, and
    // the box the traversal re-culls against (slab arithmetic) rounds differently from the triangle
    // test inside it, so the traversal may settle on the other of the two.
    const double relative = std::abs(double(got[i].t) - double(want[i].t)) / std::max(1e-6, double(want[i].t));
    const bool tie = !same && got[i].hit() && want[i].hit() && relative <= kTieTolerance;
    if (tie) {
      ++ties;
      worstTie = std::max(worstTie, relative);
    }
    if (!same && !tie && ++mismatches <= 10)
      ADD_FAILURE() << "ray " << i << ": BVH (instance " << got[i].instance << ", primitive " << got[i].primitive << ", t "
                    << got[i].t << ") vs brute force (" << want[i].instance << ", " << want[i].primitive << ", "
                    << want[i].t << ")";
    if (bool(any[i]) != want[i].hit() && ++anyMismatches <= 10)
      ADD_FAILURE() << "ray " << i << ": any-hit says " << bool(any[i]) << ", brute force " << want[i].hit();
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(anyMismatches, 0u);
  EXPECT_LE(ties, rays.size() / 10000) << "ties must stay rare (at most 0.01% of rays)";
  std::cout << test::shortName(GetParam()) << ": " << hits << " of " << rays.size() << " rays hit; " << ties
            << " ties within rounding (worst relative difference in t " << worstTie << ")\n";
  EXPECT_GT(hits, rays.size() / 4) << "too few hits for the comparison to mean much";
}

INSTANTIATE_TEST_SUITE_P(Scenes, ReferenceVsBruteForce, ::testing::ValuesIn(test::testSceneNames()), test::SceneParamName());

// Long parallel slivers along a diagonal of one plane, side by side: every triangle's box spans
// nearly the whole mesh, so no object split separates them, while a plane across the diagonal halves
// every box.
Mesh diagonalSlivers() {
  MeshBuilder b("slivers");
  for (int k = 0; k < 64; ++k) {
    const float o = 0.0625f * float(k) - 2.0f;
    b.triangle(b.vertex({-10, -10 + o, 0}, {}), b.vertex({10, 10 + o, 0}, {}), b.vertex({10, 10.05f + o, 0}, {}), 0);
  }
  return b.take();
}

// Spatial splits duplicate triangles into several leaves: closest and any hits must still be the brute
// force's, bit for bit, and the triangle tests per ray must fall (by 29% here).
TEST(SpatialSplits, DiagonalSliversTraceAsTheBruteForceWithFewerTests) {
  Scene scene;
  scene.meshes.push_back(diagonalSlivers());
  scene.materials.push_back({});
  scene.instances.push_back({0, Mat3x4::rotation(normalize(Vec3{1, 2, 3}), 0.4f), 0, 0xFF});
  const std::vector<Ray> rays = test::randomRays(scene, 20000, 5);
  uint64_t tests[2] = {0, 0};
  size_t records[2] = {0, 0};
  for (const bool spatial : {false, true}) {
    BlasBuildSettings settings;
    settings.spatialSplits = spatial;
    // Every plane here cuts every sliver, so each level of splits doubles the records: allow three.
    settings.spatialSplitBudget = 4.0f;
    const SceneAccel accel = buildSceneAccel(scene, settings);
    records[spatial] = accel.blas[0].triangles.size();
    const cpu::BruteForceTracer brute(accel);
    cpu::TraceCounters counters;
    size_t hits = 0, mismatches = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      const Hit got = cpu::traceClosest(accel, rays[i], 0xFF, &counters), want = brute.traceClosest(rays[i]);
      hits += want.hit();
      const bool same = got.instance == want.instance && got.primitive == want.primitive && (got.t == want.t || !want.hit());
      if ((!same || cpu::traceAny(accel, rays[i]) != want.hit()) && ++mismatches <= 5)
        ADD_FAILURE() << (spatial ? "spatial splits" : "object splits") << ", ray " << i << ": BVH primitive "
                      << got.primitive << " t " << got.t << " vs brute force " << want.primitive << " t " << want.t;
    }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_GT(hits, rays.size() / 4);
    tests[spatial] = counters.triangles;
  }
  EXPECT_EQ(records[false], 64u);
  EXPECT_GT(records[true], 64u) << "no triangle was split";
  EXPECT_LT(double(tests[true]), 0.8 * double(tests[false]))
      << "triangle tests with spatial splits " << tests[true] << ", without " << tests[false];
}

TEST(SpatialSplits, TheBudgetBoundsTheRecordsTheyAdd) {
  const Mesh mesh = diagonalSlivers();
  // Every plane cuts every sliver, so a split doubles its node's records: a budget below 1 allows none.
  for (const float budget : {0.0f, 0.5f, 1.0f, 2.5f}) {
    BlasBuildSettings settings;
    settings.spatialSplitBudget = budget;
    const Blas blas = buildBlas(mesh, settings);
    EXPECT_LE(blas.triangles.size(), size_t(64 + budget * 64)) << "budget " << budget;
    if (budget < 1) {
      EXPECT_EQ(blas.triangles.size(), 64u) << "budget " << budget;
    } else {
      EXPECT_GT(blas.triangles.size(), 64u) << "budget " << budget;
    }
  }
}

// A scene whose records fit maxRecordBytes only without spatial splits is built without them, and
// says so; one that fits with them keeps them.
TEST(SpatialSplits, ScenesOverTheRecordLimitAreBuiltWithoutThem) {
  Scene scene;
  scene.meshes.push_back(diagonalSlivers());
  scene.materials.push_back({});
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  const SceneAccel split = buildSceneAccel(scene);
  BlasBuildSettings plain;
  plain.spatialSplits = false;
  const SceneAccel unsplit = buildSceneAccel(scene, plain);
  ASSERT_GT(split.blasRecords.size(), unsplit.blasRecords.size());
  EXPECT_TRUE(split.notes.empty());

  BlasBuildSettings limited;
  limited.maxRecordBytes = unsplit.blasRecords.size() * sizeof(BlasRecord) + sizeof(BlasRecord);
  const SceneAccel fitted = buildSceneAccel(scene, limited);
  EXPECT_EQ(fitted.blasRecords.size(), unsplit.blasRecords.size());
  ASSERT_EQ(fitted.notes.size(), 1u);
  EXPECT_NE(fitted.notes[0].find("without spatial splits"), std::string::npos) << fitted.notes[0];

  limited.maxRecordBytes = split.blasRecords.size() * sizeof(BlasRecord) + sizeof(BlasRecord);
  EXPECT_EQ(buildSceneAccel(scene, limited).blasRecords.size(), split.blasRecords.size());
}

// A closed icosphere, subdivided: every edge is shared by two triangles.
Mesh icosphere(int subdivisions) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                             3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (Vec3& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto [it, inserted] = mid.emplace(key, uint32_t(v.size()));
      if (inserted) v.push_back(normalize((v[a] + v[b]) * 0.5f));
      return it->second;
    };
    std::vector<uint32_t> next;
    for (size_t i = 0; i < f.size(); i += 3) {
      const uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f = std::move(next);
  }
  Mesh m;
  m.name = "icosphere";
  m.positions = v;
  m.indices = f;
  m.triangleMaterial.assign(f.size() / 3, 0);
  return m;
}

// Rays aimed exactly at shared vertices and edge midpoints of closed meshes, entering the solid there
// (the direction points into every face that touches the point), must all hit: a watertight test lets
// nothing slip between two triangles. (A ray that only grazes a convex corner may miss by rounding;
// it never enters the mesh, so it proves nothing either way.)
TEST(Watertight, RaysAtSharedEdgesAndVerticesAllHit) {
  Scene scene;
  scene.meshes.push_back(icosphere(3));
  MeshBuilder cube("cube");
  cube.box({{-1, -1, -1}, {1, 1, 1}}, 0);
  scene.meshes.push_back(cube.take());
  scene.materials.push_back({});
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.instances.push_back({1, Mat3x4::translation({5, 0, 0}) * Mat3x4::rotation(normalize(Vec3{1, 2, 3}), 0.7f), 1, 0xFF});
  const SceneAccel accel = buildSceneAccel(scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  size_t rays = 0, misses = 0;
  for (uint32_t inst = 0; inst < scene.instances.size(); ++inst) {
    const Mesh& mesh = scene.meshes[scene.instances[inst].mesh];
    const Mat3x4& xf = scene.instances[inst].objectToWorld;
    auto corner = [&](size_t tri, int k) { return mesh.positions[mesh.indices[3 * tri + size_t(k)]]; };
    // Targets: each vertex, and each edge's midpoint, with the corners that must all be in a face
    // for the face to touch the target.
    struct Target {
      Vec3 point;
      std::vector<Vec3> corners;
    };
    std::vector<Target> targets;
    for (const Vec3& p : mesh.positions) targets.push_back({p, {p}});
    for (size_t t = 0; t < mesh.triangleCount(); ++t)
      for (int e = 0; e < 3; ++e) {
        const Vec3 a = corner(t, e), b = corner(t, (e + 1) % 3);
        targets.push_back({(a + b) * 0.5f, {a, b}});
      }
    for (const Target& target : targets) {
      std::vector<Vec3> normals;  // world-space normals of the faces touching the target
      for (size_t t = 0; t < mesh.triangleCount(); ++t) {
        bool touches = true;
        for (const Vec3& c : target.corners)
          touches = touches && (corner(t, 0) == c || corner(t, 1) == c || corner(t, 2) == c);
        if (touches)
          normals.push_back(normalize(cross(xf.transformVector(corner(t, 1) - corner(t, 0)),
                                            xf.transformVector(corner(t, 2) - corner(t, 0)))));
      }
      ASSERT_FALSE(normals.empty());
      const Vec3 point = xf.transformPoint(target.point);
      for (int k = 0, found = 0; k < 200 && found < 6; ++k) {
        const Vec3 dir = normalize(Vec3{unit(rng), unit(rng), unit(rng)} + Vec3{1e-3f, 0, 0});
        bool enters = true;
        for (const Vec3& n : normals) enters = enters && dot(dir, n) < -0.05f;
        if (!enters) continue;
        ++found;
        Ray ray;
        ray.origin = point - dir * 10.0f;
        ray.direction = dir;
        ++rays;
        const Hit hit = cpu::traceClosest(accel, ray);
        if (!hit.hit() && ++misses <= 10)
          ADD_FAILURE() << "ray at (" << point.x << ", " << point.y << ", " << point.z << ") of instance " << inst
                        << " slipped through";
      }
    }
  }
  EXPECT_GT(rays, 10000u);
  EXPECT_EQ(misses, 0u) << "of " << rays << " rays";
}

// Rays whose arithmetic is exact (axis-aligned and 45-degree directions, coordinates on a 1/8 grid)
// through the diagonals, edges and corners of a cube's faces: the edge functions come out exactly 0,
// the case a watertight test must count as a hit on at least one side.
TEST(Watertight, ExactlyOnEdgesAndCornersAllHit) {
  Scene scene;
  MeshBuilder cube("cube");
  cube.box({{-1, -1, -1}, {1, 1, 1}}, 0);
  scene.meshes.push_back(cube.take());
  scene.materials.push_back({});
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  const SceneAccel accel = buildSceneAccel(scene);
  size_t rays = 0, misses = 0;
  const Vec3 directions[] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                             {1, 0, -1}, {0, 1, -1}, {-1, -1, 0}};
  for (const Vec3& d : directions) {
    // Points on the plane through the cube's centre perpendicular to the main axis of d.
    const int axis = std::abs(d.x) > 0 ? 0 : std::abs(d.y) > 0 ? 1 : 2;
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int i = -8; i <= 8; ++i)
      for (int j = -8; j <= 8; ++j) {
        Vec3 p{0, 0, 0};
        p[u] = float(i) / 8.0f;
        p[v] = float(j) / 8.0f;
        // On the diagonals (|i| == |j|), the edges (|i| or |j| == 8) and corners of the faces.
        if (std::abs(i) != std::abs(j) && std::abs(i) != 8 && std::abs(j) != 8) continue;
        Ray ray;
        ray.origin = p - d * 4.0f;
        ray.direction = d;
        ++rays;
        if (!cpu::traceClosest(accel, ray).hit() && ++misses <= 10)
          ADD_FAILURE() << "ray from (" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z << ") along ("
                        << d.x << ", " << d.y << ", " << d.z << ") slipped through";
      }
  }
  EXPECT_EQ(misses, 0u) << "of " << rays << " rays";
}

// The visit order of a wide node's children: nearest entry first across the whole float line
// (negative distances come from rays with tMin < 0; -0 and +0 alike, since a GPU may make either), by
// slot within eight ulps; the boxes a ray starts in (entry == tMin) first, among them closest-hit
// queries by exit distance.
TEST(WideVisitKey, NearestEntryFirstThenExitOrSlot) {
  std::vector<float> ts = {-3.0e38f, -1e6f, -2.5f, -1.0f, -1e-30f, -0.0f, 0.0f, 1e-38f, 1e-30f, 0.5f, 1.0f, 2.5f, 1e6f, 3.0e38f};
  for (float t = -100.0f; t <= 100.0f; t += 0.37f) ts.push_back(t);
  std::sort(ts.begin(), ts.end(), [](float a, float b) { return a < b || (a == b && std::signbit(a) && !std::signbit(b)); });
  const float tMin = -3.4e38f;  // below every entry: the ray starts in none of the boxes
  auto eightUlpsApart = [](float a, float b) {
    return std::abs(double(b) - a) > 8 * double(std::nextafter(std::abs(b), 3.4e38f) - std::abs(b));
  };
  for (bool anyHit : {false, true}) {
    for (size_t i = 0; i < ts.size(); ++i) {
      for (uint32_t slot = 0; slot < 4; ++slot) {
        const uint32_t key = cpu::wideVisitKey(anyHit, tMin, ts[i], 3e38f, slot);
        EXPECT_EQ(key & 3u, slot);
        EXPECT_EQ(key, cpu::wideVisitKey(anyHit, tMin, ts[i], ts[i], slot)) << "the exit decides only where the ray starts in";
        if (slot > 0) {
        EXPECT_GT(key, cpu::wideVisitKey(anyHit, tMin, ts[i], 3e38f, slot - 1));
      }
      }
      if (i == 0) continue;
      const uint32_t before = cpu::wideVisitKey(anyHit, tMin, ts[i - 1], 1.0f, 0), after = cpu::wideVisitKey(anyHit, tMin, ts[i], 1.0f, 0);
      EXPECT_LE(before, after) << ts[i - 1] << " before " << ts[i];
      if (eightUlpsApart(ts[i - 1], ts[i])) {
        EXPECT_LT(cpu::wideVisitKey(anyHit, tMin, ts[i - 1], 1.0f, 3), after) << ts[i - 1] << " before " << ts[i];
      }
    }
    // Boxes the ray starts in come first, whatever their exit.
    for (float start : {-1.0f, 0.0f, 2.0f})
      EXPECT_LT(cpu::wideVisitKey(anyHit, start, start, 1e30f, 3), cpu::wideVisitKey(anyHit, start, std::nextafter(start, 1e30f), 1.0f, 0));
  }
  // Among those, closest-hit queries take the nearer exit first and any-hit queries the lower slot.
  EXPECT_LT(cpu::wideVisitKey(false, 0.0f, 0.0f, 1.0f, 3), cpu::wideVisitKey(false, 0.0f, 0.0f, 100.0f, 0));
  EXPECT_GT(cpu::wideVisitKey(true, 0.0f, 0.0f, 1.0f, 3), cpu::wideVisitKey(true, 0.0f, 0.0f, 100.0f, 0));
  EXPECT_LT(cpu::wideVisitKey(false, 0.0f, -0.0f, 1.0f, 3), cpu::wideVisitKey(false, 0.0f, 1e-30f, 1.0f, 0));
  for (bool anyHit : {false, true})
    for (uint32_t slot = 0; slot < 4; ++slot) {
      EXPECT_EQ(cpu::wideVisitKey(anyHit, -1.0f, -0.0f, 1.0f, slot), cpu::wideVisitKey(anyHit, -1.0f, 0.0f, 1.0f, slot));
      EXPECT_EQ(cpu::wideVisitKey(false, 0.0f, 0.0f, -0.0f, slot), cpu::wideVisitKey(false, 0.0f, 0.0f, 0.0f, slot));
    }
}

}  // namespace
}  // namespace rtwave
