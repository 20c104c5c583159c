// glTF as real assets come: triangle strips and fans, Draco- and meshopt-compressed geometry, and the
// files rtwave refuses (glTF 1.0, nothing but points and lines) with a plain reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "support/meshopt_asset.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

namespace fs = std::filesystem;

struct WorldTriangle {
  Vec3 a, b, c;
};

std::vector<WorldTriangle> worldTriangles(const Scene& scene) {
  std::vector<WorldTriangle> out;
  for (const Instance& inst : scene.instances) {
    const Mesh& m = scene.meshes[inst.mesh];
    for (size_t t = 0; t < m.triangleCount(); ++t)
      out.push_back({inst.objectToWorld.transformPoint(m.positions[m.indices[3 * t]]),
                     inst.objectToWorld.transformPoint(m.positions[m.indices[3 * t + 1]]),
                     inst.objectToWorld.transformPoint(m.positions[m.indices[3 * t + 2]])});
  }
  return out;
}

// How many of `triangles` contain p (projected along `axis`, the plane's normal), counting only those
// wound like `normal`; -1 if one is wound the other way.
int coverage(const std::vector<WorldTriangle>& triangles, Vec3 p, Vec3 normal) {
  int n = 0;
  for (const WorldTriangle& t : triangles) {
    const Vec3 w = cross(t.b - t.a, t.c - t.a);
    if (dot(w, normal) < 0) return -1;
    const float d0 = dot(cross(t.b - t.a, p - t.a), w), d1 = dot(cross(t.c - t.b, p - t.b), w), d2 = dot(cross(t.a - t.c, p - t.c), w);
    if (d0 > 0 && d1 > 0 && d2 > 0) ++n;
  }
  return n;
}

TEST(GltfFormats, EveryTriangleModeOfTheAssetGeneratorSetIsTheSameSquare) {
  const fs::path dir = test::kModels / "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode";
  // 06 is the plain triangle list; 04/11 strips, 05/12 fans, 13-15 indexed lists of each index type.
  const Scene reference = loadScene((dir / "Mesh_PrimitiveMode_06.gltf").string());
  const std::vector<WorldTriangle> want = worldTriangles(reference);
  ASSERT_EQ(want.size(), 2u);
  const Vec3 normal = normalize(cross(want[0].b - want[0].a, want[0].c - want[0].a));
  Aabb box;
  for (const WorldTriangle& t : want) box.grow(t.a), box.grow(t.b), box.grow(t.c);
  for (const char* name : {"04", "05", "11", "12", "13", "14", "15"}) {
    const fs::path file = dir / ("Mesh_PrimitiveMode_" + std::string(name) + ".gltf");
    LoadWarnings warnings;
    const Scene scene = loadScene(file.string(), &warnings);
    const std::vector<WorldTriangle> got = worldTriangles(scene);
    EXPECT_EQ(got.size(), want.size()) << file;
    EXPECT_TRUE(warnings.messages.empty()) << file << ": " << warnings.messages.front();
    // Sample the square's bounding box: every point covered once where the reference covers it,
    // by triangles wound the same way.
    size_t inside = 0;
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 40; ++j) {
        const Vec3 e = box.hi - box.lo;
        // The square's plane holds two of the box's axes; the third has no extent.
        const Vec3 u = e.x > 0 ? Vec3{e.x, 0, 0} : Vec3{0, e.y, 0}, v = e.z > 0 ? Vec3{0, 0, e.z} : Vec3{0, e.y, 0};
        // Offsets keep the points off the square's diagonals, where the triangulations differ.
        const Vec3 p = box.lo + u * ((i + 0.31f) / 40.0f) + v * ((j + 0.17f) / 40.0f);
        const int expected = coverage(want, p, normal);
        inside += expected > 0;
        ASSERT_EQ(coverage(got, p, normal), expected) << file << " at " << i << "," << j;
      }
    EXPECT_EQ(inside, 1600u);
  }
}

TEST(GltfFormats, PointsAndLinesOnlyFailWithTheReason) {
  const fs::path dir = test::kModels / "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode";
  const struct {
    const char* file;
    const char* mode;
  } cases[] = {{"Mesh_PrimitiveMode_00.gltf", "POINTS (mode 0)"}, {"Mesh_PrimitiveMode_01.gltf", "LINES (mode 1)"},
               {"Mesh_PrimitiveMode_02.gltf", "LINE_LOOP (mode 2)"}, {"Mesh_PrimitiveMode_10.gltf", "LINE_STRIP (mode 3)"}};
  for (const auto& c : cases) {
    try {
      loadScene((dir / c.file).string());
      ADD_FAILURE() << c.file << " loaded";
    } catch (const SceneError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("no triangle meshes"), std::string::npos) << what;
      EXPECT_NE(what.find(c.mode), std::string::npos) << what;
      EXPECT_NE(what.find(c.file), std::string::npos) << what;
    }
  }
}

