// The pathtracer program against closed-form answers: a diffuse white furnace, the irradiance under an
// emissive square and punctual lights, and a floor under an importance-sampled HDR environment
// (materials_test.cpp holds the material lobes').
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "render/render_support.h"
#include "rtwave/rtwave.h"
#include "scene/mesh_builder.h"
#include "scene/mesh_utils.h"

namespace rtwave {
namespace {

using namespace test;

// A 100 m Lambertian floor of `albedo` at y = 0 in the dark (no environment, no sun), seen through a
// narrow camera looking down at the origin from above and in front.
Scene floorScene(const std::string& name, float albedo) {
  Scene scene;
  scene.name = name;
  MeshBuilder floor("floor");
  floor.quad({-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}, 0);
  scene.meshes.push_back(floor.take());
  Material m;
  m.baseColorFactor = {albedo, albedo, albedo, 1};
  scene.materials.push_back(m);
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.environment.color = {0, 0, 0};
  scene.sun.enabled = false;
  scene.camera = {{0, 1, 1}, {0, 0, 0}, {0, 1, 0}, 1.0f};
  return scene;
}

TEST(PathTracer, DiffuseWhiteFurnaceRendersAlbedoTimesEnvironment) {
  Material m;
  m.baseColorFactor = {0.2f, 0.5f, 0.8f, 1};  // Lambertian: metallic 0, specular 0
  Environment env;
  env.color = {0.7f, 1.0f, 1.3f};
  const Scene scene = sphereScene(m, env);
  const Rendered r = renderPathTraced(scene, 64, 64, 64);
  const SphereMeans means = sphereMeans(r, scene.camera);
  expectNear(means.inside, Vec3{0.2f * 0.7f, 0.5f * 1.0f, 0.8f * 1.3f}, 0.02f, "sphere");
  expectNear(means.outside, env.color, 1e-6f, "background");
}

// A dark diffuse floor under an emissive square facing down: the radiance of the floor point under
// the square's centre is albedo / pi x irradiance, E = 4 L A / sqrt(1 + A^2) atan(A / sqrt(1 + A^2))
// for a square of half-side a at height h, A = a / h.
// The firefly clamp is an option: off, the background is the environment's radiance; on, every
// contribution is scaled to the clamp with its hue kept, and the sphere's many small ones pass as they are.
TEST(PathTracer, FireflyClampScalesContributionsAboveItAndOnlyThose) {
  Material m;
  m.baseColorFactor = {0.5f, 0.5f, 0.5f, 1};
  Environment env;
  env.color = {5.0f, 2.5f, 1.0f};
  const Scene scene = sphereScene(m, env, 32);
  const SphereMeans off = sphereMeans(renderPathTraced(scene, 32, 32, 4), scene.camera);
  const SphereMeans on = sphereMeans(renderPathTraced(scene, 32, 32, 4, 0, Sampler::Sobol, 2.0f), scene.camera);
  expectNear(off.outside, env.color, 1e-6f, "background unclamped");
  expectNear(on.outside, Vec3{2.0f, 1.0f, 0.4f}, 1e-6f, "background clamped to 2, hue kept");
  // A convex sphere's path makes two contributions: its light sample and its bounce into the sky.
  EXPECT_LE(on.maxInside, 2 * 2.0f + 1e-5f);
  EXPECT_LT(on.maxInside, off.maxInside);
  EXPECT_LT(on.inside.x, off.inside.x);
}

TEST(PathTracer, FloorUnderAnEmissiveSquareMatchesItsIrradiance) {
  const float a = 0.5f, h = 1.0f, albedo = 0.5f;
  const Vec3 emission{5.0f, 4.0f, 3.0f};
  Scene scene = floorScene("emissive square", albedo);
  MeshBuilder light("light");
  light.quad({-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}, 1);  // faces down
  scene.meshes.push_back(light.take());
  Material lightMaterial;
  lightMaterial.baseColorFactor = {0, 0, 0, 1};
  lightMaterial.emissive = emission;
  scene.materials.push_back(lightMaterial);
  scene.instances.push_back({1, Mat3x4::identity(), 1, 0xFF});
  scene.camera = {{0, 0.6f, 1.2f}, {0, 0, 0}, {0, 1, 0}, 2.0f};  // a narrow view of the spot
  const Rendered r = renderPathTraced(scene, 16, 16, 256);
  const float A = a / h, s = A / std::sqrt(1 + A * A);
  const Vec3 irradiance = emission * (4 * s * std::atan(s));
  expectNear(r.mean(), irradiance * (albedo / kPi), 0.02f, "floor");
}

// A diffuse floor lit by one point light, one spot light (pointing at it, the floor inside its inner
// cone) and one directional light, each alone: albedo / pi x the irradiance they give.
TEST(PathTracer, FloorUnderPunctualLightsMatchesTheirIrradiance) {
  const float albedo = 0.5f, h = 2.0f;
  const Scene base = floorScene("punctual", albedo);  // looking at the point below the lights
  PunctualLight point;
  point.position = {0, h, 0};
  point.intensity = {8, 6, 4};
  PunctualLight spot = point;
  spot.type = PunctualLight::Type::Spot;
  spot.direction = {0, -1, 0};
  spot.innerConeAngle = 0.3f;
  spot.outerConeAngle = 0.5f;
  PunctualLight sunlike;
  sunlike.type = PunctualLight::Type::Directional;
  sunlike.direction = normalize(Vec3{0.6f, -0.8f, 0});  // 36.87 degrees from the vertical
  sunlike.intensity = {2, 3, 4};
  const Vec3 want[3] = {point.intensity * (albedo / kPi / (h * h)), spot.intensity * (albedo / kPi / (h * h)),
                        sunlike.intensity * (albedo / kPi * 0.8f)};
  const PunctualLight lights[3] = {point, spot, sunlike};
  for (int i = 0; i < 3; ++i) {
    Scene scene = base;
    scene.lights = {lights[i]};
    expectNear(renderPathTraced(scene, 8, 8, 4).mean(), want[i], 0.01f, "light " + std::to_string(i));
  }
}

// A normal map tilts the floor's shading normal: under a light from straight above, the floor's
// radiance falls by the cosine of the tilt the map encodes.
TEST(PathTracer, NormalMapTiltsTheShadingNormal) {
  const float albedo = 0.5f;
  Scene scene = floorScene("normal map", albedo);
  scene.meshes[0].tangents = computeVertexTangents(scene.meshes[0]);
  Texture map;
  map.name = "tilt";
  map.srgb = false;
  const uint8_t texel[4] = {200, 128, 230, 255};  // tangent space (0.569, 0.004, 0.804)
  map.mips.push_back({4, 4, std::vector<uint8_t>(64)});
  for (int i = 0; i < 16; ++i) std::copy(texel, texel + 4, map.mips[0].rgba.begin() + i * 4);
  map.generateMips();
  scene.textures.push_back(std::move(map));
  scene.materials[0].normalTexture.index = 0;
  PunctualLight above;
  above.type = PunctualLight::Type::Directional;
  above.direction = {0, -1, 0};
  above.intensity = {3, 3, 3};
  scene.lights = {above};
  const Vec3 local{200 / 255.0f * 2 - 1, 128 / 255.0f * 2 - 1, 230 / 255.0f * 2 - 1};
  const float cosTilt = local.z / length(local);
  expectNear(renderPathTraced(scene, 8, 8, 4).mean(), above.intensity * (albedo / kPi * cosTilt), 0.01f, "tilted");
  scene.materials[0].normalTexture.index = -1;
  expectNear(renderPathTraced(scene, 8, 8, 4).mean(), above.intensity * (albedo / kPi), 0.01f, "flat");
}

// A coarse smooth sphere (16 facets around; its winding faces inwards, its vertex normals outwards, as
// in many real files) lit from the side: near the terminator, where facets turn away from the light
// but the smooth normals still face it, the shading follows the smooth normal (no dark steps along
// facet edges), and the lit side matches albedo / pi x E x cos.
TEST(PathTracer, CoarseSmoothMeshesHaveASmoothShadowTerminator) {
  Material m;
  m.baseColorFactor = {0.8f, 0.8f, 0.8f, 1};
  Environment dark;
  dark.color = {0, 0, 0};
  Scene scene = sphereScene(m, dark, 16);
  // Turned by a quarter facet: the facet the terminator crosses faces slightly away from the light, so
  // shadow rays leaving it unsmoothed would hit it (55 of 278 band pixels went dark that way).
  scene.instances[0].objectToWorld = Mat3x4::rotation({0, 1, 0}, kPi / 32);
  PunctualLight side;
  side.type = PunctualLight::Type::Directional;
  side.direction = {-1, 0, 0};  // light arrives from +x
  side.intensity = {3, 3, 3};
  scene.lights = {side};
  const uint32_t size = 64;
  const Rendered r = renderPathTraced(scene, size, size, 4);
  size_t band = 0, dark_steps = 0;
  double got = 0, want = 0;
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const PixelOnSphere p = pixelOnUnitSphere(scene.camera, x, y, size, size);
      if (p.miss >= 0.85f) continue;
      const Vec3 n = p.normal;
      const float expected = 3.0f * 0.8f / kPi * std::max(0.0f, n.x);
      const float value = r.at(x, y).y;
      if (n.x > 0.05f && n.x < 0.3f) {
        ++band;
        if (value < 0.5f * expected) ++dark_steps;
      }
      if (n.x > 0.3f) {
        got += value;
        want += expected;
      }
    }
  EXPECT_GT(band, 20u);
  EXPECT_EQ(dark_steps, 0u) << "of " << band << " pixels near the terminator are much darker than smooth shading";
  EXPECT_NEAR(got, want, 0.05 * want);
}

// The sun is a disc: a floor point just inside the shadow edge of a blocker sees part of it. At 1 m
// below the edge and 3 cm inside, a 10-degree sun (angular radius a) is cut at b = atan(0.03) from its
// centre: the visible fraction of a uniform disc is (acos(b/a) - (b/a) sqrt(1 - (b/a)^2)) / pi; a
// point sun leaves it in full shadow.
TEST(PathTracer, SunDiscCastsPenumbrae) {
  Scene scene = floorScene("penumbra", 0.5f);
  MeshBuilder blocker("blocker");
  blocker.quad({-5, 1, 5}, {0, 1, 5}, {0, 1, -5}, {-5, 1, -5}, 1);
  scene.meshes.push_back(blocker.take());
  Material black;  // so that no light reaches the floor by way of the blocker
  black.baseColorFactor = {0, 0, 0, 1};
  scene.materials.push_back(black);
  scene.instances.push_back({1, Mat3x4::identity(), 1, 0xFF});
  scene.sun.enabled = true;
  scene.sun.direction = {0, 1, 0};
  scene.sun.color = {2, 2, 2};
  scene.camera = {{2.0f, 1.5f, 0}, {-0.03f, 0, 0}, {0, 1, 0}, 0.4f};
  const double a = 5.0 * kPi / 180, b = std::atan(0.03), r = b / a;
  const double visible = (std::acos(r) - r * std::sqrt(1 - r * r)) / kPi;
  const float unblocked = 2.0f * 0.5f / kPi;
  scene.sun.angularDiameterDegrees = 10.0f;
  EXPECT_NEAR(renderPathTraced(scene, 8, 8, 16).mean().y, unblocked * visible, 0.05 * unblocked * visible);
  scene.sun.angularDiameterDegrees = 0.0f;
  EXPECT_NEAR(renderPathTraced(scene, 8, 8, 2).mean().y, 0.0f, 1e-6f);
}

// An environment map too large for a binding is reduced (with a note), not refused.
TEST(PathTracer, LargeEnvironmentMapsAreReducedToFit) {
  Scene scene = floorScene("large map", 0.5f);
  EnvironmentMap& map = scene.environment.map;
  map.width = 4096;
  map.height = 2048;
  map.texels.assign(size_t(map.width) * map.height, Vec3{0.5f, 0.25f, 0.125f});
  scene.environment.color = {1, 1, 1};
  scene.camera = {{0, 1, 0}, {0, 2, 1}, {0, 1, 0}, 10.0f};  // looking up at the sky
  gpu::Device device = test::makeTestDevice();
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  bool noted = false;
  for (const std::string& note : gpuScene.notes()) noted = noted || note.find("environment map: reduced") != std::string::npos;
  EXPECT_TRUE(noted);
  const Rendered r = renderPathTraced(scene, 4, 4, 1);
  expectNear(r.mean(), Vec3{0.5f, 0.25f, 0.125f}, 1e-5f, "sky");
}

// An upward-facing diffuse floor under an HDR environment with a small bright spot: albedo / pi x the
// irradiance, integrated exactly over the map's texels (nearest lookup: piecewise constant).
TEST(PathTracer, FloorUnderAnHdrEnvironmentMatchesItsIrradiance) {
  EnvironmentMap map;
  map.width = 64;
  map.height = 32;
  map.texels.resize(size_t(map.width) * map.height);
  for (uint32_t y = 0; y < map.height; ++y)
    for (uint32_t x = 0; x < map.width; ++x) {
      Vec3 c{0.3f + 0.01f * float(x % 8), 0.4f, 0.5f - 0.01f * float(y)};
      if (x >= 20 && x < 22 && y >= 8 && y < 10) c = {400.0f, 300.0f, 200.0f};  // a sun-like spot
      map.texels[size_t(y) * map.width + x] = c;
    }
  double irradiance[3] = {0, 0, 0};
  for (uint32_t y = 0; y < map.height / 2; ++y) {  // the upper hemisphere
    const double t0 = kPi * y / map.height, t1 = kPi * (y + 1) / map.height;
    const double cosWeight = (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)) / 2 * (2 * kPi / map.width);
    for (uint32_t x = 0; x < map.width; ++x)
      for (int k = 0; k < 3; ++k) irradiance[k] += (&map.texels[size_t(y) * map.width + x].x)[k] * cosWeight;
  }
  Scene scene = floorScene("hdr floor", 0.5f);
  scene.environment.map = map;
  scene.environment.color = {1, 1, 1};
  scene.environment.intensity = 0.5f;
  scene.camera.fovYDegrees = 20.0f;
  const Rendered r = renderPathTraced(scene, 16, 16, 256);
  const float scale = 0.5f * 0.5f / kPi;  // intensity x albedo / pi
  expectNear(r.mean(), Vec3{float(irradiance[0]), float(irradiance[1]), float(irradiance[2])} * scale, 0.02f, "floor");
}

}  // namespace
}  // namespace rtwave
