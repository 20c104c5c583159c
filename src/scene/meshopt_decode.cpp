// EXT_meshopt_compression / KHR_meshopt_compression: Debian's libmeshoptimizer decodes the views.
#include <tiny_gltf.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>

#include "scene/checked_size.h"
#include "scene/gltf_compression.h"

namespace rtwave {

void decodeMeshoptBufferViews(tinygltf::Model& model, uint64_t maxBytes) {
  uint64_t decodedSoFar = 0;
  for (size_t v = 0; v < model.bufferViews.size(); ++v) {
    const tinygltf::Value* ext = meshoptExtension(model.bufferViews[v].extensions);
    if (ext == nullptr) continue;
    const std::string what = "buffer view " + std::to_string(v) + " (meshopt): ";
    auto number = [&](const char* key, bool required, uint64_t fallback) -> uint64_t {
      if (!ext->Has(key)) {
        if (required) throw DecodeError(what + "no \"" + key + "\"");
        return fallback;
      }
      const tinygltf::Value& x = ext->Get(key);
      const double d = x.IsNumber() ? x.GetNumberAsDouble() : -1;
      if (!(d >= 0 && d <= 9.0e15) || d != std::floor(d)) throw DecodeError(what + "\"" + key + "\" is not a whole number");
      return uint64_t(d);
    };
    auto text = [&](const char* key, const char* fallback) {
      return ext->Has(key) && ext->Get(key).IsString() ? ext->Get(key).Get<std::string>() : std::string(fallback);
    };
    const uint64_t buffer = number("buffer", true, 0), offset = number("byteOffset", false, 0);
    const uint64_t length = number("byteLength", true, 0), stride = number("byteStride", true, 0), count = number("count", true, 0);
    const std::string mode = text("mode", ""), filter = text("filter", "NONE");
    if (buffer >= model.buffers.size()) throw DecodeError(what + "buffer " + std::to_string(buffer) + " does not exist");
    const std::vector<unsigned char>& source = model.buffers[size_t(buffer)].data;
    if (!rangeFits(offset, length, source.size()))
      throw DecodeError(what + std::to_string(length) + " bytes from offset " + std::to_string(offset) + " run past the end of buffer " +
                        std::to_string(buffer) + " (" + std::to_string(source.size()) + " bytes)");
    const std::optional<size_t> size = checkedMul(count, stride);
    if (!size || *size > maxBytes - decodedSoFar)
      throw DecodeError(what + std::to_string(count) + " elements of " + std::to_string(stride) + " bytes would take the file's " +
                        "decoded geometry over rtwave's limit of " + std::to_string(maxBytes) + " bytes");
    decodedSoFar += *size;
    std::vector<unsigned char> decoded(*size);
    const unsigned char* in = source.data() + offset;
    int rc = -1;
    if (mode == "ATTRIBUTES") {
      if (stride == 0 || stride > 256 || stride % 4 != 0) throw DecodeError(what + "ATTRIBUTES need a byteStride that is a multiple of 4, up to 256");
      rc = meshopt_decodeVertexBuffer(decoded.data(), count, stride, in, length);
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
      if (stride != 2 && stride != 4) throw DecodeError(what + mode + " need a byteStride of 2 or 4");
      if (mode == "TRIANGLES" && count % 3 != 0) throw DecodeError(what + "TRIANGLES need a count that is a multiple of 3");
      rc = mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(decoded.data(), count, stride, in, length)
                               : meshopt_decodeIndexSequence(decoded.data(), count, stride, in, length);
    } else {
      throw DecodeError(what + "unknown mode \"" + mode + "\" (ATTRIBUTES, TRIANGLES or INDICES)");
    }
    if (rc != 0) throw DecodeError(what + "the compressed data is malformed");
    if (filter == "OCTAHEDRAL") {
      if (stride != 4 && stride != 8) throw DecodeError(what + "the OCTAHEDRAL filter needs a byteStride of 4 or 8");
      meshopt_decodeFilterOct(decoded.data(), count, stride);
    } else if (filter == "QUATERNION") {
      if (stride != 8) throw DecodeError(what + "the QUATERNION filter needs a byteStride of 8");
      meshopt_decodeFilterQuat(decoded.data(), count, stride);
    } else if (filter == "EXPONENTIAL") {
      if (stride % 4 != 0) throw DecodeError(what + "the EXPONENTIAL filter needs a byteStride that is a multiple of 4");
      meshopt_decodeFilterExp(decoded.data(), count, stride);
    } else if (filter != "NONE") {
      throw DecodeError(what + "unknown filter \"" + filter + "\"");
    }
    tinygltf::Buffer out;
    out.data = std::move(decoded);
    model.buffers.push_back(std::move(out));
    tinygltf::BufferView& view = model.bufferViews[v];
    view.buffer = int(model.buffers.size() - 1);
    view.byteOffset = 0;
    view.byteLength = *size;
    view.byteStride = mode == "ATTRIBUTES" ? size_t(stride) : 0;
  }
}

}  // namespace rtwave
