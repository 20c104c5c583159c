// Compressed glTF geometry: KHR_draco_mesh_compression primitives (Debian's libdraco) and
// EXT_meshopt_compression buffer views (Debian's libmeshoptimizer). Both decode from bytes a hostile
// file controls: every size is checked before anything is allocated or read.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtwave/error.h"

namespace tinygltf {
class Model;
class Value;
}

namespace rtwave {

// What a decoder could not do. Its message starts with the innermost DecodeContext alive where it is
// made ("file.gltf: mesh 0 primitive 1: "), so that it is whole where it is thrown: the browser build
// cannot catch an exception to add the file's name on its way out.
class DecodeError : public SceneError {
 public:
  explicit DecodeError(const std::string& what);
};

// The context DecodeErrors made while it lives start with (nested: the innermost wins).
class DecodeContext {
 public:
  explicit DecodeContext(std::string prefix);
  ~DecodeContext();
  DecodeContext(const DecodeContext&) = delete;
  DecodeContext& operator=(const DecodeContext&) = delete;
  [[nodiscard]] const std::string& prefix() const noexcept { return prefix_; }

 private:
  std::string prefix_;
  const DecodeContext* previous_;
};

// One decoded attribute: `components` floats per point, integers mapped to [0, 1] / [-1, 1] when
// `normalized` asked for it.
struct DecodedAttribute {
  int components = 0;
  std::vector<float> values;
};

struct DecodedMesh {
  uint32_t points = 0;
  std::vector<uint32_t> indices;                         // 3 per triangle, each < points
  std::map<std::string, DecodedAttribute> attributes;    // by glTF name: POSITION, NORMAL, ...
};

// What all Draco primitives of one file may take to decode, together.
inline constexpr uint64_t kMaxDracoDecodeBytes = uint64_t{1} << 30;

// Decodes a Draco mesh. `attributeIds` maps glTF attribute names to the Draco unique ids the extension
// gives; `normalized` says which of them the file's accessors declare as normalized integers (the
// accessor decides, whatever the Draco attribute's own flag says). The stream's face, point and
// attribute counts are charged to `budget` (bytes, shared by a file's primitives) before libdraco
// allocates for them; over it, a DecodeError names the counts.
DecodedMesh decodeDracoMesh(std::span<const uint8_t> bytes, const std::map<std::string, int>& attributeIds,
                            const std::map<std::string, bool>& normalized, uint64_t& budget);

// The EXT_meshopt_compression (or KHR_meshopt_compression) extension object of a glTF object (a
// buffer or buffer view), or nullptr.
const nlohmann::json* meshoptExtension(const nlohmann::json& object);
// The same, from a parsed buffer view's extensions (a tinygltf::ExtensionMap).
const tinygltf::Value* meshoptExtension(const std::map<std::string, tinygltf::Value>& extensions);

// Rewrites what tinygltf (which knows neither extension) would refuse in a compressed file: buffers
// that only exist as EXT_meshopt_compression fallbacks (no uri) get a 4-byte data uri, and Draco
// primitives lose their indices accessor, which has no buffer view (Draco gives the faces). Returns
// whether `doc` was changed.
bool prepareCompressedJson(nlohmann::json& doc);

// Replaces each EXT_meshopt_compression (or KHR_meshopt_compression) buffer view's bytes with the
// decoded ones, in a buffer of its own. `maxBytes` bounds what all views of the file decode to
// together (a few compressed bytes can ask for a lot).
void decodeMeshoptBufferViews(tinygltf::Model& model, uint64_t maxBytes);

}  // namespace rtwave
