// SceneFootprint (SPEC §11): what it predicts before any build is what GpuScene uploads; a scene that
// cannot fit is refused before its BVHs are built, with what would make it fit; a mesh stores only the
// vertex attributes it has, and each mesh reads its own.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cctype>
#include <string>

#include "gpu/test_device.h"
#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "rtwave/trace/gpu_scene.h"
#include "rtwave/trace/scene_footprint.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {
namespace {

TEST(SceneFootprint, PredictsTheBindingsGpuSceneUploads) {
  gpu::Device device = test::makeTestDevice();
  for (const std::string& name : {std::string("atrium"), std::string("lamps:64"), std::string("materials"), std::string("cubes:4"),
                                  std::string(RTWAVE_SOURCE_DIR) + "/examples/assets/fern.gltf"}) {
    SCOPED_TRACE(name);
    const Scene scene = loadScene(name);
    const SceneFootprint f = measureSceneFootprint(scene);
    const SceneAccel accel = buildSceneAccel(scene);
    const GpuScene gpuScene(device, scene, accel);
    ASSERT_TRUE(gpuScene.notes().empty()) << gpuScene.notes()[0];
    const GpuScene::BindingBytes bytes = gpuScene.bindingBytes();
    EXPECT_EQ(f.sceneDataBytes(), bytes.sceneData);
    EXPECT_LE(f.blasLeastBytes, bytes.blas);
    // Spatial splits add at most a record per triangle; nodes are a fraction of the triangles.
    EXPECT_LE(bytes.blas, 2 * f.blasLeastBytes);
    EXPECT_GE(f.accelBytes, bytes.accel);
    EXPECT_LE(f.accelBytes, 2 * bytes.accel);
    EXPECT_EQ(f.uniqueTriangles, scene.meshTriangleCount());
  }
}

TEST(SceneFootprint, RefusesAMeshOverTheBindingBeforeBuildingAndSaysWhatFits) {
  const WGPULimits limits = webgpuDefaultLimits();
  const auto start = std::chrono::steady_clock::now();
  const Scene scene = loadScene("terrain:3000000");
  const SceneFootprint f = measureSceneFootprint(scene);
  EXPECT_GE(f.uniqueTriangles, 3000000u);
  std::string message;
  try {
    requireSceneFits(scene, f, limits, "test adapter");
  } catch (const Error& e) {
    message = e.what();
  }
  // Loading and measuring only: the BVH build of this scene takes ~30 s.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  for (const char* part : {"terrain:3000000", "before building", "BLAS records", "maxStorageBufferBindingSize",
                           "134,217,728", "test adapter", "at most about"})
    EXPECT_NE(message.find(part), std::string::npos) << part << " not in: " << message;
  // The count it names builds within the binding (without spatial splits, which buildSceneAccel then
  // drops); a scene a tenth over the least it could take is refused.
  const size_t at = message.find("at most about ") + 14;
  std::string digits;
  for (size_t i = at; i < message.size() && (std::isdigit(static_cast<unsigned char>(message[i])) || message[i] == ','); ++i)
    if (message[i] != ',') digits += message[i];
  const int fitting = std::stoi(digits);
  const Scene fits = loadScene("terrain:" + std::to_string(fitting));
  EXPECT_NO_THROW(requireSceneFits(fits, measureSceneFootprint(fits), limits, "test adapter"));
  BlasBuildSettings settings;
  settings.maxRecordBytes = limits.maxStorageBufferBindingSize;
  const SceneAccel accel = buildSceneAccel(fits, settings);
  EXPECT_LE(accel.blasRecords.size() * sizeof(BlasRecord), limits.maxStorageBufferBindingSize);
  const uint64_t leastTriangles = limits.maxStorageBufferBindingSize / 52;
  const Scene over = loadScene("terrain:" + std::to_string(leastTriangles + leastTriangles / 10));
  EXPECT_THROW(requireSceneFits(over, measureSceneFootprint(over), limits, "test adapter"), Error);
}

// One mesh of `triangles` separate triangles with every vertex attribute.
Mesh everyAttributeMesh(size_t triangles) {
  Mesh mesh;
  mesh.name = "soup";
  for (size_t t = 0; t < triangles; ++t)
    for (int k = 0; k < 3; ++k) {
      mesh.indices.push_back(uint32_t(mesh.positions.size()));
      mesh.positions.push_back({float(t) + (k == 1), float(k == 2), 0});
      mesh.normals.push_back({0, 0, 1});
      mesh.uvs.push_back({0, 0});
      mesh.colors.push_back({1, 1, 1, 1});
      mesh.tangents.push_back({1, 0, 0, 1});
    }
  mesh.triangleMaterial.assign(triangles, 0);
  return mesh;
}

