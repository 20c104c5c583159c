// The CPU evaluation of glTF animation (include/rtwave/animation.h) against hand-computed poses: the
// reference the GPU deformation is checked against (tests/trace/deform_gpu_test.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "rtwave/animation.h"
#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

constexpr float kSqrtHalf = 0.70710678f;

AnimationSampler sampler(Interpolation mode, std::vector<float> times, std::vector<float> values, uint32_t width) {
  AnimationSampler s;
  s.interpolation = mode;
  s.times = std::move(times);
  s.values = std::move(values);
  s.width = width;
  return s;
}

void expectVec(const std::vector<float>& got, std::initializer_list<float> want, float tolerance = 1e-6f) {
  ASSERT_EQ(got.size(), want.size());
  size_t i = 0;
  for (float w : want) EXPECT_NEAR(got[i++], w, tolerance) << "component " << i - 1;
}

TEST(AnimationSampler, LinearInterpolatesAndClampsAtBothEnds) {
  const AnimationSampler s = sampler(Interpolation::Linear, {1, 3}, {0, 0, 0, 2, 4, 6}, 3);
  expectVec(s.sample(2.5, false), {1.5f, 3, 4.5f});
  expectVec(s.sample(-10, false), {0, 0, 0});
  expectVec(s.sample(0.999, false), {0, 0, 0});
  expectVec(s.sample(3, false), {2, 4, 6});
  expectVec(s.sample(1e6, false), {2, 4, 6});
}

TEST(AnimationSampler, StepHoldsEachKeyUntilTheNext) {
  const AnimationSampler s = sampler(Interpolation::Step, {0, 1, 2}, {5, 7, 9}, 1);
  expectVec(s.sample(0.999, false), {5});
  expectVec(s.sample(1.0, false), {7});
  expectVec(s.sample(1.5, false), {7});
  expectVec(s.sample(2.5, false), {9});
}

TEST(AnimationSampler, CubicSplineScalesTheTangentsByTheKeyInterval) {
  // Keys at 0 and 2 (interval 2): value 0 with out-tangent 1, then value 1 with in-tangent 0.
  // At s = 1/2: h10 = 1/8, h01 = 1/2, so p = 1/2 + 2 x 1/8 = 0.75 (0.625 if the interval were ignored).
  const AnimationSampler s = sampler(Interpolation::CubicSpline, {0, 2}, {/*a0*/ 9, /*v0*/ 0, /*b0*/ 1, /*a1*/ 0, /*v1*/ 1, /*b1*/ 9}, 1);
  expectVec(s.sample(1.0, false), {0.75f});
  expectVec(s.sample(0.0, false), {0});  // the value, not a tangent
  expectVec(s.sample(5.0, false), {1});
}

TEST(AnimationSampler, SlerpTakesTheShorterArc) {
  // From the identity to -q(90 deg about z), the same rotation as q(90 deg): halfway is 45 deg about z,
  // not the 135 deg the longer arc passes through.
  const AnimationSampler s = sampler(Interpolation::Linear, {0, 1}, {0, 0, 0, 1, 0, 0, -kSqrtHalf, -kSqrtHalf}, 4);
  const std::vector<float> q = s.sample(0.5, true);
  const float sign = q[3] < 0 ? -1.0f : 1.0f;
  expectVec({q[0] * sign, q[1] * sign, q[2] * sign, q[3] * sign}, {0, 0, std::sin(0.3926991f), std::cos(0.3926991f)}, 1e-6f);
  // A third of the way: 30 deg, as slerp (constant angular speed) gives and a normalized lerp does not.
  const std::vector<float> third = sampler(Interpolation::Linear, {0, 1}, {0, 0, 0, 1, 0, 0, kSqrtHalf, kSqrtHalf}, 4).sample(1.0 / 3, true);
  expectVec(third, {0, 0, std::sin(0.2617994f), std::cos(0.2617994f)}, 1e-6f);
}

// Two joints: j0 at the origin, j1 one unit up (its child), bound there; the pose turns j1 90 deg
// about z. A vertex at (1, 1, 0) bound to j1 goes to (0, 2, 0); half to each, to (0.5, 1.5, 0).
SceneAnimation twoJointSkin(uint32_t influences) {
  SceneAnimation a;
  a.nodes.resize(3);
  a.nodes[1].parent = 0;
  a.nodes[1].local.translation = {0, 1, 0};
  a.nodes[1].local.rotation = {0, 0, kSqrtHalf, kSqrtHalf};
  a.skins.push_back({"skin", {0, 1}, {Mat3x4::identity(), Mat3x4::translation({0, -1, 0})}});
  MeshDeformation d;
  d.node = 2;
  d.skin = 0;
  d.restPositions = {{1, 1, 0}, {1, 1, 0}, {1, 1, 0}};
  d.restNormals = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  d.influences = influences;
  d.joints.assign(3 * influences, 0);
  d.weights.assign(3 * influences, 0.0f);
  a.deformations.push_back(d);
  return a;
}

