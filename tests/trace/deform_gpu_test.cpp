// SPEC §9 on the GPU: DEFORM's vertices against the CPU pose (animation.cpp), the refitted BLAS
// against the deformed triangles, and what a program sees at several times against the CPU reference
// of a scene posed and built at that time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "cpu/reference_tracer.h"
#include "gpu/commands.h"
#include "gpu/test_device.h"
#include "rtwave/animation.h"
#include "rtwave/loaders.h"
#include "rtwave/trace/gpu_scene.h"
#include "rtwave/trace/wavefront.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

struct AnimatedModel {
  const char* name;
  std::string path;  // empty: wavingGrid()
  std::vector<double> times;
};

// A 64x64-quad banner (8192 triangles, a BLAS many levels deep) whose one morph target folds it into
// a wave along x, with the weight animated 0 -> 1 over a second: the refit of real trees.
Scene wavingGrid() {
  constexpr uint32_t n = 64;
  Scene scene;
  scene.name = "waving grid";
  scene.materials.push_back(Material{});
  Mesh mesh;
  MeshDeformation d;
  MeshDeformation::Target wave;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n; ++x) {
      const float u = float(x) / n, v = float(y) / n;
      mesh.positions.push_back({u * 2 - 1, v * 2 - 1, 0});
      mesh.normals.push_back({0, 0, 1});
      wave.positions.push_back({0, 0, 0.4f * std::sin(u * 12.566f) * (0.5f + v)});
      wave.normals.push_back({-0.3f * std::cos(u * 12.566f), 0, 0});
    }
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, e = c + 1;
      mesh.indices.insert(mesh.indices.end(), {a, b, e, a, e, c});
    }
  mesh.triangleMaterial.assign(mesh.triangleCount(), 0);
  d.restPositions = mesh.positions;
  d.restNormals = mesh.normals;
  d.targets.push_back(wave);
  scene.meshes.push_back(mesh);
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  SceneAnimation& anim = scene.animation;
  anim.nodes.resize(1);
  anim.nodes[0].weights = {0};
  anim.deformations.push_back(d);
  anim.instanceNode = {0};
  Animation wind;
  AnimationSampler s;
  s.times = {0, 1};
  s.values = {0, 1};
  s.width = 1;
  wind.samplers.push_back(s);
  wind.channels.push_back({0, 0, AnimationPath::Weights});
  wind.end = 1;
  anim.animations.push_back(wind);
  scene.camera = {{0.3f, 0.5f, 3.2f}, {0, 0, 0}, {0, 1, 0}, 45};
  return scene;
}

Scene load(const AnimatedModel& m) { return m.path.empty() ? wavingGrid() : loadScene(m.path); }

std::vector<AnimatedModel> models() {
  const std::string data = RTWAVE_SOURCE_DIR "/tests/data/khronos/";
  return {{"SimpleSkin", (test::kModels / "glTF2/simple_skin/simple_skin.gltf").string(), {0.7, 1.5, 2.2, 4.9}},
          {"AnimatedMorphCube", (test::kModels / "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf").string(),
           {0.4, 1.1, 2.3, 3.9}},
          {"SimpleMorph", data + "SimpleMorph.gltf", {0.5, 1.7, 3.2}},
          {"AnimatedTriangle", data + "AnimatedTriangle.gltf", {0.1, 0.4, 0.8}},
          {"WavingGrid", "", {0.25, 0.5, 1.0}}};
}

void runDeformationAndTlas(const gpu::Device& device, const GpuScene& scene) {
  gpu::CommandEncoder encoder(device, "deform test");
  scene.recordDeformation(encoder.get());
  scene.recordTlasBuild(encoder.get());
  device.submit(encoder.finish());
  device.waitIdle();
}

