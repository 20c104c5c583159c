#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "rtwave/accel/scene_accel.h"
#include "cpu/reference_tracer.h"
#include "rtwave/loaders.h"

namespace rtwave {
namespace {

TEST(ProceduralScenes, TriangleIsOneTriangleOneInstance) {
  const Scene s = makeProceduralScene("triangle");
  EXPECT_EQ(s.meshTriangleCount(), 1u);
  EXPECT_EQ(s.instances.size(), 1u);
}

TEST(ProceduralScenes, CubesHaveNCubedInstancesOfOneMesh) {
  for (int n : {1, 8, 16, 20}) {
    const Scene s = makeProceduralScene("cubes:" + std::to_string(n));
    EXPECT_EQ(s.instances.size(), size_t(n) * n * n);
    EXPECT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshTriangleCount(), 12u);
  }
}

TEST(ProceduralScenes, AtriumIsSponzaSized) {
  const Scene s = makeProceduralScene("atrium");
  const size_t triangles = s.instancedTriangleCount();
  EXPECT_GT(triangles, 220000u);
  EXPECT_LT(triangles, 290000u);
  EXPECT_GT(s.instances.size(), 500u);
  EXPECT_GE(s.textures.size(), 4u);
  const Aabb b = s.worldBounds();
  EXPECT_NEAR(b.extent().x, 36.0f, 2.0f);
  EXPECT_NEAR(b.extent().y, 11.6f, 1.0f);
  EXPECT_NEAR(b.extent().z, 17.8f, 2.0f);
  bool anyTwoSided = false;
  for (const Material& m : s.materials) anyTwoSided = anyTwoSided || m.twoSided;
  EXPECT_TRUE(anyTwoSided) << "the cloth banners are two-sided";
  EXPECT_GT(s.sun.direction.y, 0.5f) << "the sun shines down through the open roof";
}

TEST(ProceduralScenes, AreDeterministic) {
  const Scene a = makeProceduralScene("atrium"), b = makeProceduralScene("atrium");
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t m = 0; m < a.meshes.size(); ++m) {
    ASSERT_EQ(a.meshes[m].positions.size(), b.meshes[m].positions.size());
    for (size_t i = 0; i < a.meshes[m].positions.size(); ++i)
      ASSERT_TRUE(a.meshes[m].positions[i] == b.meshes[m].positions[i]);
  }
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (size_t t = 0; t < a.textures.size(); ++t) EXPECT_EQ(a.textures[t].mips[0].rgba, b.textures[t].mips[0].rgba);
}

// The geometric normal of a hit, by the winding (cross(p1 - p0, p2 - p0)), in world space.
Vec3 hitWindingNormal(const Scene& scene, const SceneAccel& accel, const cpu::Hit& hit) {
  const Instance& inst = scene.instances[hit.instance];
  const Mesh& mesh = scene.meshes[inst.mesh];
  const Vec3 p0 = inst.objectToWorld.transformPoint(mesh.positions[mesh.indices[3 * hit.primitive]]);
  const Vec3 p1 = inst.objectToWorld.transformPoint(mesh.positions[mesh.indices[3 * hit.primitive + 1]]);
  const Vec3 p2 = inst.objectToWorld.transformPoint(mesh.positions[mesh.indices[3 * hit.primitive + 2]]);
  (void)accel;
  return cross(p1 - p0, p2 - p0);
}

// From its camera and two other views every one-sided surface is seen from its front: the model is
// closed and outward-wound.
TEST(ProceduralScenes, AtriumShowsNoBackFaces) {
  const Scene s = makeProceduralScene("atrium");
  const SceneAccel accel = buildSceneAccel(s);
  const uint32_t w = 320, h = 180;
  size_t hits = 0, backFaces = 0;
  std::map<std::string, size_t> byMesh;
  // The default view, one from the gallery down into the court, one from the court up into the arches.
  const Camera cameras[] = {s.camera,
                            {{6.0f, 7.6f, 6.8f}, {-4.0f, 1.0f, -2.0f}, {0, 1, 0}, 70.0f},
                            {{2.0f, 1.2f, 0.0f}, {-6.0f, 6.0f, 5.5f}, {0, 1, 0}, 80.0f}};
  for (const Camera& camera : cameras)
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const Ray ray = primaryRay(camera, x, y, w, h);
      const cpu::Hit hit = cpu::traceClosest(accel, ray);
      if (!hit.hit()) continue;
      ++hits;
      const uint32_t material = s.meshes[s.instances[hit.instance].mesh].triangleMaterial[hit.primitive];
      if (!s.materials[material].twoSided && dot(hitWindingNormal(s, accel, hit), ray.direction) > 0) {
        ++backFaces;
        ++byMesh[s.meshes[s.instances[hit.instance].mesh].name];
      }
    }
  EXPECT_GT(hits, size_t(w) * h);
  std::string where;
  for (const auto& [name, n] : byMesh) where += " " + name + ": " + std::to_string(n);
  EXPECT_EQ(backFaces, 0u) << "of " << hits << " hits;" << where;
}

// The floor is closed: rays going down from anywhere inside the building hit something within 1 m.
TEST(ProceduralScenes, AtriumFloorHasNoGaps) {
  const Scene s = makeProceduralScene("atrium");
  const SceneAccel accel = buildSceneAccel(s);
  size_t escaped = 0, rays = 0;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 100; ++j, ++rays) {
      // A grid finer than the tiles, over the whole interior (17.5 x 8.5 m half-extents), 0.5 m up,
      // slightly slanted so that rays meet the gaps between tiles at every angle.
      const Vec3 origin{-17.4f + 34.8f * (float(i) + 0.37f) / 200.0f, 0.5f, -8.4f + 16.8f * (float(j) + 0.61f) / 100.0f};
      const Vec3 direction = normalize(Vec3{0.05f * std::sin(float(i * 7 + j)), -1.0f, 0.05f * std::cos(float(i + j * 3))});
      Ray ray{origin, direction, 0.0f, 1.0f};
      if (!cpu::traceAny(accel, ray)) ++escaped;
    }
  EXPECT_EQ(escaped, 0u) << "of " << rays << " rays fell through the floor";
}

TEST(ProceduralScenes, AtriumHasAlphaMaskedFoliage) {
  const Scene s = makeProceduralScene("atrium");
  size_t masked = 0;
  for (const Instance& inst : s.instances)
    for (uint32_t m : s.meshes[inst.mesh].triangleMaterial) masked += s.materials[m].alphaMode == AlphaMode::Mask;
  EXPECT_GT(masked, 1000u) << "alpha-masked triangles placed in the scene";
  const SceneAccel accel = buildSceneAccel(s);
  size_t tested = 0;
  for (const InstanceRecord& r : accel.instances) tested += (r.mask & kInstanceAlphaTested) != 0;
  EXPECT_GT(tested, 0u);
}

}  // namespace
}  // namespace rtwave
