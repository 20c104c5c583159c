// KHR_draco_mesh_compression: Debian's libdraco decodes the primitive's bytes.
#include <draco/compression/decode.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene/checked_size.h"
#include "scene/gltf_compression.h"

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

}  // namespace rtwave
