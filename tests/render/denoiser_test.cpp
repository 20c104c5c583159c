// The built-in denoiser (SPEC §10, src/trace/denoise.wgsl) on images whose answer is known: a
// constant stays constant, noise goes, geometric and texture edges stay sharp, what no ray hit is
// kept, non-finite input never comes out, and a rendered image keeps its brightness.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "programs/aov_renderer.h"
#include "render/render_support.h"

namespace rtwave {
namespace {

constexpr uint32_t W = 48, H = 32;

struct Images {
  std::vector<float> color, albedo, normal;
  Images() : color(W * H * 4, 0.0f), albedo(W * H * 4, 1.0f), normal(W * H * 4, 0.0f) {}
  void set(uint32_t x, uint32_t y, Vec3 c, Vec3 a, Vec3 n, float distance) {
    float* p = &color[(y * W + x) * 4];
    p[0] = c.x, p[1] = c.y, p[2] = c.z, p[3] = 1;
    float* q = &albedo[(y * W + x) * 4];
    q[0] = a.x, q[1] = a.y, q[2] = a.z, q[3] = 1;
    float* r = &normal[(y * W + x) * 4];
    r[0] = n.x, r[1] = n.y, r[2] = n.z, r[3] = distance;
  }
};

float at(const std::vector<float>& v, uint32_t x, uint32_t y, int c = 0) { return v[(y * W + x) * 4 + uint32_t(c)]; }

std::vector<float> denoise(const Images& in) {
  gpu::Device device = test::makeTestDevice();
  Denoiser denoiser(device, W, H);
  std::vector<float> out = denoiser.denoise(in.color, in.albedo, in.normal);
  device.throwIfError();
  return out;
}

TEST(Denoiser, ConstantStaysConstantAndNoiseGoes) {
  Images flat, noisy;
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.2f);
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      flat.set(x, y, {0.7f, 0.4f, 0.2f}, {0.5f, 0.5f, 0.5f}, {0, 0, 1}, 3.0f);
      noisy.set(x, y, Vec3{0.5f, 0.5f, 0.5f} * std::max(0.0f, 1.0f + noise(rng)), {0.5f, 0.5f, 0.5f}, {0, 0, 1}, 3.0f);
    }
  const std::vector<float> out = denoise(flat);
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      ASSERT_NEAR(at(out, x, y, 0), 0.7f, 1e-5f) << x << "," << y;
      ASSERT_NEAR(at(out, x, y, 2), 0.2f, 1e-5f) << x << "," << y;
    }
  const std::vector<float> smooth = denoise(noisy);
  double before = 0, after = 0;
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      before += std::pow(at(noisy.color, x, y) - 0.5, 2);
      after += std::pow(at(smooth, x, y) - 0.5, 2);
    }
  EXPECT_LT(after * 10, before) << "the squared error drops tenfold";
}

// Noisy lighting on two planes meeting at x = 24 (their normals differ), and on one plane a checker
// of albedos: the denoised image keeps both edges where they are.
TEST(Denoiser, GeometricAndTextureEdgesStaySharp) {
  Images in;
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.3f);
  const auto albedoAt = [](uint32_t x, uint32_t y) { return ((x / 4 + y / 4) % 2) != 0 ? 0.9f : 0.1f; };
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      const bool left = x < W / 2;
      const float irradiance = (left ? 1.0f : 0.2f) * std::max(0.0f, 1.0f + noise(rng));
      const float a = left ? albedoAt(x, y) : 0.5f;
      in.set(x, y, Vec3{a, a, a} * irradiance, {a, a, a}, left ? Vec3{0, 0, 1} : Vec3{1, 0, 0}, 3.0f);
    }
  const std::vector<float> out = denoise(in);
  for (uint32_t y = 2; y < H - 2; ++y) {
    // Left of the fold the lighting is 1, right of it 0.2: the columns beside it keep them.
    EXPECT_NEAR(at(out, W / 2, y), 0.5f * 0.2f, 0.04f) << "right of the fold, row " << y;
    for (uint32_t x = 0; x < W / 2; ++x)
      ASSERT_NEAR(at(out, x, y), albedoAt(x, y) * 1.0f, 0.15f) << "the checker at " << x << "," << y;
  }
}

TEST(Denoiser, WhatNoRayHitIsKeptAndNonFiniteInputIsZero) {
  Images in;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      if (y < H / 2) in.set(x, y, {0.3f, 0.6f, 0.9f}, {0, 0, 0}, {0, 0, 0}, 0.0f);  // sky: nothing hit
      else in.set(x, y, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0, 1, 0}, 2.0f);
    }
  in.set(10, H - 4, {nan, inf, -inf}, {0.5f, 0.5f, 0.5f}, {0, 1, 0}, 2.0f);
  const std::vector<float> out = denoise(in);
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(at(out, x, y, c))) << x << "," << y;
      if (y < H / 2) ASSERT_EQ(at(out, x, y, 1), 0.6f) << "the sky as it was, " << x << "," << y;
    }
  EXPECT_LT(at(out, 10, H - 4), 0.5f) << "the bad pixel counts as black, blended with its neighbours";
  EXPECT_GT(at(out, 10, H - 4), 0.2f);
}

