// The browser build has no Draco or meshoptimizer decoder (Debian ships them only as native
// libraries): a compressed glTF is refused with the reason, where the native build decodes it.
#include "scene/gltf_compression.h"

#include <tiny_gltf.h>

namespace rtwave {

DecodedMesh decodeDracoMesh(std::span<const uint8_t>, const std::map<std::string, int>&, const std::map<std::string, bool>&,
                            uint64_t&) {
  throw DecodeError("KHR_draco_mesh_compression is not decoded by the browser build (the native rtwave decodes it)");
}

void decodeMeshoptBufferViews(tinygltf::Model& model, uint64_t) {
  for (size_t v = 0; v < model.bufferViews.size(); ++v)
    if (meshoptExtension(model.bufferViews[v].extensions) != nullptr)
      throw DecodeError("buffer view " + std::to_string(v) +
                        " uses EXT_meshopt_compression, which the browser build does not decode (the native rtwave does)");
}

}  // namespace rtwave