// Every triangle of a deforming mesh lies in the box of each node above it (what traversal needs; a
// child's own grid may reach past its parent's box for it, rounding outwards), in the refitted records
// as the GPU left them.
// Each triangle record holds the mesh's vertices (`positions`, as DEFORM left them) too.
void expectBoxesHold(const std::vector<BlasRecord>& records, uint32_t root, const Mesh& mesh, const std::vector<Vec3>& positions,
                     const std::string& where) {
  struct Pending {
    uint32_t record;
    float lo[3], hi[3];  // the intersection of the boxes above it
  };
  std::vector<Pending> stack{{root, {-1e30f, -1e30f, -1e30f}, {1e30f, 1e30f, 1e30f}}};
  size_t outside = 0, stale = 0;
  while (!stack.empty()) {
    const Pending at = stack.back();
    stack.pop_back();
    const BlasNode& node = records[at.record].node;
    uint32_t record = node.firstChild;
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      const uint8_t meta = node.meta[c];
      if (meta == kWideEmpty) continue;
      Pending child{record, {}, {}};
      wideChildBounds(node, c, child.lo, child.hi);
      for (int a = 0; a < 3; ++a) child.lo[a] = std::max(child.lo[a], at.lo[a]), child.hi[a] = std::min(child.hi[a], at.hi[a]);
      if (meta == 0) {
        stack.push_back(child);
      } else {
        for (uint32_t t = 0; t < meta; ++t) {
          const BvhTriangle& tri = records[record + t].triangle;
          const float* corners[3] = {tri.v0, tri.v1, tri.v2};
          for (int k = 0; k < 3; ++k) {
            const Vec3 want = positions[mesh.indices[3 * size_t(tri.primitive) + size_t(k)]];
            stale += corners[k][0] != want.x || corners[k][1] != want.y || corners[k][2] != want.z;
            for (int a = 0; a < 3; ++a) outside += !(corners[k][a] >= child.lo[a] && corners[k][a] <= child.hi[a]);
          }
        }
      }
      record += blasChildSpan(meta);
    }
  }
  EXPECT_EQ(outside, 0u) << where << ": vertex coordinates outside a box above them";
  EXPECT_EQ(stale, 0u) << where << ": triangle records' vertices that are not the deformed mesh's";
}

TEST(GpuDeformation, VerticesMatchTheCpuPoseAndTheRefitHoldsThem) {
  gpu::Device device = test::makeTestDevice();
  for (const AnimatedModel& m : models()) {
    Scene scene = load(m);
    if (scene.animation.deformations.empty()) continue;
    const SceneAccel accel = buildSceneAccel(scene);
    GpuScene gpuScene(device, scene, accel);
    ASSERT_TRUE(gpuScene.deforms()) << m.name;
    for (double t : m.times) {
      const std::string where = std::string(m.name) + " at " + std::to_string(t) + " s";
      gpuScene.setPose(scene, evaluatePose(scene.animation, t));
      runDeformationAndTlas(device, gpuScene);
      Scene posed = scene;
      poseScene(posed, t);
      const std::vector<BlasRecord> records = gpuScene.readBlasRecords();
      for (const MeshDeformation& d : scene.animation.deformations) {
        const std::vector<Vec3> gpu = gpuScene.readPositions(d.mesh);
        const std::vector<Vec3>& cpu = posed.meshes[d.mesh].positions;
        ASSERT_EQ(gpu.size(), cpu.size()) << where;
        float worst = 0;
        for (size_t v = 0; v < cpu.size(); ++v)
          worst = std::max(worst, length(gpu[v] - cpu[v]) / (1.0f + length(cpu[v])));
        EXPECT_LT(worst, 1e-5f) << where << ": DEFORM differs from the CPU pose";
        expectBoxesHold(records, accel.meshRoot[d.mesh], scene.meshes[d.mesh], gpu, where);
      }
      device.throwIfError();
    }
  }
}

