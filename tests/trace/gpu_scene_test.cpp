// GpuScene's fit to the device: textures over the storage binding limit are shrunk (their largest
// mip levels dropped, with a note) and still sampled.
#include <gtest/gtest.h>

#include "gpu/test_device.h"
#include "rtwave/loaders.h"
#include "rtwave/trace/gpu_scene.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {
namespace {

TEST(GpuScene, TexturesOverTheBindingLimitLoseTheirLargestLevels) {
  gpu::Device device = test::makeTestDevice();
  Scene scene = loadScene("triangle");
  // 40 textures of 1024x1024 with mips: ~210 MB, over a 128 MiB binding.
  Texture tex;
  tex.name = "grey";
  tex.mips.push_back({1024, 1024, std::vector<uint8_t>(size_t(1024) * 1024 * 4, 128)});
  tex.generateMips();
  scene.textures.assign(40, tex);
  scene.materials[0].baseColorTexture.index = 39;
  const SceneAccel accel = buildSceneAccel(scene);
  ASSERT_LT(device.limits().maxStorageBufferBindingSize, 40ull * 1024 * 1024 * 4 * 4 / 3);
  GpuScene gpuScene(device, scene, accel);
  ASSERT_EQ(gpuScene.notes().size(), 1u);
  EXPECT_NE(gpuScene.notes()[0].find("dropped"), std::string::npos) << gpuScene.notes()[0];

  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(rtBaseColor(hit).rgb); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(-1.0)); }
)";
  WavefrontProgram prog(device, {program, "test.wgsl", 1, true});
  Renderer renderer(device, prog, gpuScene, {16, 16});
  renderer.renderFrame(scene.camera);
  const auto image = renderer.readImage();
  // The centre sees the triangle: factor (0.9, 0.55, 0.2) x sRGB 128/255 decoded (0.2158).
  const float* c = &image[(8 * 16 + 8) * 4];
  EXPECT_NEAR(c[0], 0.9f * 0.2158f, 2e-3f);
  EXPECT_NEAR(c[1], 0.55f * 0.2158f, 2e-3f);
  device.throwIfError();
}

}  // namespace
}  // namespace rtwave
