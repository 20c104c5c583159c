// KHR_draco_mesh_compression through libdraco's own encoder: the accessor's normalization applied
// once (libdraco normalizes on its own when the Draco attribute says so), and the decode budget
// checked from the stream's counts before libdraco allocates.
#include <gtest/gtest.h>

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>

#include <string>
#include <vector>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "scene/gltf_compression.h"
#include "support/draco_asset.h"
#include "support/meshopt_asset.h"

namespace rtwave {
namespace {

std::vector<uint8_t> encode(const draco::Mesh& mesh, draco::MeshEncoderMethod method) {
  draco::Encoder encoder;
  encoder.SetEncodingMethod(method);
  draco::EncoderBuffer buffer;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(mesh, &buffer).ok());
  return {buffer.data(), buffer.data() + buffer.size()};
}

// One triangle: int8 positions (0,0,0) (100,0,0) (0,100,0), and COLOR_0 as uint8 (255, 128, 0),
// both flagged normalized in the Draco stream.
struct Triangle {
  std::unique_ptr<draco::Mesh> mesh;
  int position = 0, color = 0;
};
Triangle normalizedTriangle() {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(1);
  Triangle t;
  t.position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_INT8);
  t.color = builder.AddAttribute(draco::GeometryAttribute::COLOR, 3, draco::DT_UINT8);
  const int8_t p[3][3] = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}};
  builder.SetAttributeValuesForFace(t.position, draco::FaceIndex(0), p[0], p[1], p[2]);
  const uint8_t c[3] = {255, 128, 0};
  builder.SetAttributeValuesForFace(t.color, draco::FaceIndex(0), c, c, c);
  t.mesh = builder.Finalize();
  t.mesh->attribute(t.position)->set_normalized(true);
  t.mesh->attribute(t.color)->set_normalized(true);
  return t;
}

std::string gltfOf(const std::vector<uint8_t>& bytes, const Triangle& t, bool positionsNormalized) {
  return R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression", "KHR_mesh_quantization"],
  "buffers": [{"byteLength": )" + std::to_string(bytes.size()) + R"(, "uri": "data:application/octet-stream;base64,)" +
         test::base64(bytes) + R"("}],
  "bufferViews": [{"buffer": 0, "byteLength": )" + std::to_string(bytes.size()) + R"(}],
  "accessors": [{"componentType": 5120, "count": 3, "type": "VEC3", "normalized": )" + (positionsNormalized ? "true" : "false") +
         R"(, "min": [0, 0, 0], "max": [100, 100, 0]},
                {"componentType": 5121, "count": 3, "type": "VEC3", "normalized": true}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1},
    "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": )" +
         std::to_string(t.mesh->attribute(t.position)->unique_id()) + R"(, "COLOR_0": )" +
         std::to_string(t.mesh->attribute(t.color)->unique_id()) + R"(}}}}]}],
  "nodes": [{"mesh": 0}]})";
}

Scene load(const std::string& text) {
  return loadGltfFromMemory({reinterpret_cast<const uint8_t*>(text.data()), text.size()}, "draco.gltf");
}

TEST(Draco, TheAccessorsNormalizationIsAppliedOnce) {
  for (const draco::MeshEncoderMethod method : {draco::MESH_SEQUENTIAL_ENCODING, draco::MESH_EDGEBREAKER_ENCODING}) {
    SCOPED_TRACE(method);
    const Triangle t = normalizedTriangle();
    const std::vector<uint8_t> bytes = encode(*t.mesh, method);
    const Scene raw = load(gltfOf(bytes, t, false));
    ASSERT_EQ(raw.meshes.size(), 1u);
    const Mesh& m = raw.meshes[0];
    ASSERT_EQ(m.colors.size(), 3u);
    EXPECT_FLOAT_EQ(m.colors[0].x, 1.0f);
    EXPECT_NEAR(m.colors[0].y, 128.0f / 255.0f, 1e-6f);
    EXPECT_FLOAT_EQ(m.colors[0].z, 0.0f);
    float largest = 0;
    for (const Vec3& p : m.positions) largest = std::max({largest, p.x, p.y, p.z});
    EXPECT_FLOAT_EQ(largest, 100.0f) << "unnormalized int8 positions keep their integer values";
    const Scene unit = load(gltfOf(bytes, t, true));
    largest = 0;
    for (const Vec3& p : unit.meshes[0].positions) largest = std::max({largest, p.x, p.y, p.z});
    EXPECT_FLOAT_EQ(largest, 100.0f / 127.0f) << "normalized int8 positions are divided by 127 once";
  }
}

TEST(Draco, WideAttributesOverTheBudgetAreRefusedBeforeDecoding) {
  // 20000 triangles with 32 constant int32 vec4 attributes: a few kB of stream, 20 MB to decode.
  const int faces = 20000;
  const test::WideAttributeMesh wide = test::wideAttributeMesh(faces, 32);
  const std::unique_ptr<draco::Mesh>& mesh = wide.mesh;
  const int position = wide.position;
  const std::map<std::string, int> ids = {{"POSITION", mesh->attribute(position)->unique_id()}};
  for (const draco::MeshEncoderMethod method : {draco::MESH_SEQUENTIAL_ENCODING, draco::MESH_EDGEBREAKER_ENCODING}) {
    SCOPED_TRACE(method);
    const std::vector<uint8_t> bytes = encode(*mesh, method);
    uint64_t budget = kMaxDracoDecodeBytes;
    EXPECT_EQ(decodeDracoMesh(bytes, ids, {}, budget).indices.size(), size_t(faces) * 3);
    EXPECT_LT(budget, kMaxDracoDecodeBytes - 20'000'000) << "the attributes were charged";
    uint64_t small = 10'000'000;  // the connectivity fits, the attributes do not
    try {
      (void)decodeDracoMesh(bytes, ids, {}, small);
      ADD_FAILURE() << "decoded over the budget";
    } catch (const DecodeError& e) {
      EXPECT_NE(std::string(e.what()).find("33 attributes of"), std::string::npos) << e.what();
    }
    uint64_t tiny = 1000;  // not even the connectivity
    try {
      (void)decodeDracoMesh(bytes, ids, {}, tiny);
      ADD_FAILURE() << "decoded over the budget";
    } catch (const DecodeError& e) {
      EXPECT_NE(std::string(e.what()).find("20000 faces"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace rtwave