// A floor of tiles about a pixel wide (albedo 0.9 and 0.1, vertex colours) under a uniform sky,
// path-traced at 16 spp: most pixels mix both albedos. Demodulating by an albedo seen at the pixel's
// centre alone made such pixels outliers that the filter spread (+20% on the atrium's floor); the
// guide averaged where the image's samples pass keeps the mean.
TEST(Denoiser, KeepsTheBrightnessOfAnAntialiasedCheckerOfPixelSizedTiles) {
  Scene scene;
  scene.name = "checker";
  MeshBuilder b("checker");
  constexpr int kTiles = 48;
  for (int i = 0; i < kTiles; ++i)
    for (int j = 0; j < kTiles; ++j) {
      const float x0 = -3 + 6.0f * float(i) / kTiles, x1 = -3 + 6.0f * float(i + 1) / kTiles;
      const float z0 = -3 + 6.0f * float(j) / kTiles, z1 = -3 + 6.0f * float(j + 1) / kTiles;
      b.quad({x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, {x0, 0, z0}, 0);
    }
  Mesh mesh = b.take();
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const float c = ((v / 4 + v / 4 / kTiles) % 2) != 0 ? 0.9f : 0.1f;  // four vertices a tile
    mesh.colors.push_back({c, c, c, 1});
  }
  scene.meshes.push_back(std::move(mesh));
  Material grey;
  grey.metallic = 0;
  scene.materials.push_back(grey);
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.sun.enabled = false;
  scene.environment.color = {1, 1, 1};
  scene.camera = {{0, 2.5f, 3.5f}, {0, 0, 0}, {0, 1, 0}, 45.0f};

  test::PathTracerRig rig(scene, 2);
  constexpr uint32_t w = 64, h = 40;
  Renderer renderer(rig.device, rig.program, rig.gpuScene, {w, h});
  for (int s = 0; s < 16; ++s) renderer.renderFrame(scene.camera);
  const std::vector<float> raw = renderer.readImage();
  GuidedDenoiser denoiser(rig.device, rig.gpuScene, w, h);
  const std::vector<float> out = denoiser.denoise(raw, scene.camera);
  rig.device.throwIfError();
  double before = 0, after = 0;
  for (size_t i = 0; i < size_t(w) * h; ++i) before += raw[i * 4 + 1], after += out[i * 4 + 1];
  EXPECT_NEAR(after / before, 1.0, 0.03);
}

// The renderer's per-pixel variance of the mean's luminance (the denoiser's noise estimate): none
// after one sample, none where every sample sees the same sky, and shrinking as 1/N on a diffuse
// sphere lit by it.
TEST(Denoiser, RendererVarianceOfTheMeanFallsAsOneOverTheSamples) {
  Material diffuse;
  diffuse.metallic = 0;
  diffuse.baseColorFactor = {0.8f, 0.8f, 0.8f, 1};
  Environment sky;
  sky.color = {0.5f, 0.6f, 0.7f};
  const Scene scene = test::sphereScene(diffuse, sky, 32);
  test::PathTracerRig rig(scene, 3);
  constexpr uint32_t w = 32, h = 32;
  RenderTargetDesc target{w, h};
  target.sampler = Sampler::Independent;  // the spread of independent samples over N is the mean's variance
  Renderer renderer(rig.device, rig.program, rig.gpuScene, target);
  std::vector<std::vector<float>> variances;
  for (uint32_t spp = 1; spp <= 64; ++spp) {
    renderer.renderFrame(scene.camera);
    if (spp == 1 || spp == 4 || spp == 64) variances.push_back(renderer.readLuminanceVariance());
  }
  rig.device.throwIfError();
  for (float v : variances[0]) ASSERT_EQ(v, -1.0f) << "one sample has no spread";
  // The corner sees the sky alone; the centre the sphere.
  EXPECT_LT(std::abs(variances[1][0]), 1e-9f);
  std::vector<float> ratios;
  for (uint32_t y = 12; y < 20; ++y)
    for (uint32_t x = 12; x < 20; ++x) {
      const size_t i = y * w + x;
      ASSERT_GT(variances[1][i], 0.0f);
      ratios.push_back(variances[1][i] / variances[2][i]);
    }
  std::sort(ratios.begin(), ratios.end());
  EXPECT_NEAR(ratios[ratios.size() / 2], 16.0f, 6.0f) << "from 4 to 64 samples, the median pixel's variance over 16";
}

}  // namespace
}  // namespace rtwave
