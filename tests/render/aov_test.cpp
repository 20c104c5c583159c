// The AOVs a denoiser takes (SPEC §10): albedo and normal at the first non-specular hit, through
// mirrors and clear glass, against what the scene says they are.
#include <gtest/gtest.h>

#include <cmath>

#include "programs/aov_renderer.h"
#include "render/render_support.h"

namespace rtwave {
namespace {

// The AOV program's output for `kind`, RGBA per pixel (NaN-poisoned first: a pixel no stage wrote fails).
std::vector<float> renderAov(const Scene& scene, Aov kind, uint32_t width, uint32_t height) {
  gpu::Device device = test::makeTestDevice();
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  const std::unique_ptr<WavefrontProgram> program = compileAovProgram(device);
  AovRenderer aovs(device, *program, gpuScene, width, height);
  std::vector<float> v = aovs.render(kind, scene.camera);
  device.throwIfError();
  return v;
}

Vec3 pixel(const std::vector<float>& v, uint32_t width, uint32_t x, uint32_t y) {
  const float* p = &v[(size_t(y) * width + x) * 4];
  return {p[0], p[1], p[2]};
}

void expectVec(Vec3 got, Vec3 want, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, 1e-4f) << what;
  EXPECT_NEAR(got.y, want.y, 1e-4f) << what;
  EXPECT_NEAR(got.z, want.z, 1e-4f) << what;
}

// The camera looks down -z at a surface across the view at z = 0 whose normal is (0, 1, 1)/sqrt 2:
// a mirror sends the rays straight up, to a blue ceiling at y = 3 that faces down. Behind a thin
// clear glass pane at z = 1, a red diffuse wall at z = -4.
Scene specularScene(const Material& front) {
  Scene scene;
  MeshBuilder tilted("tilted"), ceiling("ceiling");
  tilted.quad({-3, -3, 3}, {3, -3, 3}, {3, 3, -3}, {-3, 3, -3}, 0);
  ceiling.quad({-20, 3, -20}, {20, 3, -20}, {20, 3, 20}, {-20, 3, 20}, 1);
  scene.meshes = {tilted.take(), ceiling.take()};
  Material blue;
  blue.baseColorFactor = {0.2f, 0.6f, 0.9f, 1};
  scene.materials = {front, blue};
  scene.instances = {{0, Mat3x4::identity(), 0, 0xFF}, {1, Mat3x4::identity(), 0, 0xFF}};
  scene.sun.enabled = false;
  scene.camera = {{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 10.0f};
  return scene;
}

TEST(Aov, AlbedoAndNormalFollowAMirrorToTheSurfaceItShows) {
  Material mirror;
  mirror.baseColorFactor = {0.9f, 0.8f, 0.7f, 1};
  mirror.metallic = 1;
  mirror.roughness = 0;
  const Scene scene = specularScene(mirror);
  const uint32_t w = 9, h = 9;
  const std::vector<float> albedo = renderAov(scene, Aov::Albedo, w, h);
  const std::vector<float> normal = renderAov(scene, Aov::Normal, w, h);
  const std::vector<float> depth = renderAov(scene, Aov::Depth, w, h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const std::string at = "pixel " + std::to_string(x) + "," + std::to_string(y);
      expectVec(pixel(albedo, w, x, y), Vec3{0.9f * 0.2f, 0.8f * 0.6f, 0.7f * 0.9f}, "albedo: the mirror's tint x the ceiling, " + at);
      expectVec(pixel(normal, w, x, y), Vec3{0, -1, 0}, "normal: the ceiling's, " + at);
      EXPECT_LT(pixel(depth, w, x, y).x, 6.0f) << "depth stays the first hit's, " + at;
    }
  // A rough metal is no mirror: its own colour and normal.
  Material rough = mirror;
  rough.roughness = 0.5f;
  const Scene roughScene = specularScene(rough);
  expectVec(pixel(renderAov(roughScene, Aov::Albedo, w, h), w, 4, 4), Vec3{0.9f, 0.8f, 0.7f}, "rough metal albedo");
  expectVec(pixel(renderAov(roughScene, Aov::Normal, w, h), w, 4, 4), normalize(Vec3{0, 1, 1}), "rough metal normal");
}

TEST(Aov, AlbedoAndNormalSeeThroughClearGlassAndMissesAreZero) {
  Scene scene;
  MeshBuilder pane("pane"), wall("wall");
  pane.quad({-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, 0);
  wall.quad({-10, -10, -4}, {10, -10, -4}, {10, 10, -4}, {-10, 10, -4}, 1);
  scene.meshes = {pane.take(), wall.take()};
  Material glass, red;
  glass.baseColorFactor = {0.5f, 1.0f, 1.0f, 1};
  glass.transmission = 1;
  glass.roughness = 0;
  glass.thickness = 0;  // thin-walled
  red.baseColorFactor = {0.8f, 0.1f, 0.1f, 1};
  scene.materials = {glass, red};
  scene.instances = {{0, Mat3x4::identity(), 0, 0xFF}, {1, Mat3x4::identity(), 0, 0xFF}};
  scene.sun.enabled = false;
  scene.camera = {{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 60.0f};
  const uint32_t w = 33, h = 33;
  const std::vector<float> albedo = renderAov(scene, Aov::Albedo, w, h);
  const std::vector<float> normal = renderAov(scene, Aov::Normal, w, h);
  expectVec(pixel(albedo, w, 16, 16), Vec3{0.4f, 0.1f, 0.1f}, "through the pane: its tint x the wall");
  expectVec(pixel(normal, w, 16, 16), Vec3{0, 0, 1}, "the wall's normal");
  expectVec(pixel(albedo, w, 1, 16), Vec3{0.8f, 0.1f, 0.1f}, "beside the pane: the wall");
  // Above the wall's top edge the rays miss: zero, as OIDN takes "no surface".
  scene.camera = {{0, 0, 5}, {0, 30, -4}, {0, 1, 0}, 20.0f};
  expectVec(pixel(renderAov(scene, Aov::Albedo, w, h), w, 16, 2), Vec3{0, 0, 0}, "miss albedo");
  expectVec(pixel(renderAov(scene, Aov::Normal, w, h), w, 16, 2), Vec3{0, 0, 0}, "miss normal");
}

}  // namespace
}  // namespace rtwave