TEST(GltfFormats, GltfOneIsRefusedByName) {
  for (const char* file : {"glTF/BoxTextured-glTF/BoxTextured.gltf", "glTF/BoxTextured-glTF-Binary/BoxTextured.glb",
                           "glTF/TwoBoxes/TwoBoxes.gltf", "glTF/CesiumMilkTruck/CesiumMilkTruck.gltf"}) {
    try {
      loadScene((test::kModels / file).string());
      ADD_FAILURE() << file << " loaded";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("glTF 1.0 is not supported"), std::string::npos) << e.what();
    }
  }
}

Aabb worldBounds(const Scene& scene) {
  Aabb box;
  for (const WorldTriangle& t : worldTriangles(scene)) box.grow(t.a), box.grow(t.b), box.grow(t.c);
  return box;
}

TEST(GltfFormats, DracoCompressedEngineMatchesTheUncompressedOne) {
  LoadWarnings warnings;
  const Scene draco = loadScene((test::kModels / "glTF2/draco/2CylinderEngine.gltf").string(), &warnings);
  const Scene plain = loadScene(test::kCylinderEngine.string());
  EXPECT_EQ(draco.instances.size(), plain.instances.size());
  // The Draco encoder dropped the uncompressed file's degenerate triangles (11154 repeat an index;
  // a few more collapse when positions are quantized): compare what has area.
  auto area = [](const std::vector<WorldTriangle>& ts) {
    double sum = 0;
    size_t withArea = 0;
    for (const WorldTriangle& t : ts) {
      const double a = 0.5 * double(length(cross(t.b - t.a, t.c - t.a)));
      sum += a;
      withArea += a > 0;
    }
    return std::pair{sum, withArea};
  };
  const auto [dracoArea, dracoTriangles] = area(worldTriangles(draco));
  const auto [plainArea, plainTriangles] = area(worldTriangles(plain));
  EXPECT_NEAR(dracoArea, plainArea, 1e-3 * plainArea);
  EXPECT_NEAR(double(dracoTriangles), double(plainTriangles), 1e-3 * double(plainTriangles));
  EXPECT_GT(dracoTriangles, 100000u);
  const Aabb a = worldBounds(draco), b = worldBounds(plain);
  const float extent = length(b.hi - b.lo);
  EXPECT_LT(length(a.lo - b.lo), 1e-3f * extent);  // Draco quantizes positions
  EXPECT_LT(length(a.hi - b.hi), 1e-3f * extent);
  for (const Mesh& m : draco.meshes) EXPECT_EQ(m.normals.size(), m.positions.size());
  for (const std::string& w : warnings.messages) EXPECT_EQ(w.find("draco"), std::string::npos) << w;
}

// ---- EXT_meshopt_compression: a small mesh encoded with meshoptimizer's own encoder ----

Scene loadText(const std::string& text, const std::string& name) {
  return loadGltfFromMemory({reinterpret_cast<const uint8_t*>(text.data()), text.size()}, name);
}

// ---- KHR_mesh_quantization: integer attributes as gltfpack writes them by default ----

// A triangle with int16 unnormalized positions (0..1000, stride 8), int8 normalized normals (stride
// 4) and uint16 normalized UVs, dequantized by its node's scale of 0.001; `extensions` is the file's
// extensionsUsed list.
std::string quantizedTriangle(const std::string& extensions) {
  std::vector<uint8_t> bin(24 + 12 + 12);
  const int16_t p[3][4] = {{0, 0, 0, 0}, {1000, 0, 0, 0}, {0, 1000, 0, 0}};
  std::memcpy(bin.data(), p, 24);
  const int8_t n[3][4] = {{0, 0, 127, 0}, {0, 0, 127, 0}, {0, 0, 127, 0}};
  std::memcpy(bin.data() + 24, n, 12);
  const uint16_t uv[3][2] = {{0, 0}, {65535, 0}, {0, 32768}};
  std::memcpy(bin.data() + 36, uv, 12);
  return R"({"asset": {"version": "2.0"}, "extensionsUsed": [)" + extensions + R"(],
    "buffers": [{"byteLength": 48, "uri": "data:application/octet-stream;base64,)" + test::base64(bin) + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 24, "byteStride": 8},
                    {"buffer": 0, "byteOffset": 24, "byteLength": 12, "byteStride": 4},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 12, "byteStride": 4}],
    "accessors": [{"bufferView": 0, "componentType": 5122, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1000, 1000, 0]},
                  {"bufferView": 1, "componentType": 5120, "normalized": true, "count": 3, "type": "VEC3"},
                  {"bufferView": 2, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC2"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}]}],
    "nodes": [{"mesh": 0, "scale": [0.001, 0.001, 0.001]}]})";
}

