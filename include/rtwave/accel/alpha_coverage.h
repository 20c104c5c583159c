// Alpha-tested geometry (glTF MASK and BLEND) as the traversal sees it, on the CPU: the data and the
// rule TRACE applies on the GPU (rtAlphaAccepts in src/trace/rt_materials.wgsl), expression for
// expression, so that the CPU reference finds the same hits.
//
// A candidate hit on a triangle whose material is not opaque is accepted when its coverage
//   alpha = baseColorFactor.a x base-colour texture alpha (bilinear, mip 0, repeat, at the transformed
//           UV) x vertex colour alpha
// reaches the material's alphaCutoff (MASK), or exceeds a hash of the ray and the triangle in [0, 1)
// (BLEND: stochastic transparency, the same for the same ray every time). Instances of meshes with
// such triangles carry kInstanceAlphaTested in their record's mask word, so opaque ones pay nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "rtwave/camera.h"
#include "rtwave/scene.h"

namespace rtwave {

// Bit of InstanceRecord::mask above the 8-bit visibility mask.
inline constexpr uint32_t kInstanceAlphaTested = 1u << 8;

class AlphaCoverage {
 public:
  AlphaCoverage() = default;
  explicit AlphaCoverage(const Scene& scene);

  [[nodiscard]] bool meshTested(uint32_t mesh) const { return mesh < meshes_.size() && !meshes_[mesh].indices.empty(); }
  // Whether the hit (b1, b2) on `primitive` of `mesh` counts, for `ray` (world space) and `instance`.
  [[nodiscard]] bool accepts(uint32_t mesh, uint32_t primitive, float b1, float b2, const Ray& ray, uint32_t instance) const;
  // The coverage at the hit and the value it is compared with (the cutoff, or BLEND's threshold);
  // nullopt for an opaque triangle.
  struct Coverage {
    float alpha, threshold;
    bool mask;  // MASK: accepted when alpha >= threshold; BLEND: when alpha > threshold
  };
  [[nodiscard]] std::optional<Coverage> coverage(uint32_t mesh, uint32_t primitive, float b1, float b2, const Ray& ray,
                                                 uint32_t instance) const;

 private:
  struct AlphaMesh {  // empty for meshes with opaque materials only
    std::vector<uint32_t> indices, triangleMaterial;
    std::vector<Vec2> uvs;
    std::vector<float> vertexAlpha;  // empty without vertex colours
  };
  struct AlphaMaterial {
    AlphaMode mode = AlphaMode::Opaque;
    float cutoff = 0.5f, factor = 1.0f;
    int32_t texture = -1;  // into textures_
    TextureTransform transform;
  };
  struct AlphaTexture {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> alpha;  // mip 0's alpha channel
  };
  [[nodiscard]] float sampleAlpha(int32_t texture, Vec2 uv) const;

  std::vector<AlphaMesh> meshes_;
  std::vector<AlphaMaterial> materials_;
  std::vector<AlphaTexture> textures_;
};

// BLEND's threshold: a hash of the ray's world-space origin and direction bits, the instance and the
// triangle, in [0, 1) (the same on the GPU: rtAlphaThreshold).
[[nodiscard]] float alphaThreshold(const Ray& ray, uint32_t instance, uint32_t primitive);

}  // namespace rtwave
