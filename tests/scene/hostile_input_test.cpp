// Files written to attack the loaders: sizes that wrap around, node graphs that explode, values that
// are not finite. Each must give an error naming the file (or a warning and a skipped element), fast
// and in bounded memory; the sanitizer build (RTWAVE_SANITIZE) runs these to catch any stray read.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>

#include "rtwave/accel/blas.h"
#include "rtwave/accel/scene_accel.h"
#include "rtwave/accel/tlas.h"
#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "scene/mesh_builder.h"

namespace rtwave {
namespace {

// Three vec3 positions (0,0,0), (1,0,0), (0,1,0): 36 bytes.
constexpr const char* kTriangleBuffer =
    R"({"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"})";

// A one-triangle glTF whose buffer view, accessor and nodes the caller writes.
std::string gltfWith(const std::string& bufferView, const std::string& accessor, const std::string& nodes,
                     const std::string& sceneNodes = "[0]") {
  return std::string(R"({"asset": {"version": "2.0"}, "buffers": [)") + kTriangleBuffer + R"(], "bufferViews": [)" +
         bufferView + R"(], "accessors": [)" + accessor +
         R"(], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": )" + nodes +
         R"(, "scenes": [{"nodes": )" + sceneNodes + R"(}], "scene": 0})";
}

constexpr const char* kView = R"({"buffer": 0, "byteOffset": 0, "byteLength": 36})";
constexpr const char* kAccessor = R"({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"})";

std::span<const uint8_t> bytesOf(const std::string& s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }

// Loading must throw SceneError naming `name` and containing `expect`.
void expectError(const std::string& gltf, const std::string& expect, const std::string& name = "hostile.gltf") {
  try {
    const Scene scene = loadGltfFromMemory(bytesOf(gltf), name);
    ADD_FAILURE() << "loaded (" << scene.instances.size() << " instances); expected an error containing \"" << expect << "\"";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(name, 0), 0u) << "the error does not start with the file's name: " << what;
    EXPECT_NE(what.find(expect), std::string::npos) << what;
  }
}

TEST(HostileGltf, ByteOffsetsThatWrapAroundAreRejected) {
  // offset + length wraps to a small number: 2^64 - 16 + 52 = 36.
  expectError(gltfWith(R"({"buffer": 0, "byteOffset": 18446744073709551600, "byteLength": 52})", kAccessor, R"([{"mesh": 0}])"),
              "runs past the end of buffer 0");
  expectError(gltfWith(kView, R"({"bufferView": 0, "byteOffset": 18446744073709551600, "componentType": 5126, "count": 3, "type": "VEC3"})",
                       R"([{"mesh": 0}])"),
              "runs past the end of its buffer view");
}

TEST(HostileGltf, HugeCountsAreRejectedNotAllocated) {
  // (count - 1) * 12 wraps for a count near 2^62; a count near 2^60 would ask for a 2^64-byte vector.
  for (const char* count : {"1152921504606846976", "4611686018427387905", "18446744073709551615"})
    expectError(gltfWith(kView, std::string(R"({"bufferView": 0, "componentType": 5126, "count": )") + count + R"(, "type": "VEC3"})",
                         R"([{"mesh": 0}])"),
                "runs past the end of its buffer view");
}

TEST(HostileGltf, StrideSmallerThanTheElementIsRejected) {
  expectError(gltfWith(R"({"buffer": 0, "byteOffset": 0, "byteLength": 36, "byteStride": 4})", kAccessor, R"([{"mesh": 0}])"),
              "byteStride");
}

// A GLB whose image lives in a buffer view that runs past the binary chunk.
std::string glbWithImageView(uint64_t viewOffset, uint64_t viewLength) {
  std::string json = R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": )" + std::to_string(viewOffset) + R"(, "byteLength": )" +
                     std::to_string(viewLength) + R"(}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "images": [{"bufferView": 1, "mimeType": "image/png"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
  while (json.size() % 4 != 0) json += ' ';
  std::string bin(36, '\0');
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::memcpy(bin.data(), positions, 36);
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = 12 + 8 + uint32_t(json.size()) + 8 + uint32_t(bin.size());
  return "glTF" + u32(2) + u32(total) + u32(uint32_t(json.size())) + "JSON" + json + u32(uint32_t(bin.size())) + "BIN" +
         std::string(1, '\0') + bin;
}

