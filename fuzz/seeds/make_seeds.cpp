// Writes the compressed-glTF seeds of the fuzz smoke runs (no Debian package ships a self-contained
// Draco or meshopt .gltf): a grid mesh compressed with Draco's encoder and with meshoptimizer's.
// The image seeds (png_bomb_16384.png, hdr_*.hdr, texture_bomb.gltf) were written by hand: headers
// that declare far more texels than their bytes hold, and an HDR run of length 0.
//   c++ -std=c++20 -Itests fuzz/seeds/make_seeds.cpp -ldraco -lmeshoptimizer -o /tmp/make_seeds && /tmp/make_seeds fuzz/seeds
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>

#include <fstream>

#include "support/draco_asset.h"
#include "support/meshopt_asset.h"

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const rtwave::test::GridMesh g = rtwave::test::grid(6);
  std::ofstream(dir + "/meshopt_grid.gltf") << rtwave::test::meshoptGltf(g, "TRIANGLES");

  draco::TriangleSoupMeshBuilder builder;
  const int faces = int(g.indices.size() / 3);
  builder.Start(faces);
  const int position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (int f = 0; f < faces; ++f)
    builder.SetAttributeValuesForFace(position, draco::FaceIndex(f), &g.positions[3 * g.indices[3 * f]],
                                      &g.positions[3 * g.indices[3 * f + 1]], &g.positions[3 * g.indices[3 * f + 2]]);
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  draco::EncoderBuffer buffer;
  if (!encoder.EncodeMeshToBuffer(*mesh, &buffer).ok()) return 1;
  std::vector<uint8_t> bytes(buffer.data(), buffer.data() + buffer.size());
  const int id = mesh->attribute(position)->unique_id();
  std::ofstream(dir + "/draco_grid.gltf")
      << R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
  "extensionsRequired": ["KHR_draco_mesh_compression"],
  "buffers": [{"byteLength": )" << bytes.size() << R"(, "uri": "data:application/octet-stream;base64,)"
      << rtwave::test::base64(bytes) << R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" << bytes.size() << R"(}],
  "accessors": [{"componentType": 5126, "count": )" << mesh->num_points() << R"(, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0.4]},
                {"componentType": 5125, "count": )" << g.indices.size() << R"(, "type": "SCALAR"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,
    "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": )" << id << R"(}}}}]}],
  "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";

  // A Draco size bomb: 1024 triangles with 48 constant int32 vec4 attributes, a few kB of stream that
  // decodes to megabytes; mutations of its counts ask for gigabytes.
  const rtwave::test::WideAttributeMesh wide = rtwave::test::wideAttributeMesh(1024, 48);
  const std::unique_ptr<draco::Mesh>& wideMesh = wide.mesh;
  const int widePosition = wide.position;
  draco::EncoderBuffer wideBuffer;
  draco::Encoder wideEncoder;
  wideEncoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 11);
  if (!wideEncoder.EncodeMeshToBuffer(*wideMesh, &wideBuffer).ok()) return 1;
  const std::vector<uint8_t> wideBytes(wideBuffer.data(), wideBuffer.data() + wideBuffer.size());
  std::ofstream(dir + "/draco_wide_attributes.gltf")
      << R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
  "buffers": [{"byteLength": )" << wideBytes.size() << R"(, "uri": "data:application/octet-stream;base64,)"
      << rtwave::test::base64(wideBytes) << R"("}],
  "bufferViews": [{"buffer": 0, "byteLength": )" << wideBytes.size() << R"(}],
  "accessors": [{"componentType": 5126, "count": )" << wideMesh->num_points() << R"(, "type": "VEC3"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0},
    "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": )"
      << wideMesh->attribute(widePosition)->unique_id() << R"(}}}}]}],
  "nodes": [{"mesh": 0}]})";
  return 0;
}