// The refitted tree (the GPU's records, traversed by the CPU reference) finds what a tree built for
// the pose finds; its cost per ray against that fresh tree is printed (the degradation gpu_deform.h
// speaks of).
TEST(GpuDeformation, RefittedTreeHitsWhatAFreshBuildHits) {
  gpu::Device device = test::makeTestDevice();
  for (const AnimatedModel& m : models()) {
    Scene scene = load(m);
    if (scene.animation.deformations.empty()) continue;
    BlasBuildSettings settings;
    SceneAccel refit = buildSceneAccel(scene, settings);
    GpuScene gpuScene(device, scene, refit);
    for (double t : m.times) {
      gpuScene.setPose(scene, evaluatePose(scene.animation, t));
      runDeformationAndTlas(device, gpuScene);
      Scene posed = scene;
      poseScene(posed, t);
      const SceneAccel fresh = buildSceneAccel(posed, settings);
      refit.blasRecords = gpuScene.readBlasRecords();
      for (const MeshDeformation& d : scene.animation.deformations) refit.blas[d.mesh].bounds = fresh.blas[d.mesh].bounds;
      updateInstances(refit, posed.instances);
      cpu::TraceCounters refitWork, freshWork;
      size_t hits = 0;
      const Camera& camera = posed.camera;
      for (uint32_t y = 0; y < 48; ++y)
        for (uint32_t x = 0; x < 48; ++x) {
          const Ray ray = primaryRay(camera, x, y, 48, 48);
          const cpu::Hit a = cpu::traceClosest(refit, ray, 0xFF, &refitWork);
          const cpu::Hit b = cpu::traceClosest(fresh, ray, 0xFF, &freshWork);
          ASSERT_EQ(a.hit(), b.hit()) << m.name << " at " << t << " s, pixel " << x << "," << y;
          if (!a.hit()) continue;
          ++hits;
          EXPECT_EQ(a.primitive, b.primitive);
          EXPECT_FLOAT_EQ(a.t, b.t);
        }
      EXPECT_GT(hits, 0u) << m.name;
      std::printf("%s at %.1f s: refitted BLAS %.2f nodes per ray, fresh %.2f (%.2fx)\n", m.name, t, refitWork.nodes / 2304.0,
                  freshWork.nodes / 2304.0, double(refitWork.nodes) / double(std::max<uint64_t>(freshWork.nodes, 1)));
    }
  }
}

// A program's first hits at several times (one pipeline, posed by setPose) against the CPU reference
// of the scene posed and built at each time: rigid and deforming animation alike.
TEST(GpuDeformation, FirstHitsAtSeveralTimesMatchTheCpuReference) {
  gpu::Device device = test::makeTestDevice();
  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(hit.t, f32(hit.primitive), f32(hit.instance))); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(-1.0)); }
)";
  WavefrontProgram prog(device, {program, "hits.wgsl", 1, true});
  constexpr uint32_t kSize = 40;
  for (const AnimatedModel& m : models()) {
    Scene scene = load(m);
    const SceneAccel accel = buildSceneAccel(scene);
    GpuScene gpuScene(device, scene, accel);
    Renderer renderer(device, prog, gpuScene, {kSize, kSize});
    for (double t : m.times) {
      gpuScene.setPose(scene, evaluatePose(scene.animation, t));
      renderer.resetAccumulation();
      renderer.renderFrame(scene.camera);
      const std::vector<float> image = renderer.readImage();
      Scene posed = scene;
      poseScene(posed, t);
      const SceneAccel reference = buildSceneAccel(posed);
      size_t hits = 0, disagree = 0;
      for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
          const cpu::Hit want = cpu::traceClosest(reference, primaryRay(scene.camera, x, y, kSize, kSize));
          const float* got = &image[(y * kSize + x) * 4];
          if ((got[0] >= 0) != want.hit()) {
            ++disagree;  // a ray through a shared edge may go either way
            continue;
          }
          if (!want.hit()) continue;
          ++hits;
          EXPECT_NEAR(got[0], want.t, 1e-4f * want.t) << m.name << " at " << t << " s, pixel " << x << "," << y;
        }
      EXPECT_GT(hits, 20u) << m.name << " at " << t;
      EXPECT_LE(disagree, 2u) << m.name << " at " << t << " s";
    }
    device.throwIfError();
  }
}