TEST(HostileGltf, ImageBufferViewsAreCheckedBeforeDecoding) {
  expectError(glbWithImageView(0, 1 << 20), "image 0", "hostile.glb");
  expectError(glbWithImageView(1 << 20, 16), "image 0", "hostile.glb");
  expectError(glbWithImageView(18446744073709551600ull, 32), "image 0", "hostile.glb");
}

TEST(HostileGltf, JsonErrorsSayWhereWithoutTheParsersTags) {
  expectError("{\"asset\": {\"version\": \"2.0\"},\n \"nodes\": [{\"translation\": [1e999, 0, 0]}]}",
              "hostile.gltf: line 2, column 29: the number 1e999 is too large");
  try {
    (void)loadGltfFromMemory(bytesOf("{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [}"), "hostile.gltf");
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 1, column"), std::string::npos) << e.what();
  }
}

TEST(HostileGltf, SharedChildrenThatExplodeStopAtTheInstanceLimitAtOnce) {
  // Node i has node i + 1 as both of its children: 2^40 paths reach the mesh on node 40.
  std::string nodes = "[";
  for (int i = 0; i < 40; ++i) nodes += "{\"children\": [" + std::to_string(i + 1) + ", " + std::to_string(i + 1) + "]},";
  nodes += "{\"mesh\": 0}]";
  const auto start = std::chrono::steady_clock::now();
  expectError(gltfWith(kView, kAccessor, nodes), "more than " + std::to_string(kMaxInstances) + " mesh instances");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

TEST(HostileGltf, SharedChildrenWithinTheLimitAreAllPlaced) {
  // 2^4 paths to the mesh: a legal (if unusual) DAG gives 16 instances.
  std::string nodes = "[";
  for (int i = 0; i < 4; ++i)
    nodes += "{\"children\": [" + std::to_string(i + 1) + ", " + std::to_string(i + 1) + "], \"translation\": [1, 0, 0]},";
  nodes += "{\"mesh\": 0}]";
  const Scene scene = loadGltfFromMemory(bytesOf(gltfWith(kView, kAccessor, nodes)), "dag.gltf");
  EXPECT_EQ(scene.instances.size(), 16u);
  EXPECT_EQ(scene.meshes.size(), 1u);
}

// A chain of 300 nodes whose second half is first reached through a shortcut: every node is counted
// within 256 levels, yet the path through the whole chain is 300 deep.
TEST(HostileGltf, DeepPathsThroughSharedNodesAreRefused) {
  std::string nodes = "[";
  for (int i = 0; i < 299; ++i) nodes += "{\"children\": [" + std::to_string(i + 1) + "]},";
  nodes += R"({"mesh": 0}, {"children": [150, 0]}])";
  expectError(gltfWith(kView, kAccessor, nodes, "[300]"), "deeper than 256 levels");
}

TEST(HostileGltf, CyclesAreNamed) {
  expectError(gltfWith(kView, kAccessor, R"([{"children": [1]}, {"children": [0], "mesh": 0}])"), "cycle through node 0");
}

TEST(HostileGltf, NonFiniteTransformsSkipTheNodeWithAWarning) {
  for (const char* bad : {R"("rotation": [0, 0, 0, 0])", R"("scale": [1e39, 1, 1])", R"("translation": [1e300, 0, 0])",
                          R"("matrix": [1e39, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])"}) {
    SCOPED_TRACE(bad);
    // Node 1 (bad) has node 2 as its child; node 0 is fine.
    const std::string nodes = std::string(R"([{"mesh": 0}, {"mesh": 0, "children": [2], )") + bad + R"(}, {"mesh": 0}])";
    LoadWarnings warnings;
    const Scene scene = loadGltfFromMemory(bytesOf(gltfWith(kView, kAccessor, nodes, "[0, 1]")), "nan.gltf", &warnings);
    ASSERT_EQ(scene.instances.size(), 1u) << "node 1 and its child are skipped";
    EXPECT_EQ(scene.instances[0].customIndex, 0u);
    ASSERT_EQ(warnings.messages.size(), 1u);
    EXPECT_NE(warnings.messages[0].find("nan.gltf: node 1 has a transform that is not finite"), std::string::npos)
        << warnings.messages[0];
  }
  // With only the bad node there is nothing left to render: an error, and the warning says why.
  LoadWarnings warnings;
  EXPECT_THROW(loadGltfFromMemory(bytesOf(gltfWith(kView, kAccessor, R"([{"mesh": 0, "rotation": [0, 0, 0, 0]}])")), "zero.gltf",
                                  &warnings),
               SceneError);
  EXPECT_EQ(warnings.messages.size(), 1u);
}

TEST(HostileGltf, PlacementsBeyondTheFloatRangeAreSkipped) {
  // Finite scale and translation whose product with the mesh overflows float.
  const std::string nodes = R"([{"mesh": 0}, {"mesh": 0, "scale": [3e38, 3e38, 3e38], "translation": [3e38, 0, 0]}])";
  LoadWarnings warnings;
  const Scene scene = loadGltfFromMemory(bytesOf(gltfWith(kView, kAccessor, nodes, "[0, 1]")), "far.gltf", &warnings);
  EXPECT_EQ(scene.instances.size(), 1u);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("node 1"), std::string::npos) << warnings.messages[0];
}