TEST(GltfFormats, QuantizedAttributesDecodeAsKhrMeshQuantizationSays) {
  const Scene scene = loadText(quantizedTriangle(R"("KHR_mesh_quantization")"), "quantized.gltf");
  const std::vector<WorldTriangle> t = worldTriangles(scene);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_LT(length(t[0].a - Vec3{0, 0, 0}) + length(t[0].b - Vec3{1, 0, 0}) + length(t[0].c - Vec3{0, 1, 0}), 1e-6f);
  const Mesh& m = scene.meshes[0];
  ASSERT_EQ(m.normals.size(), 3u);
  EXPECT_FLOAT_EQ(m.normals[0].z, 1.0f);
  ASSERT_EQ(m.uvs.size(), 3u);
  EXPECT_FLOAT_EQ(m.uvs[1].x, 1.0f);
  EXPECT_NEAR(m.uvs[2].y, 32768.0f / 65535.0f, 1e-7f);
  try {
    (void)loadText(quantizedTriangle(""), "plain.gltf");
    ADD_FAILURE() << "unnormalized integer positions loaded without KHR_mesh_quantization";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("need KHR_mesh_quantization"), std::string::npos) << e.what();
  }
}


TEST(GltfFormats, MeshoptCompressedViewsDecodeToTheOriginalMesh) {
  using namespace test;
  const GridMesh g = grid(12);
  const std::vector<uint8_t> glb = meshoptGlb(g);
  for (const char* mode : {"TRIANGLES", "INDICES", "GLB"}) {
    const bool binary = std::string(mode) == "GLB";
    const Scene scene = binary ? loadGltfFromMemory(glb, "meshopt.glb") : loadText(meshoptGltf(g, mode), "meshopt.gltf");
    ASSERT_EQ(scene.meshes.size(), 1u) << mode;
    const Mesh& m = scene.meshes[0];
    ASSERT_EQ(m.positions.size(), g.positions.size() / 3) << mode;
    for (size_t k = 0; k < m.positions.size(); ++k) {
      EXPECT_EQ(m.positions[k].x, g.positions[3 * k]);
      EXPECT_EQ(m.positions[k].y, g.positions[3 * k + 1]);
      EXPECT_EQ(m.positions[k].z, g.positions[3 * k + 2]);
    }
    // TRIANGLES may start a triangle at another corner (same winding); compare each rotated to its
    // smallest index first.
    auto canonical = [](std::vector<uint32_t> v) {
      for (size_t t = 0; t + 2 < v.size(); t += 3)
        while (v[t] > v[t + 1] || v[t] > v[t + 2]) std::rotate(v.begin() + std::ptrdiff_t(t), v.begin() + std::ptrdiff_t(t) + 1, v.begin() + std::ptrdiff_t(t) + 3);
      return v;
    };
    EXPECT_EQ(canonical(m.indices), canonical(g.indices)) << mode;
    if (std::string(mode) == "INDICES") EXPECT_EQ(m.indices, g.indices);
  }
}

TEST(GltfFormats, MeshoptExponentialFilterDecodesWithinItsPrecision) {
  const test::GridMesh g = test::grid(12);
  const Scene scene = loadText(test::meshoptGltf(g, "TRIANGLES", false, /*exponential=*/true), "meshopt-exp.gltf");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  ASSERT_EQ(m.positions.size(), g.positions.size() / 3);
  float worst = 0;
  bool exact = true;
  for (size_t k = 0; k < m.positions.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const float got = (&m.positions[k].x)[c], want = g.positions[3 * k + size_t(c)];
      worst = std::max(worst, std::abs(got - want));
      exact = exact && got == want;
    }
  EXPECT_LT(worst, 1e-4f) << "15-bit mantissas of values up to 1";
  EXPECT_FALSE(exact) << "the filter was not applied: the values came through unquantized";
}

TEST(GltfFormats, MalformedMeshoptDataIsAnErrorNamingTheView) {
  try {
    loadText(test::meshoptGltf(test::grid(12), "TRIANGLES", /*corrupt=*/true), "broken-meshopt.gltf");
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken-meshopt.gltf: buffer view 0 (meshopt)"), std::string::npos) << what;
  }
}

TEST(GltfFormats, MeshoptViewsCannotAskForMoreMemoryThanTheLimit) {
  // A few compressed bytes claiming 2^26 vertices of 256 bytes (16 GiB decoded).
  std::string json = test::meshoptGltf(test::grid(12), "TRIANGLES");
  const std::string from = R"("byteStride": 12, "count": 169, "mode": "ATTRIBUTES")";
  ASSERT_NE(json.find(from), std::string::npos);
  json.replace(json.find(from), from.size(), R"("byteStride": 256, "count": 67108864, "mode": "ATTRIBUTES")");
  try {
    loadText(json, "huge-meshopt.gltf");
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("over rtwave's limit of"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rtwave
