// The sampler (SPEC §10, rt_sampling.wgsl): Sobol's strata in every pair of dimensions, values that
// depend on (pixel, sample index, dimension) alone, and lower error than independent samples where
// stratification should give it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "render/render_support.h"
#include "gpu/commands.h"
#include "rtwave_render_tests_wgsl.h"

namespace rtwave {
namespace {

constexpr uint32_t kDims = 8;

// rtSample1D of dimensions 0..7 for samples first..first+count-1 of every pixel of a width x height
// launch, as the program writes them: [pixel][sample][dimension].
std::vector<float> sampleValues(Sampler sampler, uint32_t width, uint32_t height, uint32_t samples, uint32_t first = 0,
                                uint64_t maxRayStateBytes = kDefaultRayStateBytes) {
  gpu::Device device = test::makeTestDevice();
  const Scene scene = test::sphereScene(Material{}, Environment{}, 8);
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  const WavefrontProgram program(device, {std::string(test_wgsl::sample_values), "sample_values.wgsl"});
  RenderTargetDesc target{width, height};
  target.maxRayStateBytes = maxRayStateBytes;
  target.sampler = sampler;
  Renderer renderer(device, program, gpuScene, target);
  const uint32_t room = first + samples;
  gpu::Buffer params = gpu::Buffer::create(device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "params");
  const uint32_t p[4] = {room, 0, 0, 0};
  gpu::uploadArray<uint32_t>(device, params, p);
  const size_t count = size_t(width) * height * room * kDims;
  gpu::Buffer values = gpu::Buffer::create(device, count * 4, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst,
                                           "values");
  gpu::fillWords(device, values, 0x7FC00000u);  // NaN: a value no stage wrote fails every check
  renderer.setUserBuffer(0, params.get());
  renderer.setUserBuffer(1, values.get());
  renderer.resetAccumulation(first);
  for (uint32_t s = 0; s < samples; ++s) renderer.renderFrame(scene.camera);
  renderer.waitFrame();
  std::vector<float> out = gpu::readArray<float>(device, values, count);
  device.throwIfError();
  return out;
}

// Whether the n = 2^m points (x[i], y[i]) fill every elementary interval of area 1/n once: cells of
// 2^a x 2^(m-a) for each a.
bool isNet(const std::vector<float>& x, const std::vector<float>& y, uint32_t m) {
  for (uint32_t a = 0; a <= m; ++a) {
    std::set<std::pair<uint32_t, uint32_t>> cells;
    for (size_t i = 0; i < x.size(); ++i) {
      if (!(x[i] >= 0 && x[i] < 1 && y[i] >= 0 && y[i] < 1)) return false;
      cells.insert({uint32_t(x[i] * float(1u << a)), uint32_t(y[i] * float(1u << (m - a)))});
    }
    if (cells.size() != x.size()) return false;
  }
  return true;
}

TEST(Sampler, SobolPairsAreNetsInEveryPixelAndIndependentOnesAreNot) {
  const uint32_t w = 3, h = 2, m = 6, n = 1u << m;
  for (Sampler sampler : {Sampler::Sobol, Sampler::Independent}) {
    const std::vector<float> v = sampleValues(sampler, w, h, n);
    uint32_t nets = 0, pairs = 0;
    for (uint32_t p = 0; p < w * h; ++p)
      for (uint32_t d = 0; d < kDims; d += 2) {
        std::vector<float> x, y;
        for (uint32_t s = 0; s < n; ++s) {
          x.push_back(v[(size_t(p) * n + s) * kDims + d]);
          y.push_back(v[(size_t(p) * n + s) * kDims + d + 1]);
        }
        nets += isNet(x, y, m) ? 1 : 0;
        // And the first 16 samples alone: a net of their own.
        nets += isNet({x.begin(), x.begin() + 16}, {y.begin(), y.begin() + 16}, 4) ? 1 : 0;
        pairs += 2;
      }
    if (sampler == Sampler::Sobol) EXPECT_EQ(nets, pairs) << "every pair of every pixel, at 64 and 16 samples";
    else EXPECT_LT(nets, pairs / 10) << "white noise is not stratified";
  }
}

TEST(Sampler, ValuesDependOnPixelSampleAndDimensionOnly) {
  const uint32_t w = 24, h = 16, n = 8;
  const std::vector<float> whole = sampleValues(Sampler::Sobol, w, h, n);
  // Traced in tiles, and as two sample ranges starting at their own indices: the same values.
  const std::vector<float> tiled = sampleValues(Sampler::Sobol, w, h, n, 0, 24 * 1024);
  EXPECT_EQ(tiled, whole);
  const std::vector<float> later = sampleValues(Sampler::Sobol, w, h, n / 2, n / 2);
  for (uint32_t p = 0; p < w * h; ++p)
    for (uint32_t s = n / 2; s < n; ++s)
      for (uint32_t d = 0; d < kDims; ++d)
        ASSERT_EQ(later[(size_t(p) * n + s) * kDims + d], whole[(size_t(p) * n + s) * kDims + d]) << p << " " << s << " " << d;
  // Pixels and dimensions are decorrelated: no two pixels' or pairs' first values coincide often.
  std::set<float> firsts;
  for (uint32_t p = 0; p < w * h; ++p) firsts.insert(whole[size_t(p) * n * kDims]);
  EXPECT_GT(firsts.size(), w * h * 9 / 10);
}

// Direct light from an area light onto a diffuse floor (NEE and BSDF samples, MIS): at 16 spp Sobol's
// per-pixel error is well below independent samples' (SPEC goal: 1.5x lower relative MSE), and
// both are unbiased.
TEST(Sampler, SobolHasLowerErrorThanIndependentOnDirectLight) {
  const float a = 0.5f, h = 1.0f, albedo = 0.5f;
  const Vec3 emission{5.0f, 4.0f, 3.0f};
  Scene scene;
  MeshBuilder floor("floor"), light("light");
  floor.quad({-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}, 0);
  light.quad({-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}, 1);  // faces down
  scene.meshes = {floor.take(), light.take()};
  Material floorMaterial, lightMaterial;
  floorMaterial.baseColorFactor = {albedo, albedo, albedo, 1};
  lightMaterial.baseColorFactor = {0, 0, 0, 1};
  lightMaterial.emissive = emission;
  scene.materials = {floorMaterial, lightMaterial};
  scene.instances = {{0, Mat3x4::identity(), 0, 0xFF}, {1, Mat3x4::identity(), 1, 0xFF}};
  scene.environment.color = {0, 0, 0};
  scene.sun.enabled = false;
  scene.camera = {{0, 0.6f, 1.2f}, {0, 0, 0}, {0, 1, 0}, 2.0f};  // the floor right below the light
  const float A = a / h, s = A / std::sqrt(1 + A * A);
  const Vec3 expected = emission * (4 * s * std::atan(s)) * (albedo / test::kPi);
  double relMse[2] = {0, 0};
  for (Sampler sampler : {Sampler::Sobol, Sampler::Independent}) {
    const test::Rendered r = test::renderPathTraced(scene, 32, 32, 16, 0, sampler);
    double sum = 0;
    for (uint32_t y = 0; y < r.height; ++y)
      for (uint32_t x = 0; x < r.width; ++x)
        for (int c = 0; c < 3; ++c) {
          const Vec3 got = r.at(x, y);
          const double e = ((&got.x)[c] - (&expected.x)[c]) / (&expected.x)[c];
          sum += e * e;
        }
    relMse[sampler == Sampler::Sobol ? 0 : 1] = sum / (3.0 * r.width * r.height);
    test::expectNear(r.mean(), expected, 0.02f, sampler == Sampler::Sobol ? "sobol" : "independent");
  }
  std::cout << "relMSE at 16 spp: sobol " << relMse[0] << ", independent " << relMse[1] << " (" << relMse[1] / relMse[0] << "x)\n";
  EXPECT_LT(relMse[0] * 1.5, relMse[1]);
}

}  // namespace
}  // namespace rtwave
