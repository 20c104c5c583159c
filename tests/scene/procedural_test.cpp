#include <gtest/gtest.h>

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

}  // namespace
}  // namespace rtwave
