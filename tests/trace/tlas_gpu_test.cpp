// GPU TLAS build == CPU twin, bit for bit: the same Morton codes and leaf order, the same bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "rtwave/accel/scene_accel.h"
#include "gpu/commands.h"
#include "gpu/test_device.h"
#include "scene/mesh_builder.h"
#include "rtwave/trace/gpu_scene.h"

namespace rtwave {
namespace {

// `n` instances of a unit cube, randomly rotated, scaled and placed (deterministic).
Scene randomInstances(uint32_t n, uint32_t seed) {
  Scene scene;
  MeshBuilder cube("cube");
  cube.box({{-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}}, 0);
  scene.meshes.push_back(cube.take());
  scene.materials.push_back({});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const float spread = 2.0f * std::cbrt(float(n));
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3 axis = normalize(Vec3{unit(rng), unit(rng), unit(rng)} + Vec3{0, 0, 1e-3f});
    const Mat3x4 xf = Mat3x4::translation({spread * unit(rng), spread * unit(rng), spread * unit(rng)}) *
                      Mat3x4::rotation(axis, 3.0f * unit(rng)) *
                      Mat3x4::scale({1.5f + unit(rng), 1.5f + unit(rng), 1.5f + unit(rng)});
    scene.instances.push_back({0, xf, i, 0xFF});
  }
  return scene;
}

// "byte 17: 3 vs 4, ..." for two records of the same type.
template <typename T>
std::string differingBytes(const T& got, const T& want) {
  std::string out;
  const auto* g = reinterpret_cast<const uint8_t*>(&got);
  const auto* w = reinterpret_cast<const uint8_t*>(&want);
  for (size_t i = 0; i < sizeof(T); ++i)
    if (g[i] != w[i]) out += "byte " + std::to_string(i) + ": " + std::to_string(g[i]) + " vs " + std::to_string(w[i]) + ", ";
  return out;
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// Builds the scene's TLAS on the GPU and compares every code, leaf and bound with the CPU twin.
void expectGpuMatchesTwin(const Scene& scene, TlasBuilder builder) {
  const size_t n = scene.instances.size();
  gpu::Device device = test::makeTestDevice();
  const SceneAccel accel = buildSceneAccel(scene, {}, builder);
  GpuScene gpuScene(device, scene, accel);
  gpu::CommandEncoder encoder(device, "tlas build");
  gpuScene.recordTlasBuild(encoder.get());
  device.submit(encoder.finish());
  const GpuTlas got = gpuScene.readTlas();
  const TlasBuild& want = accel.tlas;

  ASSERT_EQ(got.worldBounds.size(), n);
  for (uint32_t i = 0; i < n; ++i) {
    const Aabb& g = got.worldBounds[i];
    const Aabb& w = want.worldBounds[i];
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(bits(g.lo[a]), bits(w.lo[a])) << "instance " << i << " bounds lo[" << a << "]: " << g.lo[a] << " vs " << w.lo[a];
      ASSERT_EQ(bits(g.hi[a]), bits(w.hi[a])) << "instance " << i << " bounds hi[" << a << "]: " << g.hi[a] << " vs " << w.hi[a];
    }
  }
  for (uint32_t s = 0; s < want.paddedCount; ++s) {
    ASSERT_EQ(got.sortedCodes[s], want.sortedCodes[s]) << "slot " << s << " Morton code";
    ASSERT_EQ(got.sortedInstances[s], want.sortedInstances[s]) << "slot " << s << " instance";
  }
  ASSERT_EQ(got.nodes.size(), want.nodes.size());
  for (size_t k = 0; k < want.nodes.size(); ++k)
    ASSERT_EQ(std::memcmp(&got.nodes[k], &want.nodes[k], sizeof(BvhNode)), 0) << "node " << k;
  ASSERT_EQ(got.wideNodes.size(), want.wideNodes.size());
  for (size_t k = 0; k < want.wideNodes.size(); ++k)
    ASSERT_EQ(std::memcmp(&got.wideNodes[k], &want.wideNodes[k], sizeof(BvhWideNode)), 0)
        << "wide node " << k << ": " << differingBytes(got.wideNodes[k], want.wideNodes[k]);
  device.throwIfError();
}

class GpuTlasBuild : public ::testing::TestWithParam<std::tuple<uint32_t, TlasBuilder>> {};

TEST_P(GpuTlasBuild, MatchesTheCpuTwinBitForBit) {
  const auto [count, builder] = GetParam();
  expectGpuMatchesTwin(randomInstances(count, 99 + count), builder);
}

// Instances whose bounds overflow float or hold a NaN count as empty on both sides (no NaN reaches a
// float-to-integer conversion), and an axis whose centroid extent overflows gets Morton scale 0.
TEST(GpuTlasBuild, OverflowingInstancesAreEmptyOnBothSides) {
  Scene scene = randomInstances(40, 7);
  scene.instances[3].objectToWorld = Mat3x4::scale({3e38f, 3e38f, 3e38f}) * Mat3x4::translation({2, 0, 0});
  scene.instances[9].objectToWorld.m[2][2] = std::numeric_limits<float>::quiet_NaN();
  scene.instances[17].objectToWorld.m[0][3] = std::numeric_limits<float>::infinity();
  for (TlasBuilder builder : {TlasBuilder::Ploc, TlasBuilder::Lbvh}) expectGpuMatchesTwin(scene, builder);
  // Centroids at both ends of the float range: the x extent overflows (and PLOC's costs are infinite).
  scene.instances[3].objectToWorld = Mat3x4::translation({-3e38f, 0, 0});
  scene.instances[4].objectToWorld = Mat3x4::translation({3e38f, 0, 0});
  for (TlasBuilder builder : {TlasBuilder::Ploc, TlasBuilder::Lbvh}) expectGpuMatchesTwin(scene, builder);
}

// Nested cubes each twice the last: PLOC reaches its height cap and pairs the rest in order (the
// sweep rounds); the GPU makes the same tree. 5000 instances also take the spread rounds.
TEST(GpuTlasBuild, PlocAtItsHeightCapMatchesTheTwin) {
  for (uint32_t n : {300u, 5000u}) {
    Scene scene = randomInstances(n, 3);
    for (uint32_t i = 0; i < n; ++i) {
      const float size = std::ldexp(1.0f, int(i % 60) - 30);  // determinants within the non-singular range
      scene.instances[i].objectToWorld = Mat3x4::translation({float(i / 60), 0, 0}) * Mat3x4::scale({size, size, size});
    }
    const uint32_t cap = kMaxTlasDepth - uint32_t(std::ceil(std::log2(double(n))));
    ASSERT_GE(buildSceneAccel(scene).tlas.height, cap) << "the input is meant to reach the cap";
    expectGpuMatchesTwin(scene, TlasBuilder::Ploc);
  }
}

// Coincident instances: every merge costs the same, so the ties decide the tree; the GPU breaks them
// as the twin does (5000 also take the spread rounds).
TEST(GpuTlasBuild, CoincidentInstancesMatchTheTwin) {
  for (uint32_t n : {300u, 5000u}) {
    Scene scene = randomInstances(n, 3);
    for (Instance& instance : scene.instances) instance.objectToWorld = Mat3x4::identity();
    expectGpuMatchesTwin(scene, TlasBuilder::Ploc);
  }
}

INSTANTIATE_TEST_SUITE_P(InstanceCounts, GpuTlasBuild,
                         ::testing::Combine(::testing::Values(1u, 2u, 3u, 512u, 4097u, 8000u, 65536u),
                                            ::testing::Values(TlasBuilder::Ploc, TlasBuilder::Lbvh)),
                         [](const auto& info) {
                           return std::to_string(std::get<0>(info.param)) + "_" + tlasBuilderName(std::get<1>(info.param));
                         });

// Moving instances and building again gives the new twin.
TEST(GpuTlasBuild, RebuildAfterMovingInstances) {
  gpu::Device device = test::makeTestDevice();
  Scene scene = randomInstances(300, 5);
  SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  for (Instance& i : scene.instances) i.objectToWorld = Mat3x4::translation({3, -2, 1}) * i.objectToWorld;
  updateInstances(accel, scene.instances);
  gpuScene.setInstances(scene.instances);
  gpu::CommandEncoder encoder(device, "tlas build");
  gpuScene.recordTlasBuild(encoder.get());
  device.submit(encoder.finish());
  const GpuTlas got = gpuScene.readTlas();
  EXPECT_EQ(got.sortedInstances, accel.tlas.sortedInstances);
  ASSERT_EQ(got.nodes.size(), accel.tlas.nodes.size());
  EXPECT_EQ(std::memcmp(got.nodes.data(), accel.tlas.nodes.data(), got.nodes.size() * sizeof(BvhNode)), 0);
  ASSERT_EQ(got.wideNodes.size(), accel.tlas.wideNodes.size());
  EXPECT_EQ(std::memcmp(got.wideNodes.data(), accel.tlas.wideNodes.data(), got.wideNodes.size() * sizeof(BvhWideNode)), 0);
}

}  // namespace
}  // namespace rtwave