TEST(SceneFootprint, RefusesSceneDataOverTheBindingNamingItsParts) {
  Scene scene = loadScene("triangle");
  scene.meshes[0] = everyAttributeMesh(10000);
  WGPULimits limits = webgpuDefaultLimits();
  limits.maxStorageBufferBindingSize = 1 << 20;
  const SceneFootprint f = measureSceneFootprint(scene);
  ASSERT_LT(f.blasLeastBytes, limits.maxStorageBufferBindingSize);
  try {
    requireSceneFits(scene, f, limits, "test adapter");
    FAIL() << "a scene over the binding was accepted";
  } catch (const Error& e) {
    const std::string message = e.what();
    for (const char* part : {"scene data", "tangents", "vertex colours", "1,048,576", "30,000 vertices"})
      EXPECT_NE(message.find(part), std::string::npos) << part << " not in: " << message;
  }
}

// Meshes with and without colours, tangents, normals and UVs, side by side along x: each reads its
// own attributes, and one that lacks them its defaults.
TEST(SceneFootprint, EachMeshReadsItsOwnAttributesAndStoresOnlyThose) {
  gpu::Device device = test::makeTestDevice();
  Scene scene = loadScene("triangle");
  const Mesh base = scene.meshes[0];
  scene.meshes.clear();
  scene.instances.clear();
  const Vec4 colours[4] = {{1, 0, 0, 1}, {0, 0, 0, 0}, {0, 1, 0, 1}, {0, 0, 0, 0}};
  const bool hasNormals[4] = {false, true, false, true};
  for (int m = 0; m < 4; ++m) {
    Mesh mesh = base;
    mesh.colors.clear();
    mesh.tangents.clear();
    mesh.normals.clear();
    if (colours[m].w > 0) mesh.colors.assign(mesh.positions.size(), colours[m]);
    if (m == 1) mesh.tangents.assign(mesh.positions.size(), {0, 1, 0, 1});
    // Tilted normals, told apart from the geometric one.
    if (hasNormals[m]) mesh.normals.assign(mesh.positions.size(), normalize(Vec3{float(m) * 0.2f, 0.3f, 1}));
    scene.meshes.push_back(mesh);
    scene.instances.push_back({uint32_t(m), Mat3x4::translation({3.0f * float(m) - 4.5f, 0, 0}), uint32_t(m), 0xFF});
  }
  const SceneFootprint f = measureSceneFootprint(scene);
  const uint64_t vertices = base.positions.size();
  EXPECT_EQ(f.colorBytes, 2 * vertices * 16);
  EXPECT_EQ(f.tangentBytes, vertices * 16);
  EXPECT_EQ(f.normalBytes, 2 * vertices * 12);

  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  // The triangle (-1,-1) (1,-1) (0,1) of mesh m lies at x = 3m - 4.5: a 48x12 view 12 units away with
  // half-height 1.5 puts a point inside each at pixels (6 + 12m, 6).
  const float cy = -1.0f / 3.0f;
  const Camera camera{{0, cy, 12}, {0, cy, 0}, {0, 1, 0}, 2.0f * std::atan(0.125f) * 57.2957795f};
  const auto render = [&](const char* value) {
    const std::string program = std::string(R"(
struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate()") + value + R"(); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(-9.0)); }
)";
    WavefrontProgram prog(device, {program, "attributes.wgsl", 1, true});
    Renderer renderer(device, prog, gpuScene, {48, 12});
    renderer.renderFrame(camera);
    return renderer.readImage();
  };
  const auto expectAt = [](const std::vector<float>& image, int m, Vec3 want, const char* what) {
    const float* px = &image[(6 * 48 + 6 + 12 * m) * 4];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(px[k], (&want.x)[k], 1e-5f) << what << " of mesh " << m << ", channel " << k;
  };
  const std::vector<float> colour = render("hit.color.rgb");
  const std::vector<float> normal = render("hit.normal + 2.0 * hit.tangent.xyz");
  for (int m = 0; m < 4; ++m) {
    expectAt(colour, m, colours[m].w > 0 ? Vec3{colours[m].x, colours[m].y, colours[m].z} : Vec3{1, 1, 1}, "colour");
    Vec3 n = hasNormals[m] ? normalize(Vec3{float(m) * 0.2f, 0.3f, 1}) : Vec3{0, 0, 1};
    if (m == 1) n = n + Vec3{0, 2, 0};
    expectAt(normal, m, n, "normal + 2 tangent");
  }
}

}  // namespace
}  // namespace rtwave
