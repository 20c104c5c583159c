#include "rtwave/scene.h"

#include <algorithm>
#include <cmath>

#include "rtwave/error.h"

namespace rtwave {

std::array<float, 6> TextureTransform::matrix() const {
  const float c = std::cos(rotation), s = std::sin(rotation);
  return {c * scale.x, s * scale.y, offset.x, -s * scale.x, c * scale.y, offset.y};
}

Vec2 TextureTransform::apply(Vec2 uv) const {
  const std::array<float, 6> m = matrix();
  return {m[0] * uv.x + m[1] * uv.y + m[2], m[3] * uv.x + m[4] * uv.y + m[5]};
}

std::array<const TextureRef*, kTextureSlotCount> Material::textureSlots() const {
  return {&baseColorTexture, &metallicRoughnessTexture, &emissiveTexture, &normalTexture, &specularTexture,
          &specularColorTexture, &transmissionTexture, &thicknessTexture, &clearcoatTexture,
          &clearcoatRoughnessTexture, &clearcoatNormalTexture, &sheenColorTexture, &sheenRoughnessTexture,
          &diffuseTransmissionTexture, &diffuseTransmissionColorTexture, &iridescenceTexture,
          &iridescenceThicknessTexture, &anisotropyTexture};
}

Material Material::gltfDefault() {
  Material m;
  m.name = "default";
  m.metallic = 1.0f;
  m.roughness = 1.0f;
  m.specular = 1.0f;
  return m;
}

void Scene::selectVariant(const std::string& name) {
  const auto it = std::find(variants.begin(), variants.end(), name);
  if (it == variants.end() && !name.empty()) {
    std::string known;
    for (const std::string& v : variants) known += (known.empty() ? "" : ", ") + ("\"" + v + "\"");
    throw Error("no material variant \"" + name + "\" in " + (this->name.empty() ? "the scene" : "\"" + this->name + "\"") +
                (known.empty() ? ": it has none" : "; it has " + known));
  }
  const uint32_t variant = uint32_t(it - variants.begin());  // variants.size() for ""
  for (Mesh& mesh : meshes)
    for (const Mesh::VariantMaterials& run : mesh.variantMaterials) {
      uint32_t material = run.defaultMaterial;
      for (const auto& [v, m] : run.variantMaterial)
        if (v == variant) material = m;
      std::fill_n(mesh.triangleMaterial.begin() + run.firstTriangle, run.triangleCount, material);
    }
}

Vec3 Environment::mean() const {
  if (map.empty()) return color * intensity;
  // Rows weighted by the solid angle they cover: sin(theta) at their centre.
  double sum[3] = {0, 0, 0}, weight = 0;
  for (uint32_t y = 0; y < map.height; ++y) {
    const double w = std::sin(3.14159265358979 * (y + 0.5) / map.height);
    for (uint32_t x = 0; x < map.width; ++x) {
      const Vec3 t = map.texels[size_t(y) * map.width + x];
      sum[0] += w * t.x;
      sum[1] += w * t.y;
      sum[2] += w * t.z;
    }
    weight += w * map.width;
  }
  if (weight <= 0) return {0, 0, 0};
  return Vec3{float(sum[0] / weight), float(sum[1] / weight), float(sum[2] / weight)} * intensity;
}

void Texture::generateMips() {
  if (mips.empty()) return;
  mips.resize(1);
  while (mips.back().width > 1 || mips.back().height > 1) {
    const Level& src = mips.back();
    Level dst;
    dst.width = std::max(1u, src.width / 2);
    dst.height = std::max(1u, src.height / 2);
    dst.rgba.resize(size_t(dst.width) * dst.height * 4);
    for (uint32_t y = 0; y < dst.height; ++y) {
      for (uint32_t x = 0; x < dst.width; ++x) {
        for (int c = 0; c < 4; ++c) {
          unsigned sum = 0;
          for (uint32_t dy = 0; dy < 2; ++dy)
            for (uint32_t dx = 0; dx < 2; ++dx) {
              const uint32_t sx = std::min(src.width - 1, 2 * x + dx), sy = std::min(src.height - 1, 2 * y + dy);
              sum += src.rgba[(size_t(sy) * src.width + sx) * 4 + c];
            }
          dst.rgba[(size_t(y) * dst.width + x) * 4 + c] = uint8_t((sum + 2) / 4);
        }
      }
    }
    mips.push_back(std::move(dst));
  }
}

size_t Scene::meshTriangleCount() const {
  size_t n = 0;
  for (const Mesh& m : meshes) n += m.triangleCount();
  return n;
}

size_t Scene::instancedTriangleCount() const {
  size_t n = 0;
  for (const Instance& i : instances) n += meshes[i.mesh].triangleCount();
  return n;
}

Aabb Scene::worldBounds() const {
  std::vector<Aabb> meshBounds(meshes.size());
  for (size_t m = 0; m < meshes.size(); ++m)
    for (const Vec3& p : meshes[m].positions) meshBounds[m].grow(p);
  Aabb out;
  for (const Instance& i : instances) out.grow(transformAabb(i.objectToWorld, meshBounds[i.mesh]));
  return out;
}

void Scene::dropUnusedMeshes() {
  std::vector<uint32_t> remap(meshes.size(), kNoNode);
  for (const Instance& inst : instances) remap[inst.mesh] = 0;
  uint32_t kept = 0;
  for (size_t m = 0; m < meshes.size(); ++m)
    if (remap[m] == 0) {
      remap[m] = kept;
      if (kept != m) meshes[kept] = std::move(meshes[m]);
      ++kept;
    }
  meshes.resize(kept);
  for (Instance& inst : instances) inst.mesh = remap[inst.mesh];
  for (MeshDeformation& d : animation.deformations) d.mesh = remap[d.mesh];
}

}  // namespace rtwave
