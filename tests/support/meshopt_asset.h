// A glTF whose geometry is EXT_meshopt_compression-compressed, written with meshoptimizer's own
// encoder, for the loader's tests and the CLI's: no file in Debian's packages uses the extension.
#pragma once

#include <meshoptimizer.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace rtwave::test {

inline std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t n = (uint32_t(bytes[i]) << 16) | (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += digits[(n >> 18) & 63];
    out += digits[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[n & 63] : '=';
  }
  return out;
}

struct GridMesh {
  std::vector<float> positions;  // xyz per vertex
  std::vector<uint32_t> indices;
};

// An n x n grid of quads over [0, 1]^2, its heights varied so no two rows are alike.
inline GridMesh grid(int n) {
  GridMesh g;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) g.positions.insert(g.positions.end(), {float(x) / n, float(y) / n, 0.1f * float((x * 7 + y * 3) % 5)});
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const uint32_t a = uint32_t(y * (n + 1) + x), b = a + 1, c = a + uint32_t(n) + 1, d = c + 1;
      g.indices.insert(g.indices.end(), {a, b, d, a, d, c});
    }
  return g;
}

struct MeshoptFile {
  std::string json;
  std::vector<uint8_t> compressed;  // buffer 0: in the JSON as a data uri, or a .glb's BIN chunk
};

// The grid with its views meshopt-compressed (`indexMode` TRIANGLES or INDICES) and the fallback
// buffer the extension describes (no uri). `corrupt` truncates the compressed vertices; `exponential`
// passes the positions through the EXPONENTIAL filter (15-bit mantissas) first.
inline MeshoptFile meshoptParts(const GridMesh& g, const std::string& indexMode, bool corrupt, bool embedded,
                                bool exponential = false) {
  const size_t vertices = g.positions.size() / 3;
  std::vector<float> filtered = g.positions;
  if (exponential) meshopt_encodeFilterExp(filtered.data(), vertices, 12, 15, g.positions.data());
  std::vector<uint8_t> v(meshopt_encodeVertexBufferBound(vertices, 12));
  v.resize(meshopt_encodeVertexBuffer(v.data(), v.size(), filtered.data(), vertices, 12));
  std::vector<uint8_t> i(meshopt_encodeIndexBufferBound(g.indices.size(), vertices));
  i.resize(indexMode == "TRIANGLES" ? meshopt_encodeIndexBuffer(i.data(), i.size(), g.indices.data(), g.indices.size())
                                    : meshopt_encodeIndexSequence(i.data(), i.size(), g.indices.data(), g.indices.size()));
  if (corrupt) v.resize(v.size() / 2);
  MeshoptFile f;
  f.compressed = v;
  while (f.compressed.size() % 4) f.compressed.push_back(0);
  const size_t indexOffset = f.compressed.size();
  f.compressed.insert(f.compressed.end(), i.begin(), i.end());
  while (f.compressed.size() % 4) f.compressed.push_back(0);
  const size_t vertexBytes = vertices * 12, indexBytes = g.indices.size() * 4;
  const std::string uri = embedded ? R"(, "uri": "data:application/octet-stream;base64,)" + base64(f.compressed) + "\"" : "";
  f.json = R"({"asset": {"version": "2.0"}, "extensionsUsed": ["EXT_meshopt_compression"],
    "extensionsRequired": ["EXT_meshopt_compression"],
    "buffers": [{"byteLength": )" + std::to_string(f.compressed.size()) + uri + R"(},
                {"byteLength": )" + std::to_string(vertexBytes + indexBytes) + R"(, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}],
    "bufferViews": [
      {"buffer": 1, "byteOffset": 0, "byteLength": )" + std::to_string(vertexBytes) + R"(, "byteStride": 12,
       "extensions": {"EXT_meshopt_compression": {"buffer": 0, "byteOffset": 0, "byteLength": )" + std::to_string(v.size()) +
           R"(, "byteStride": 12, "count": )" + std::to_string(vertices) + R"(, "mode": "ATTRIBUTES")" +
           (exponential ? R"(, "filter": "EXPONENTIAL")" : "") + R"(}}},
      {"buffer": 1, "byteOffset": )" + std::to_string(vertexBytes) + R"(, "byteLength": )" + std::to_string(indexBytes) + R"(,
       "extensions": {"EXT_meshopt_compression": {"buffer": 0, "byteOffset": )" + std::to_string(indexOffset) + R"(, "byteLength": )" +
           std::to_string(i.size()) + R"(, "byteStride": 4, "count": )" + std::to_string(g.indices.size()) + R"(, "mode": ")" + indexMode +
           R"("}}}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" + std::to_string(vertices) + R"(, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0.4]},
                  {"bufferView": 1, "componentType": 5125, "count": )" + std::to_string(g.indices.size()) + R"(, "type": "SCALAR"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
  return f;
}

inline std::string meshoptGltf(const GridMesh& g, const std::string& indexMode, bool corrupt = false, bool exponential = false) {
  return meshoptParts(g, indexMode, corrupt, /*embedded=*/true, exponential).json;
}

// The same as a .glb: the JSON chunk, then the compressed bytes as the BIN chunk (buffer 0, no uri).
inline std::vector<uint8_t> meshoptGlb(const GridMesh& g) {
  MeshoptFile f = meshoptParts(g, "TRIANGLES", false, /*embedded=*/false);
  while (f.json.size() % 4) f.json.push_back(' ');
  std::vector<uint8_t> out;
  auto put = [&out](uint32_t x) {
    for (int k = 0; k < 4; ++k) out.push_back(uint8_t(x >> (8 * k)));
  };
  out.insert(out.end(), {'g', 'l', 'T', 'F'});
  put(2);
  put(uint32_t(12 + 8 + f.json.size() + 8 + f.compressed.size()));
  put(uint32_t(f.json.size()));
  out.insert(out.end(), {'J', 'S', 'O', 'N'});
  out.insert(out.end(), f.json.begin(), f.json.end());
  put(uint32_t(f.compressed.size()));
  out.insert(out.end(), {'B', 'I', 'N', 0});
  out.insert(out.end(), f.compressed.begin(), f.compressed.end());
  return out;
}

}  // namespace rtwave::test
