#include "rtwave/accel/alpha_coverage.h"

#include <cmath>
#include <cstring>

namespace rtwave {

namespace {

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

uint32_t hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return x;
}

float fract(float x) { return x - std::floor(x); }
float mix(float a, float b, float t) { return a * (1.0f - t) + b * t; }

}  // namespace

float alphaThreshold(const Ray& ray, uint32_t instance, uint32_t primitive) {
  uint32_t h = hash(instance * 0x9E3779B9u ^ primitive);
  for (float f : {ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y, ray.direction.z})
    h = hash(h ^ bits(f));
  return float(h >> 8) / 16777216.0f;
}

AlphaCoverage::AlphaCoverage(const Scene& scene) {
  std::vector<int32_t> textureSlot(scene.textures.size(), -1);
  bool any = false;
  for (const Material& m : scene.materials) {
    AlphaMaterial a;
    a.mode = m.alphaMode;
    a.cutoff = m.alphaCutoff;
    a.factor = m.baseColorFactor.w;
    a.transform = m.baseColorTexture.transform;
    if (m.alphaMode != AlphaMode::Opaque && m.baseColorTexture.present() && size_t(m.baseColorTexture.index) < scene.textures.size()) {
      int32_t& slot = textureSlot[size_t(m.baseColorTexture.index)];
      const Texture& tex = scene.textures[size_t(m.baseColorTexture.index)];
      if (slot < 0 && !tex.mips.empty()) {
        slot = int32_t(textures_.size());
        AlphaTexture t{tex.mips[0].width, tex.mips[0].height, {}};
        t.alpha.resize(size_t(t.width) * t.height);
        for (size_t i = 0; i < t.alpha.size(); ++i) t.alpha[i] = tex.mips[0].rgba[i * 4 + 3];
        textures_.push_back(std::move(t));
      }
      a.texture = slot;
    }
    any = any || m.alphaMode != AlphaMode::Opaque;
    materials_.push_back(a);
  }
  meshes_.resize(scene.meshes.size());
  if (!any) return;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& mesh = scene.meshes[i];
    bool tested = false;
    for (uint32_t m : mesh.triangleMaterial) tested = tested || (m < materials_.size() && materials_[m].mode != AlphaMode::Opaque);
    if (!tested) continue;
    AlphaMesh& out = meshes_[i];
    out.indices = mesh.indices;
    out.triangleMaterial = mesh.triangleMaterial;
    out.uvs = mesh.uvs;
    for (const Vec4& c : mesh.colors) out.vertexAlpha.push_back(c.w);
  }
}

// The GPU's rtSampleTexture, alpha channel: bilinear between texel centres, repeating.
float AlphaCoverage::sampleAlpha(int32_t texture, Vec2 uv) const {
  if (texture < 0) return 1.0f;
  const AlphaTexture& t = textures_[size_t(texture)];
  const int w = int(t.width), h = int(t.height);
  const float px = fract(uv.x) * float(w) - 0.5f, py = fract(uv.y) * float(h) - 0.5f;
  const float fx = fract(px), fy = fract(py);
  const int x0 = (int(std::floor(px)) + w) % w, y0 = (int(std::floor(py)) + h) % h;
  const int x1 = (x0 + 1) % w, y1 = (y0 + 1) % h;
  auto at = [&](int x, int y) { return float(t.alpha[size_t(y) * size_t(w) + size_t(x)]) / 255.0f; };
  const float a = mix(at(x0, y0), at(x1, y0), fx);
  const float b = mix(at(x0, y1), at(x1, y1), fx);
  return mix(a, b, fy);
}

std::optional<AlphaCoverage::Coverage> AlphaCoverage::coverage(uint32_t mesh, uint32_t primitive, float b1, float b2,
                                                               const Ray& ray, uint32_t instance) const {
  if (!meshTested(mesh) || materials_.empty()) return std::nullopt;
  const AlphaMesh& m = meshes_[mesh];
  const uint32_t id = primitive < m.triangleMaterial.size() ? m.triangleMaterial[primitive] : 0;
  const AlphaMaterial& mat = materials_[std::min<size_t>(id, materials_.size() - 1)];
  if (mat.mode == AlphaMode::Opaque) return std::nullopt;
  const uint32_t i0 = m.indices[3 * primitive], i1 = m.indices[3 * primitive + 1], i2 = m.indices[3 * primitive + 2];
  const float b0 = 1.0f - b1 - b2;
  Vec2 uv{b1, b2};
  if (!m.uvs.empty())
    uv = {b0 * m.uvs[i0].x + b1 * m.uvs[i1].x + b2 * m.uvs[i2].x, b0 * m.uvs[i0].y + b1 * m.uvs[i1].y + b2 * m.uvs[i2].y};
  float alpha = mat.factor * sampleAlpha(mat.texture, mat.transform.apply(uv));
  if (!m.vertexAlpha.empty()) alpha *= b0 * m.vertexAlpha[i0] + b1 * m.vertexAlpha[i1] + b2 * m.vertexAlpha[i2];
  const bool mask = mat.mode == AlphaMode::Mask;
  return Coverage{alpha, mask ? mat.cutoff : alphaThreshold(ray, instance, primitive), mask};
}

bool AlphaCoverage::accepts(uint32_t mesh, uint32_t primitive, float b1, float b2, const Ray& ray, uint32_t instance) const {
  const std::optional<Coverage> c = coverage(mesh, primitive, b1, b2, ray, instance);
  if (!c) return true;
  return c->mask ? c->alpha >= c->threshold : c->alpha > c->threshold;
}

}  // namespace rtwave
