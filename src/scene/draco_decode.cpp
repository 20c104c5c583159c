// KHR_draco_mesh_compression: Debian's libdraco decodes the primitive's bytes, under a budget checked
// from the stream's own counts before libdraco allocates for them.
#include <draco/compression/decode.h>
#include <draco/compression/mesh/mesh_edgebreaker_decoder.h>
#include <draco/compression/mesh/mesh_sequential_decoder.h>
#include <draco/compression/point_cloud/point_cloud_decoder.h>
#include <draco/core/varint_decoding.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <type_traits>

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

// What libdraco holds per face and per point while it decodes connectivity (corner tables, vertex
// maps), rounded up, and per attribute value (the portable copy and the final one).
constexpr uint64_t kDracoBytesPerFace = 64, kDracoBytesPerPoint = 32, kDracoCopiesPerAttribute = 2;

// libdraco's mesh decoders with the budget checked at the two places where a few bytes of stream
// can ask for gigabytes: the face and point counts of the connectivity, and the attributes (how many,
// how wide) once the point count is known. Either check fails the decode before the allocation.
template <typename Base>
class BudgetedDecoder : public Base {
 public:
  BudgetedDecoder(uint64_t& budget, std::string& refusal) : budget_(budget), refusal_(refusal) {}

 protected:
  bool DecodeConnectivity() override {
    // The counts open the connectivity (draco 1.5: varints from bitstream 2.2, 32-bit words before;
    // edgebreaker streams before 2.2 put a count of new vertices first). Only 2.2, what this libdraco
    // writes, is tested; a peek that fails refuses the stream, it never reads past it.
    draco::DecoderBuffer peek = *this->buffer();
    const uint16_t version = this->bitstream_version();
    auto read = [&](uint32_t& v) {
      return version < DRACO_BITSTREAM_VERSION(2, 2) ? peek.Decode(&v) : draco::DecodeVarint(&v, &peek);
    };
    uint32_t faces = 0, points = 0;
    if constexpr (std::is_same_v<Base, draco::MeshEdgebreakerDecoder>) {
      uint32_t newVertices = 0;
      if (version < DRACO_BITSTREAM_VERSION(2, 2) && !peek.Decode(&newVertices)) return false;
      const bool ok = version < DRACO_BITSTREAM_VERSION(2, 0) ? peek.Decode(&points) && peek.Decode(&faces)
                                                               : draco::DecodeVarint(&points, &peek) && draco::DecodeVarint(&faces, &peek);
      if (!ok) return false;
    } else {
      if (!read(faces) || !read(points)) return false;
    }
    if (!charge(uint64_t(faces) * kDracoBytesPerFace + uint64_t(points) * kDracoBytesPerPoint,
                std::to_string(faces) + " faces and " + std::to_string(points) + " points"))
      return false;
    return Base::DecodeConnectivity();
  }

  bool DecodeAllAttributes() override {
    const draco::PointCloud& cloud = *this->point_cloud();
    uint64_t bytes = 0;
    for (int32_t i = 0; i < cloud.num_attributes(); ++i) {
      const draco::PointAttribute& a = *cloud.attribute(i);
      const uint64_t valueBytes = std::max<uint64_t>(draco::DataTypeLength(a.data_type()), 4);
      bytes += uint64_t(cloud.num_points()) * uint64_t(a.num_components()) * valueBytes * kDracoCopiesPerAttribute;
    }
    if (!charge(bytes, std::to_string(cloud.num_attributes()) + " attributes of " + std::to_string(cloud.num_points()) + " points"))
      return false;
    return Base::DecodeAllAttributes();
  }

 private:
  bool charge(uint64_t bytes, const std::string& what) {
    if (bytes <= budget_) {
      budget_ -= bytes;
      return true;
    }
    refusal_ = "the stream declares " + what + ", about " + std::to_string((bytes + (uint64_t{1} << 20) - 1) >> 20) +
               " MiB to decode, over what is left of rtwave's limit of " + std::to_string(kMaxDracoDecodeBytes >> 20) +
               " MiB for a file's Draco data (" + std::to_string(budget_ >> 20) + " MiB)";
    return false;
  }

  uint64_t& budget_;
  std::string& refusal_;
};

}  // namespace

DecodedMesh decodeDracoMesh(std::span<const uint8_t> bytes, const std::map<std::string, int>& attributeIds,
                            const std::map<std::string, bool>& normalized, uint64_t& budget) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::DracoHeader header;
  if (const draco::Status status = draco::PointCloudDecoder::DecodeHeader(&buffer, &header); !status.ok())
    throw DecodeError("Draco: " + status.error_msg_string());
  if (header.encoder_type != draco::TRIANGULAR_MESH) throw DecodeError("Draco: the stream holds a point cloud, not a mesh");
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());  // Decode() reads the header again
  std::string refusal;
  std::unique_ptr<draco::MeshDecoder> decoder;
  if (header.encoder_method == draco::MESH_EDGEBREAKER_ENCODING)
    decoder = std::make_unique<BudgetedDecoder<draco::MeshEdgebreakerDecoder>>(budget, refusal);
  else if (header.encoder_method == draco::MESH_SEQUENTIAL_ENCODING)
    decoder = std::make_unique<BudgetedDecoder<draco::MeshSequentialDecoder>>(budget, refusal);
  else
    throw DecodeError("Draco: unknown mesh encoding " + std::to_string(int(header.encoder_method)));
  auto decodedMesh = std::make_unique<draco::Mesh>();
  const draco::DecoderOptions options;
  if (const draco::Status status = decoder->Decode(options, &buffer, decodedMesh.get()); !status.ok())
    throw DecodeError("Draco: " + (refusal.empty() ? status.error_msg_string() : refusal));
  const std::unique_ptr<draco::Mesh>& mesh = decodedMesh;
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
    // The glTF accessor says what the integers mean (the extension's rule), not the Draco attribute's
    // own flag: read them unnormalized, then apply the accessor's normalization once.
    if (draco::PointAttribute* own = mesh->attribute(mesh->GetAttributeIdByUniqueId(uint32_t(id)))) own->set_normalized(false);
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