// Motion blur (SPEC §9) against the analytic coverage of a moving square: over a shutter [0, 1] s a
// unit square sliding one unit along x covers the point x for the share 1 - |x - 0.5| of the
// shutter (a tent from -0.5 to 1.5). One square moves as a rigid instance (a translation channel),
// the other deforms (a morph target of the same shift): both must give the tent, and without the
// shutter the frame at time 1 shows the squares sharp where they end.
Scene slidingSquares() {
  Scene scene;
  scene.materials.push_back(Material{});
  const auto square = [](float y0, float y1) {
    Mesh m;
    m.positions = {{-0.5f, y0, 0}, {0.5f, y0, 0}, {0.5f, y1, 0}, {-0.5f, y1, 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.triangleMaterial = {0, 0};
    return m;
  };
  scene.meshes = {square(0.1f, 0.9f), square(-0.9f, -0.1f)};
  scene.instances = {{0, Mat3x4::identity(), 0, 0xFF}, {1, Mat3x4::identity(), 1, 0xFF}};
  SceneAnimation& anim = scene.animation;
  anim.nodes.resize(2);
  anim.nodes[1].weights = {0};
  MeshDeformation d;
  d.mesh = 1;
  d.instance = 1;
  d.node = 1;
  d.restPositions = scene.meshes[1].positions;
  d.targets.push_back({std::vector<Vec3>(4, Vec3{1, 0, 0}), {}, {}});
  anim.deformations.push_back(d);
  anim.instanceNode = {0, kNoNode};
  Animation slide;
  AnimationSampler move, morph;
  move.times = morph.times = {0, 1};
  move.values = {0, 0, 0, 1, 0, 0};
  move.width = 3;
  morph.values = {0, 1};
  morph.width = 1;
  slide.samplers = {move, morph};
  slide.channels = {{0, 0, AnimationPath::Translation}, {1, 1, AnimationPath::Weights}};
  slide.end = 1;
  anim.animations.push_back(slide);
  scene.camera = {{0.5f, 0, 4}, {0.5f, 0, 0}, {0, 1, 0}, 30};
  return scene;
}

TEST(MotionBlur, AMovingEdgeCoversAsTheShutterSays) {
  gpu::Device device = test::makeTestDevice();
  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0, hit.position.x, 0.0)); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(0.0)); }
)";
  WavefrontProgram prog(device, {program, "coverage.wgsl", 1, true});
  Scene scene = slidingSquares();
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  constexpr uint32_t kSize = 48, kSpp = 512;
  Renderer renderer(device, prog, gpuScene, {kSize, kSize});
  gpuScene.setMotion(scene, evaluatePose(scene.animation, 0.0), evaluatePose(scene.animation, 1.0), 0.0, 1.0);
  for (uint32_t i = 0; i < kSpp; ++i) renderer.renderFrame(scene.camera);
  const std::vector<float> blurred = renderer.readImage();
  gpuScene.setPose(scene, evaluatePose(scene.animation, 1.0));
  renderer.resetAccumulation();
  renderer.renderFrame(scene.camera);
  const std::vector<float> sharp = renderer.readImage();
  for (const bool deforming : {false, true}) {
    double sumError = 0, worst = 0;
    size_t ramp = 0;
    const uint32_t y = deforming ? kSize * 3 / 4 : kSize / 4;  // the rigid square above, the morphed one below
    for (uint32_t x = 0; x < kSize; ++x) {
      const Ray ray = primaryRay(scene.camera, x, y, kSize, kSize);
      const float t = -ray.origin.z / ray.direction.z;
      const float wx = ray.origin.x + t * ray.direction.x;
      const double want = std::max(0.0, 1.0 - std::abs(double(wx) - 0.5));
      const float got = blurred[(y * kSize + x) * 4];
      const double error = std::abs(got - want);
      sumError += error, worst = std::max(worst, error);
      ramp += want > 0 && want < 1;
      // Sharp at time 1: the square spans x in [0.5, 1.5].
      const float sharpWant = wx >= 0.5f && wx <= 1.5f ? 1.0f : 0.0f;
      if (std::abs(wx - 0.5f) > 0.05f && std::abs(wx - 1.5f) > 0.05f) {
        EXPECT_EQ(sharp[(y * kSize + x) * 4], sharpWant) << (deforming ? "deforming" : "rigid") << " pixel " << x;
      }
    }
    EXPECT_GT(ramp, 20u);
    EXPECT_LT(worst, 0.1) << (deforming ? "deforming" : "rigid") << ": the coverage ramp is off (512 samples: sigma <= 0.022)";
    EXPECT_LT(sumError / kSize, 0.02) << (deforming ? "deforming" : "rigid");
  }
  device.throwIfError();
}

}  // namespace
}  // namespace rtwave