TEST(Skinning, TwoJointsBlendTheirMatrices) {
  SceneAnimation a = twoJointSkin(4);
  MeshDeformation& d = a.deformations[0];
  d.joints = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0};
  d.weights = {1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0};  // vertex 2: all on j0
  const ScenePose pose = evaluatePose(a, 0.0);
  std::vector<Vec3> p, n;
  std::vector<Vec4> t;
  deformMesh(d, {}, pose.jointMatrices[0], p, n, t);
  EXPECT_NEAR(p[0].x, 0, 1e-6f);
  EXPECT_NEAR(p[0].y, 2, 1e-6f);
  EXPECT_NEAR(p[1].x, 0.5f, 1e-6f);
  EXPECT_NEAR(p[1].y, 1.5f, 1e-6f);
  EXPECT_NEAR(p[2].x, 1, 1e-6f);
  EXPECT_NEAR(p[2].y, 1, 1e-6f);
  // The normal turns with j1.
  EXPECT_NEAR(n[0].x, 0, 1e-6f);
  EXPECT_NEAR(n[0].y, 1, 1e-6f);
}

TEST(Skinning, SecondWeightSetCounts) {
  SceneAnimation a = twoJointSkin(8);  // JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1, vertex-major
  MeshDeformation& d = a.deformations[0];
  d.joints[4] = 1;  // vertex 0: its only weight is in the second set, on j1
  d.weights[4] = 1;
  const ScenePose pose = evaluatePose(a, 0.0);
  std::vector<Vec3> p, n;
  std::vector<Vec4> t;
  deformMesh(d, {}, pose.jointMatrices[0], p, n, t);
  EXPECT_NEAR(p[0].x, 0, 1e-6f);
  EXPECT_NEAR(p[0].y, 2, 1e-6f);
}

TEST(Morphing, HalfWeightMovesHalfTheDelta) {
  MeshDeformation d;
  d.restPositions = {{0, 0, 0}, {1, 0, 0}};
  d.restNormals = {{0, 0, 1}, {0, 0, 1}};
  d.targets.push_back({{{2, 0, 0}, {0, 4, 0}}, {{0, 2, -1}, {0, 0, 0}}, {}});
  std::vector<Vec3> p, n;
  std::vector<Vec4> t;
  deformMesh(d, {0.5f}, {}, p, n, t);
  EXPECT_EQ(p[0].x, 1.0f);
  EXPECT_EQ(p[1].y, 2.0f);
  // (0, 0, 1) + 0.5 (0, 2, -1) = (0, 1, 0.5), renormalized.
  EXPECT_NEAR(n[0].y, 2 / std::sqrt(5.0f), 1e-6f);
  EXPECT_NEAR(n[0].z, 1 / std::sqrt(5.0f), 1e-6f);
}

TEST(GltfAnimation, AnimatedTriangleTurnsAQuarterAtAQuarterSecond) {
  Scene scene = loadScene(RTWAVE_SOURCE_DIR "/tests/data/khronos/AnimatedTriangle.gltf");
  ASSERT_EQ(scene.animation.animations.size(), 1u);
  EXPECT_FLOAT_EQ(scene.animation.duration(), 1.0f);
  poseScene(scene, 0.25);  // key 1: (0, 0, 0.707, 0.707), 90 deg about z
  const Vec3 x = scene.instances[0].objectToWorld.transformPoint({1, 0, 0});
  EXPECT_NEAR(x.x, 0, 1e-3f);
  EXPECT_NEAR(x.y, 1, 1e-3f);
  poseScene(scene, 0.125);  // halfway to it: 45 deg
  const Vec3 h = scene.instances[0].objectToWorld.transformPoint({1, 0, 0});
  EXPECT_NEAR(h.x, kSqrtHalf, 1e-3f);
  EXPECT_NEAR(h.y, kSqrtHalf, 1e-3f);
}