TEST(HostileGltf, RepeatedWarningsAreCapped) {
  std::string nodes = "[";
  for (int i = 0; i < 200; ++i) nodes += R"({"mesh": 0, "rotation": [0, 0, 0, 0]},)";
  nodes += R"({"mesh": 0}])";
  std::string roots = "[";
  for (int i = 0; i <= 200; ++i) roots += std::to_string(i) + (i < 200 ? "," : "]");
  LoadWarnings warnings;
  const Scene scene = loadGltfFromMemory(bytesOf(gltfWith(kView, kAccessor, nodes, roots)), "many.gltf", &warnings);
  EXPECT_EQ(scene.instances.size(), 1u);
  EXPECT_LE(warnings.messages.size(), 33u);
  EXPECT_NE(warnings.messages.back().find("168 more warnings"), std::string::npos) << warnings.messages.back();
}

TEST(HostileGltf, ExternalFilesAreRefusedWhenLoadingFromMemory) {
  const std::string gltf = R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 36, "uri": "../../etc/passwd"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}], "accessors": [)" + std::string(kAccessor) + R"(],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}]})";
  expectError(gltf, "cannot be read");
}

void expectObjError(const std::string& obj, const std::string& expect) {
  try {
    loadObjFromMemory(obj, "", "hostile.obj");
    ADD_FAILURE() << "loaded; expected an error containing \"" << expect << "\"";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
  }
}

TEST(HostileObj, NonFiniteNumbersAreErrorsNamingTheLine) {
  expectObjError("v 0 0 0\nv 1 0 0\n# a comment\nv 1e40 0 0\nf 1 2 3\n", "hostile.obj:4: v 3 has a coordinate that is not a finite float");
  expectObjError("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1e39\nf 1//1 2//1 3//1\n", "hostile.obj:4: vn 1");
  expectObjError("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n  vt -1e39 0\nf 1/1 2/2 3/1\n", "hostile.obj:5: vt 2");
  // Old Mac line ends count as lines, as tinyobjloader reads them; CRLF counts once.
  expectObjError("v 0 0 0\rv 1 0 0\r\nv 1e40 0 0\nf 1 2 3\n", "hostile.obj:3: v 3");
}

TEST(HostileObj, NonFiniteMaterialValuesAreErrors) {
  try {
    loadObjFromMemory("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl hot\nf 1 2 3\n", "newmtl hot\nKe 1e39 0 0\n", "hot.obj");
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("hot.obj: material \"hot\""), std::string::npos) << e.what();
  }
}

TEST(HostileObj, MemoryLoadsMatchTheText) {
  LoadWarnings warnings;
  const Scene scene = loadObjFromMemory("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
                                        "newmtl red\nKd 1 0 0\nmap_Kd red.png\n", "red.obj", &warnings);
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.materials[0].baseColorFactor.x, 1.0f);
  ASSERT_EQ(warnings.messages.size(), 1u) << "the texture cannot be loaded without a directory";
  EXPECT_NE(warnings.messages[0].find("red.png"), std::string::npos);
}

