// Temporal accumulation with reprojection (include/rtwave/trace/temporal.h), as `view` runs it: the
// camera moves every frame, the renderer starts over at new sample indices, and the frame is blended
// with the history reprojected through the first hits. What the same surface showed is kept, what
// was hidden is not (no ghosts), and the noise of a moving view falls.
#include <gtest/gtest.h>

#include <cmath>

#include "programs/aov_renderer.h"
#include "render/render_support.h"

namespace rtwave {
namespace {

// The camera of frame k: orbiting the origin at 4 (or `radius`) units, `degrees` a frame.
Camera orbit(int k, float degrees, float radius = 4) {
  const float a = float(k) * degrees * test::kPi / 180;
  return {{radius * std::sin(a), 0.3f, radius * std::cos(a)}, {0, 0, 0}, {0, 1, 0}, 40.0f};
}

// The last of `frames` frames of a view orbiting as `orbit` does, one sample each, temporally
// accumulated.
std::vector<float> movingView(const Scene& scene, uint32_t w, uint32_t h, int frames, float degrees, uint32_t maxDepth = 0) {
  test::PathTracerRig rig(scene, maxDepth);
  Renderer renderer(rig.device, rig.program, rig.gpuScene, {w, h});
  GuidedDenoiser filters(rig.device, rig.gpuScene, w, h, kDefaultRayStateBytes, GuidedDenoiser::kInteractiveAlbedoSamples,
                         FrameFilters{false, true});
  for (int k = 0; k < frames; ++k) {
    renderer.resetAccumulation(renderer.firstSample() + renderer.samples());
    renderer.renderFrame(orbit(k, degrees));
    renderer.waitFrame();
    filters.denoiseInPlace(renderer, orbit(k, degrees), true);
  }
  std::vector<float> out = renderer.readImage();
  rig.device.throwIfError();
  return out;
}

std::vector<float> still(const Scene& scene, const Camera& camera, uint32_t w, uint32_t h, uint32_t spp, uint32_t first,
                         uint32_t maxDepth = 0) {
  test::PathTracerRig rig(scene, maxDepth);
  RenderTargetDesc target{w, h};
  target.sampler = Sampler::Independent;
  Renderer renderer(rig.device, rig.program, rig.gpuScene, target);
  renderer.resetAccumulation(first);
  for (uint32_t s = 0; s < spp; ++s) renderer.renderFrame(camera);
  std::vector<float> out = renderer.readImage();
  rig.device.throwIfError();
  return out;
}

// An unlit red sphere before an unlit green wall: every pixel's colour is exact, so a history that
// leaked across the sphere's edge as the camera circles it (a ghost) shows at once.
TEST(Temporal, WhatWasHiddenIsNotTakenFromTheHistoryAndWhatWasSeenKeepsItsColour) {
  Material red, green;
  red.unlit = green.unlit = true;
  red.baseColorFactor = {1, 0, 0, 1};
  green.baseColorFactor = {0, 1, 0, 1};
  Scene scene = test::sphereScene(red, Environment{}, 48);
  scene.materials.push_back(green);
  MeshBuilder wall("wall");
  wall.quad({-20, -20, -3}, {20, -20, -3}, {20, 20, -3}, {-20, 20, -3}, 1);
  scene.meshes.push_back(wall.take());
  scene.instances.push_back({1, Mat3x4::identity(), 1, 0xFF});
  constexpr uint32_t w = 48, h = 32;
  constexpr int frames = 10;
  const std::vector<float> shown = movingView(scene, w, h, frames, 3.0f);
  const std::vector<float> truth = still(scene, orbit(frames - 1, 3.0f), w, h, 64, 1000);
  int pure = 0, red_ = 0;
  for (uint32_t y = 2; y + 2 < h; ++y)
    for (uint32_t x = 2; x + 2 < w; ++x) {
      // Pixels whose 5x5 neighbourhood is all one colour in the truth: two pixels from the edge. (A
      // pixel on the edge keeps its antialiased mix, and passes some of it to the next pixel as the
      // edge moves over it; the sphere moves two pixels a frame, so a ghost would lie far off.)
      bool uniform = true;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const size_t j = ((y + dy) * w + x + dx) * 4, i = (y * w + x) * 4;
          uniform = uniform && truth[j] == truth[i] && truth[j + 1] == truth[i + 1];
        }
      if (!uniform) continue;
      const size_t i = (y * w + x) * 4;
      ++pure;
      red_ += truth[i] > 0.5f;
      // A ghost would be the other colour, or half of it.
      ASSERT_NEAR(shown[i], truth[i], 0.02) << "red at " << x << "," << y;
      ASSERT_NEAR(shown[i + 1], truth[i + 1], 0.02) << "green at " << x << "," << y;
    }
  EXPECT_GT(pure, int(w * h / 3));
  EXPECT_GT(red_, 50) << "the sphere is in view";
}

// A diffuse sphere under a sky, path-traced one sample a frame while the camera circles it: after ten
// frames the temporally accumulated image has far less error than one frame's.
TEST(Temporal, AMovingViewsNoiseFalls) {
  Material grey;
  grey.metallic = 0;
  grey.baseColorFactor = {0.7f, 0.7f, 0.7f, 1};
  Environment sky;
  sky.color = {0.6f, 0.7f, 0.9f};
  const Scene scene = test::sphereScene(grey, sky, 48);
  constexpr uint32_t w = 48, h = 32;
  constexpr int frames = 10;
  const Camera last = orbit(frames - 1, 1.0f);
  const std::vector<float> shown = movingView(scene, w, h, frames, 1.0f, 3);
  const std::vector<float> raw = still(scene, last, w, h, 1, 5000, 3);
  const std::vector<float> truth = still(scene, last, w, h, 256, 10000, 3);
  double errShown = 0, errRaw = 0;
  for (size_t i = 0; i < size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c) {
      const double t = truth[i * 4 + c];
      errShown += std::pow(shown[i * 4 + c] - t, 2) / (t * t + 1e-2);
      errRaw += std::pow(raw[i * 4 + c] - t, 2) / (t * t + 1e-2);
    }
  EXPECT_LT(errShown, 0.35 * errRaw) << "relative squared error: temporal " << errShown << ", one frame " << errRaw;
}

}  // namespace
}  // namespace rtwave