TEST(GltfAnimation, MeshWeightsApplyWithoutAnimation) {
  // SimpleMorph with its animation dropped: mesh.weights (0.5, 0.5) pose it at time 0.
  Scene animated = loadScene(RTWAVE_SOURCE_DIR "/tests/data/khronos/SimpleMorph.gltf");
  ASSERT_EQ(animated.animation.deformations.size(), 1u);
  const MeshDeformation& d = animated.animation.deformations[0];
  ASSERT_EQ(d.targets.size(), 2u);
  animated.animation.animations.clear();
  poseScene(animated, 0.0);
  const Mesh& mesh = animated.meshes[d.mesh];
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3 want = d.restPositions[v] + d.targets[0].positions[v] * 0.5f + d.targets[1].positions[v] * 0.5f;
    EXPECT_EQ(mesh.positions[v].x, want.x) << v;
    EXPECT_EQ(mesh.positions[v].y, want.y) << v;
  }
  // With the animation, its weights win: at t = 1 key 1 gives (1, 0).
  Scene scene = loadScene(RTWAVE_SOURCE_DIR "/tests/data/khronos/SimpleMorph.gltf");
  poseScene(scene, 1.0);
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    EXPECT_EQ(scene.meshes[d.mesh].positions[v].y, (d.restPositions[v] + d.targets[0].positions[v]).y) << v;
}

TEST(GltfAnimation, SkinnedMeshesIgnoreTheirNodeTransformAndMoveWithTheirJoints) {
  Scene scene = loadScene((test::kModels / "glTF2/simple_skin/simple_skin.gltf").string());
  ASSERT_EQ(scene.meshes.size(), 1u) << "the rest mesh only skinned nodes use is not kept";
  ASSERT_EQ(scene.animation.deformations.size(), 1u);
  EXPECT_EQ(scene.animation.skins[0].joints.size(), 2u);
  const Aabb rest = scene.worldBounds();
  poseScene(scene, 1.0);  // the upper joint turned: the top of the panel leaves the plane x in [-0.5, 0.5]
  const Aabb bent = scene.worldBounds();
  EXPECT_GT(std::abs(bent.hi.x - rest.hi.x) + std::abs(bent.lo.x - rest.lo.x), 0.1f);
  EXPECT_EQ(scene.instances[0].objectToWorld.m[0][3], 0.0f);
}

TEST(GltfAnimation, SelectingAnAnimationNamesTheOnesThereAre) {
  Scene scene = loadScene(RTWAVE_SOURCE_DIR "/tests/data/khronos/AnimatedTriangle.gltf");
  scene.animation.select("0");
  EXPECT_EQ(scene.animation.selected, 0);
  try {
    scene.animation.select("walk");
    FAIL() << "no animation is called walk";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the scene has 0"), std::string::npos) << e.what();
  }
}


TEST(GltfAnimation, AnAnimatedCameraMovesWithItsNode) {
  // A triangle and a camera whose node slides from (0, 0, 3) to (1, 0, 3) over a second.
  const std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 3]}], "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}], "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0}]}], "animations": [{"samplers": [{"input": 2, "output": 3, "interpolation": "LINEAR"}], "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]}], "buffers": [{"uri": "data:application/octet-stream;base64,AAABAAIAAAAAAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAACAPwAAAAAAAAAAAABAQAAAgD8AAAAAAABAQA==", "byteLength": 76}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 6}, {"buffer": 0, "byteOffset": 8, "byteLength": 36}, {"buffer": 0, "byteOffset": 44, "byteLength": 8}, {"buffer": 0, "byteOffset": 52, "byteLength": 24}], "accessors": [{"bufferView": 0, "componentType": 5123, "count": 3, "type": "SCALAR"}, {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, {"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]}, {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}]})";
  LoadWarnings warnings;
  Scene scene = loadGltfFromMemory({reinterpret_cast<const uint8_t*>(gltf.data()), gltf.size()}, "camera.gltf", &warnings);
  EXPECT_TRUE(warnings.messages.empty()) << warnings.messages.front();
  EXPECT_EQ(scene.camera.eye.x, 0.0f);
  const float depth = length(scene.camera.target - scene.camera.eye);
  poseScene(scene, 0.5);
  EXPECT_FLOAT_EQ(scene.camera.eye.x, 0.5f);
  EXPECT_FLOAT_EQ(scene.camera.eye.z, 3.0f);
  EXPECT_NEAR(scene.camera.target.x, 0.5f, 1e-6f);  // still down -z, as deep as at rest
  EXPECT_NEAR(length(scene.camera.target - scene.camera.eye), depth, 1e-5f);
}

}  // namespace
}  // namespace rtwave