// Coordinates near the float range make centroid extents overflow: the binned build must still give
// a valid tree (the sanitizer build checks it converts no NaN to an integer).
TEST(HostileGeometry, BlasOfCoordinatesNearTheFloatRangeIsValid) {
  MeshBuilder b("far");
  for (int i = 0; i < 64; ++i) {
    const float x = (i % 2 ? 3.0e38f : -3.0e38f) * (1.0f - float(i) / 128.0f);
    b.triangle(b.vertex({x, 0, 0}, {}), b.vertex({x, 1, 0}, {}), b.vertex({x, 0, 1}, {}), 0);
  }
  const Mesh mesh = b.take();
  const Blas blas = buildBlas(mesh);
  EXPECT_EQ(blas.triangles.size(), 64u);
  EXPECT_GE(blas.nodes.size(), 1u);
}

TEST(HostileGeometry, TlasTreatsOverflowingInstancesAsEmpty) {
  const Aabb unit{{0, 0, 0}, {1, 1, 1}};
  const Mat3x4 fine = Mat3x4::identity();
  Mat3x4 huge = Mat3x4::scale({3e38f, 3e38f, 3e38f});
  huge.m[0][3] = 3e38f;
  Mat3x4 nan = Mat3x4::identity();
  nan.m[1][1] = std::numeric_limits<float>::quiet_NaN();
  const Mat3x4 xf[] = {fine, huge, nan, Mat3x4::translation({5, 0, 0})};
  const Aabb boxes[] = {unit, unit, unit, unit};
  const TlasBuild t = buildTlas(xf, boxes);
  EXPECT_FALSE(t.worldBounds[0].empty());
  EXPECT_TRUE(t.worldBounds[1].empty());
  EXPECT_TRUE(t.worldBounds[2].empty());
  EXPECT_EQ(t.mortonCodes[1], kSentinel - 1);
  EXPECT_EQ(t.mortonCodes[2], kSentinel - 1);
  EXPECT_NE(t.mortonCodes[0], t.mortonCodes[3]);
}

#ifndef RTWAVE_REGRESSIONS
#error "RTWAVE_REGRESSIONS (tests/scene/regressions) is set by tests/CMakeLists.txt"
#endif

// Every file under tests/scene/regressions (hostile files and fuzzing finds) loads and builds its
// structures, or fails with an error naming it; quickly either way.
TEST(HostileFiles, RegressionFilesLoadOrFailCleanly) {
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(RTWAVE_REGRESSIONS)) {
    const std::string file = entry.path().string();
    SCOPED_TRACE(file);
    ++files;
    const auto start = std::chrono::steady_clock::now();
    try {
      const Scene scene = loadScene(file);
      (void)buildSceneAccel(scene);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  }
  EXPECT_GE(files, 10u) << "the regression files are missing";
}


// Morph targets may all name one accessor: 300 targets of one 65535-vertex accessor would be 19.7M
// deltas (236 MiB) from a 1 MiB file. Refused at rtwave's 2^24 deltas, naming the limit.
TEST(HostileGltf, MorphTargetsSharingOneAccessorCannotMultiplyIt) {
  constexpr size_t kVertices = 65535, kBytes = kVertices * 12;
  std::string targets;
  for (int t = 0; t < 300; ++t) targets += std::string(t ? "," : "") + R"({"POSITION": 0})";
  const std::string gltf =
      R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": )" + std::to_string(kBytes) +
      R"(, "uri": "data:application/octet-stream;base64,)" + std::string(kBytes / 3 * 4, 'A') +
      R"("}], "bufferViews": [{"buffer": 0, "byteLength": )" + std::to_string(kBytes) +
      R"(}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" + std::to_string(kVertices) +
      R"(, "type": "VEC3"}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "targets": [)" + targets +
      R"(]}]}], "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
  expectError(gltf, "morph targets hold more than 16777216 vertex deltas");
}

}  // namespace
}  // namespace rtwave
