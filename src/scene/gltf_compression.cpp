#include "scene/gltf_compression.h"

#include <draco/compression/decode.h>
#include <tiny_gltf.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene/checked_size.h"

namespace rtwave {

namespace {

// The largest integer of a Draco data type, for normalized attributes; 0 for floats.
double normalizedScale(draco::DataType type) {
  switch (type) {
    case draco::DT_UINT8: return 255.0;
    case draco::DT_INT8: return 127.0;
    case draco::DT_UINT16: return 65535.0;
    case draco::DT_INT16: return 32767.0;
    default: return 0.0;
  }
}

}  // namespace

DecodedMesh decodeDracoMesh(std::span<const uint8_t> bytes, const std::map<std::string, int>& attributeIds,
                            const std::map<std::string, bool>& normalized) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) throw DecodeError("Draco: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh>& mesh = decoded.value();
  DecodedMesh out;
  out.points = mesh->num_points();
  out.indices.reserve(size_t(mesh->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh->face(f)[k].value();
      if (v >= out.points) throw DecodeError("Draco: face " + std::to_string(f.value()) + " refers to a missing point");
      out.indices.push_back(v);
    }
  for (const auto& [name, id] : attributeIds) {
    if (id < 0) throw DecodeError("Draco: attribute " + name + " has a negative id");
    const draco::PointAttribute* a = mesh->GetAttributeByUniqueId(uint32_t(id));
    if (a == nullptr) throw DecodeError("Draco: the mesh has no attribute " + std::to_string(id) + " (" + name + ")");
    const int n = a->num_components();
    if (n < 1 || n > 4) throw DecodeError("Draco: attribute " + name + " has " + std::to_string(n) + " components");
    const auto it = normalized.find(name);
    const double scale = it != normalized.end() && it->second ? normalizedScale(a->data_type()) : 0.0;
    DecodedAttribute& d = out.attributes[name];
    d.components = n;
    d.values.resize(size_t(out.points) * size_t(n));
    for (draco::PointIndex p(0); p < out.points; ++p) {
      float* v = &d.values[size_t(p.value()) * size_t(n)];
      if (!a->ConvertValue<float>(a->mapped_index(p), int8_t(n), v))
        throw DecodeError("Draco: attribute " + name + " cannot be read as numbers");
      for (int k = 0; k < n; ++k) {
        if (scale > 0) v[k] = std::max(float(v[k] / scale), -1.0f);
        if (!std::isfinite(v[k])) throw DecodeError("Draco: attribute " + name + " holds a value that is not finite");
      }
    }
  }
  return out;
}

namespace {

const nlohmann::json* meshoptExtension(const nlohmann::json& object) {
  if (!object.is_object() || !object.contains("extensions") || !object["extensions"].is_object()) return nullptr;
  for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
    if (object["extensions"].contains(name) && object["extensions"][name].is_object()) return &object["extensions"][name];
  return nullptr;
}

const tinygltf::Value* meshoptExtension(const tinygltf::ExtensionMap& extensions) {
  for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
    if (auto it = extensions.find(name); it != extensions.end() && it->second.IsObject()) return &it->second;
  return nullptr;
}

}  // namespace

bool prepareCompressedJson(nlohmann::json& doc) {
  if (!doc.is_object()) return false;
  bool changed = false;
  if (doc.contains("buffers") && doc["buffers"].is_array())
    for (nlohmann::json& buffer : doc["buffers"]) {
      if (meshoptExtension(buffer) == nullptr || buffer.contains("uri")) continue;
      buffer["uri"] = "data:application/octet-stream;base64,AAAAAA==";  // tinygltf refuses an empty one
      buffer["byteLength"] = 4;
      changed = true;
    }
  if (doc.contains("meshes") && doc["meshes"].is_array())
    for (nlohmann::json& mesh : doc["meshes"]) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (nlohmann::json& prim : mesh["primitives"]) {
        if (!prim.is_object() || !prim.contains("indices") || !prim.contains("extensions") || !prim["extensions"].is_object() ||
            !prim["extensions"].contains("KHR_draco_mesh_compression"))
          continue;
        prim.erase("indices");
        changed = true;
      }
    }
  return changed;
}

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
