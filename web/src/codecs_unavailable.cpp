// The browser build has no Draco, meshoptimizer or WebP decoder (Debian ships them only as native
// libraries): a compressed glTF or a WebP texture is refused with the reason, where the native build
// decodes it.
#include "image/image_decode.h"
#include "image/webp_decode.h"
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

bool webpSize(std::span<const uint8_t>, int&, int&, const std::string& context) {
  throw ImageDecodeError(context, "a WebP image (EXT_texture_webp), which the browser build does not decode (the native rtwave does)");
}

std::vector<uint8_t> decodeWebp(std::span<const uint8_t>, int, int) {
  return {};
}

}  // namespace rtwave
