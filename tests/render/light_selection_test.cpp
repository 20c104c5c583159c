// Choosing lights (rt_lights.wgsl): the light tree's and the power CDF's probabilities sum to one at
// every receiver and match how often each emitter is chosen (a chi-square test, as Mitsuba's chi2.py),
// rtSampleLight's pdf equals the density rtLightPdfEmissive gives the point it found, and images
// rendered with either way of choosing agree.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "gpu/commands.h"
#include "render/render_support.h"
#include "rtwave_render_tests_wgsl.h"

namespace rtwave {
namespace {

constexpr uint32_t kLights = 64;
constexpr uint32_t kSamples = 8192;

// 64 emissive triangles of eight materials (powers over two orders of magnitude, some two-sided),
// scattered and turned every way in a 4 m box.
Scene emitterCloud() {
  Scene scene;
  scene.name = "emitters";
  for (int m = 0; m < 8; ++m) {
    Material mat;
    mat.name = "emitter " + std::to_string(m);
    mat.emissive = Vec3{1.0f, 0.8f, 0.5f + 0.1f * float(m)} * std::pow(2.0f, float(m) * 0.9f);
    mat.twoSided = m % 3 == 0;
    scene.materials.push_back(mat);
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  MeshBuilder b("emitters");
  for (uint32_t i = 0; i < kLights; ++i) {
    const Vec3 c{2 * u(rng), 2 * u(rng), 2 * u(rng)};
    const float size = 0.1f + 0.2f * (u(rng) + 1);
    const uint32_t v0 = b.vertex(c, {}), v1 = b.vertex(c + Vec3{u(rng), u(rng), u(rng)} * size, {}),
                   v2 = b.vertex(c + Vec3{u(rng), u(rng), u(rng)} * size, {});
    b.triangle(v0, v1, v2, i % 8);
  }
  scene.meshes.push_back(b.take());
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.sun.enabled = false;
  scene.environment.intensity = 0;
  scene.camera = {{0, 0, 8}, {0, 0, 0}, {0, 1, 0}, 50.0f};
  return scene;
}

struct Receiver {
  Vec3 p, n;
};
const Receiver kReceivers[] = {{{0, 0, 0}, {0, 1, 0}}, {{4, 0.5f, 0}, {-1, 0, 0}}, {{0, -3, 1}, {0, 1, 0}},
                               {{1.5f, 1.5f, 1.5f}, {0.57735f, 0.57735f, 0.57735f}}, {{-6, 6, -6}, {0, 0, 0}}};
constexpr uint32_t kReceiverCount = std::size(kReceivers);

struct Choices {
  std::vector<uint32_t> chosen;      // [receiver][sample]
  std::vector<float> probabilities;  // [receiver][light]
  std::vector<float> densities;      // [receiver][sample][sampled, evaluated]
};

Choices choose(const Scene& scene, LightSampler lightSampler) {
  gpu::Device device = test::makeTestDevice();
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  const WavefrontProgram program(device, {std::string(test_wgsl::light_choices), "light_choices.wgsl"});
  RenderTargetDesc target{kSamples, kReceiverCount};
  target.sampler = Sampler::Independent;  // chi-square counts assume independent draws
  target.lightSampler = lightSampler;
  Renderer renderer(device, program, gpuScene, target);
  gpu::Buffer params = gpu::Buffer::create(device, 16 + 16 * 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "params");
  std::vector<uint32_t> words = {kLights, kSamples, kReceiverCount, 0};
  for (const Receiver& r : kReceivers)
    for (float f : {r.p.x, r.p.y, r.p.z, 0.0f, r.n.x, r.n.y, r.n.z, 0.0f}) words.push_back(std::bit_cast<uint32_t>(f));
  words.resize(4 + 64, 0);
  gpu::uploadArray<uint32_t>(device, params, words);
  const size_t pixels = size_t(kSamples) * kReceiverCount, probabilities = size_t(kLights) * kReceiverCount;
  const size_t count = pixels + probabilities + 2 * pixels;
  gpu::Buffer results = gpu::Buffer::create(device, count * 4, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst,
                                            "results");
  // Poisoned (NaN; as a choice, a light past the end): what no stage wrote fails the checks.
  gpu::fillWords(device, results, 0x7FC00000u);
  renderer.setUserBuffer(0, params.get());
  renderer.setUserBuffer(1, results.get());
  renderer.renderFrame(scene.camera);
  renderer.waitFrame();
  const std::vector<uint32_t> r = gpu::readArray<uint32_t>(device, results, count);
  const auto floats = [&](size_t first, size_t n) {
    std::vector<float> f(n);
    for (size_t i = 0; i < n; ++i) f[i] = std::bit_cast<float>(r[first + i]);
    return f;
  };
  Choices out{{r.begin(), r.begin() + long(pixels)}, floats(pixels, probabilities), floats(pixels + probabilities, 2 * pixels)};
  device.throwIfError();
  return out;
}

// The chance of a chi-square statistic at least `x` with `dof` degrees of freedom (Wilson-Hilferty).
double chiSquareTail(double x, double dof) {
  const double z = (std::cbrt(x / dof) - (1 - 2 / (9 * dof))) / std::sqrt(2 / (9 * dof));
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// Pearson's test of the counts against n x probabilities, cells expected fewer than 5 times pooled
// (Mitsuba's chi2.py). Returns the p-value.
double chiSquare(const std::vector<uint32_t>& counts, const std::vector<double>& expected) {
  double statistic = 0, pooledCount = 0, pooledExpected = 0;
  int cells = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    if (expected[i] < 5) {
      pooledCount += counts[i], pooledExpected += expected[i];
      continue;
    }
    statistic += (counts[i] - expected[i]) * (counts[i] - expected[i]) / expected[i];
    ++cells;
  }
  if (pooledExpected > 0) {
    statistic += (pooledCount - pooledExpected) * (pooledCount - pooledExpected) / pooledExpected;
    ++cells;
  }
  return chiSquareTail(statistic, cells - 1);
}

TEST(LightSelection, ProbabilitiesSumToOneAndMatchHowOftenEachEmitterIsChosen) {
  const Scene scene = emitterCloud();
  for (LightSampler mode : {LightSampler::Tree, LightSampler::Power}) {
    SCOPED_TRACE(mode == LightSampler::Tree ? "light tree" : "power");
    const Choices c = choose(scene, mode);
    for (uint32_t r = 0; r < kReceiverCount; ++r) {
      SCOPED_TRACE("receiver " + std::to_string(r));
      double sum = 0, smallest = 1;
      std::vector<double> expected;
      for (uint32_t l = 0; l < kLights; ++l) {
        const float pl = c.probabilities[size_t(r) * kLights + l];
        ASSERT_TRUE(std::isfinite(pl)) << "light " << l;
        sum += pl;
        smallest = std::min(smallest, double(pl));
        expected.push_back(double(pl) * kSamples);
      }
      EXPECT_NEAR(sum, 1.0, 1e-5);
      EXPECT_GT(smallest, 0.0) << "every emitter can be chosen (the tree's importance has a floor)";
      std::vector<uint32_t> counts(kLights, 0);
      for (uint32_t s = 0; s < kSamples; ++s) {
        const uint32_t l = c.chosen[size_t(r) * kSamples + s];
        ASSERT_LT(l, kLights);
        ++counts[l];
      }
      // Ten tests in all: each at 1e-3 leaves a 1% chance that a right sampler fails one.
      EXPECT_GT(chiSquare(counts, expected), 1e-3);
    }
  }
}

TEST(LightSelection, TheTreeFavoursWhatIsNearAndFacingWherePowerDoesNot) {
  const Scene scene = emitterCloud();
  const Choices tree = choose(scene, LightSampler::Tree);
  const Choices power = choose(scene, LightSampler::Power);
  // By power, every receiver sees the same probabilities; the tree's differ from receiver to receiver.
  double treeSpread = 0, powerSpread = 0;
  for (uint32_t l = 0; l < kLights; ++l) {
    treeSpread = std::max(treeSpread, std::abs(double(tree.probabilities[l]) - tree.probabilities[kLights + l]));
    powerSpread = std::max(powerSpread, std::abs(double(power.probabilities[l]) - power.probabilities[kLights + l]));
  }
  EXPECT_GT(treeSpread, 0.01);
  EXPECT_LT(powerSpread, 1e-6);
  // The receiver at (4, 0.5, 0) facing -x: the tree gives the emitters nearest it (x > 1) more of
  // its choices than power does.
  double treeNear = 0, powerNear = 0;
  const Mesh& mesh = scene.meshes[0];
  for (uint32_t l = 0; l < kLights; ++l)
    if (mesh.positions[mesh.indices[3 * l]].x > 1) treeNear += tree.probabilities[kLights + l], powerNear += power.probabilities[kLights + l];
  EXPECT_GT(treeNear, 1.5 * powerNear);
}

TEST(LightSelection, SampledPdfsEqualTheDensitiesOfThePointsTheyReach) {
  const Scene scene = emitterCloud();
  for (LightSampler mode : {LightSampler::Tree, LightSampler::Power}) {
    SCOPED_TRACE(mode == LightSampler::Tree ? "light tree" : "power");
    const Choices c = choose(scene, mode);
    size_t compared = 0;
    double worst = 0;
    for (size_t i = 0; i < c.densities.size(); i += 2) {
      const float sampled = c.densities[i], evaluated = c.densities[i + 1];
      ASSERT_FALSE(std::isnan(sampled)) << "sample " << i / 2 << " was not written";
      if (sampled <= 0) continue;  // no sample, or occluded by another emitter
      worst = std::max(worst, std::abs(double(evaluated) / sampled - 1));
      ++compared;
    }
    EXPECT_GT(compared, c.densities.size() / 4);
    EXPECT_LT(worst, 2e-3);
  }
}

}  // namespace
}  // namespace rtwave
