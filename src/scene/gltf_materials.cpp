#include "scene/gltf_materials.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rtwave/error.h"

namespace rtwave {

namespace {

// The material extensions and, for each, its textures: (key, sRGB).
struct ExtensionTextures {
  const char* extension;
  std::vector<std::pair<const char*, bool>> textures;
};
const std::vector<ExtensionTextures>& extensionTextures() {
  static const std::vector<ExtensionTextures> table = {
      {"KHR_materials_emissive_strength", {}},
      {"KHR_materials_ior", {}},
      {"KHR_materials_unlit", {}},
      {"KHR_materials_dispersion", {}},
      {"KHR_materials_specular", {{"specularTexture", false}, {"specularColorTexture", true}}},
      {"KHR_materials_transmission", {{"transmissionTexture", false}}},
      {"KHR_materials_volume", {{"thicknessTexture", false}}},
      {"KHR_materials_clearcoat",
       {{"clearcoatTexture", false}, {"clearcoatRoughnessTexture", false}, {"clearcoatNormalTexture", false}}},
      {"KHR_materials_sheen", {{"sheenColorTexture", true}, {"sheenRoughnessTexture", false}}},
      {"KHR_materials_diffuse_transmission",
       {{"diffuseTransmissionTexture", false}, {"diffuseTransmissionColorTexture", true}}},
      {"KHR_materials_iridescence", {{"iridescenceTexture", false}, {"iridescenceThicknessTexture", false}}},
      {"KHR_materials_anisotropy", {{"anisotropyTexture", false}}},
      {"KHR_materials_pbrSpecularGlossiness", {{"diffuseTexture", true}, {"specularGlossinessTexture", true}}},
  };
  return table;
}

const tinygltf::Value* member(const tinygltf::Value& v, const char* key) {
  return v.IsObject() && v.Has(key) ? &v.Get(key) : nullptr;
}

const tinygltf::Value* extension(const tinygltf::ExtensionMap& extensions, const char* name) {
  const auto it = extensions.find(name);
  return it != extensions.end() && it->second.IsObject() ? &it->second : nullptr;
}

// A finite number at `key` in [lo, hi], or `fallback` when absent or not a number.
float number(const tinygltf::Value& v, const char* key, float fallback, float lo = -std::numeric_limits<float>::max(),
             float hi = std::numeric_limits<float>::max()) {
  const tinygltf::Value* x = member(v, key);
  if (x == nullptr || !x->IsNumber()) return fallback;
  const double d = x->GetNumberAsDouble();
  return std::isfinite(d) ? float(std::clamp(d, double(lo), double(hi))) : fallback;
}

Vec3 color(const tinygltf::Value& v, const char* key, Vec3 fallback) {
  const tinygltf::Value* x = member(v, key);
  if (x == nullptr || !x->IsArray() || x->ArrayLen() < 3) return fallback;
  Vec3 c = fallback;
  for (int k = 0; k < 3; ++k) {
    const tinygltf::Value& e = x->Get(k);
    const double d = e.IsNumber() ? e.GetNumberAsDouble() : double(c[k]);
    c[k] = std::isfinite(d) ? float(std::clamp(d, 0.0, 1e30)) : c[k];
  }
  return c;
}

// The index at `key`: -1 when absent, -2 when not a non-negative integer.
int indexAt(const tinygltf::Value& v, const char* key) {
  const tinygltf::Value* index = member(v, key);
  if (index == nullptr) return -1;
  const double d = index->IsNumber() ? index->GetNumberAsDouble() : -1;
  return d >= 0 && d < double(std::numeric_limits<int>::max()) && d == std::floor(d) ? int(d) : -2;
}

// The glTF texture index of a texture-info object (indexAt's values).
int textureIndex(const tinygltf::Value* info) {
  return info == nullptr ? -1 : indexAt(*info, "index");
}

// KHR_texture_transform from its object (identity without one). Only TEXCOORD_0 is read.
TextureTransform textureTransform(const tinygltf::Value* t, int texCoord, std::set<std::string>& ignored) {
  TextureTransform out;
  if (texCoord > 0) ignored.insert("texCoord " + std::to_string(texCoord) + " (only TEXCOORD_0 is read)");
  if (t == nullptr) return out;
  auto pair = [&](const char* key, Vec2 fallback) {
    const tinygltf::Value* p = member(*t, key);
    if (p == nullptr || !p->IsArray() || p->ArrayLen() != 2) return fallback;
    Vec2 r = fallback;
    if (p->Get(0).IsNumber() && std::isfinite(p->Get(0).GetNumberAsDouble())) r.x = float(p->Get(0).GetNumberAsDouble());
    if (p->Get(1).IsNumber() && std::isfinite(p->Get(1).GetNumberAsDouble())) r.y = float(p->Get(1).GetNumberAsDouble());
    return r;
  };
  out.offset = pair("offset", {0, 0});
  out.scale = pair("scale", {1, 1});
  out.rotation = number(*t, "rotation", 0.0f);
  if (number(*t, "texCoord", 0.0f) > 0) ignored.insert("KHR_texture_transform texCoord (only TEXCOORD_0 is read)");
  return out;
}

class MaterialReader {
 public:
  MaterialReader(const tinygltf::Material& m, GltfMaterialContext& c) : m_(m), c_(c) {}

  Material read() {
    Material out;
    out.name = m_.name;
    out.specular = 1.0f;  // every glTF dielectric has its Fresnel layer
    readCore(out);
    for (const auto& [name, value] : m_.extensions)
      if (!isSupportedMaterialExtension(name)) c_.ignored.insert(name);
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_emissive_strength"))
      out.emissive = out.emissive * number(*e, "emissiveStrength", 1.0f, 0.0f);
    if (!isFinite(out.emissive)) fail("has a non-finite emissive factor");
    if (extension(m_.extensions, "KHR_materials_unlit")) out.unlit = true;
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_ior")) {
      out.ior = number(*e, "ior", 1.5f, 1.0f, 10.0f);  // below 1 is outside the physical range
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_specular")) {
      out.specular = number(*e, "specularFactor", 1.0f, 0.0f, 1.0f);
      out.specularTexture = texture(*e, "specularTexture", false);
      out.specularColor = color(*e, "specularColorFactor", {1, 1, 1});
      out.specularColorTexture = texture(*e, "specularColorTexture", true);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_transmission")) {
      out.transmission = number(*e, "transmissionFactor", 0.0f, 0.0f, 1.0f);
      out.transmissionTexture = texture(*e, "transmissionTexture", false);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_volume")) {
      out.thickness = number(*e, "thicknessFactor", 0.0f, 0.0f);
      out.thicknessTexture = texture(*e, "thicknessTexture", false);
      out.attenuationColor = color(*e, "attenuationColor", {1, 1, 1});
      for (int k = 0; k < 3; ++k) out.attenuationColor[k] = std::min(out.attenuationColor[k], 1.0f);
      out.attenuationDistance = number(*e, "attenuationDistance", 0.0f, 0.0f);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_dispersion"))
      out.dispersion = number(*e, "dispersion", 0.0f, 0.0f, 20.0f);
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_diffuse_transmission")) {
      out.diffuseTransmission = number(*e, "diffuseTransmissionFactor", 0.0f, 0.0f, 1.0f);
      out.diffuseTransmissionTexture = texture(*e, "diffuseTransmissionTexture", false);
      out.diffuseTransmissionColor = color(*e, "diffuseTransmissionColorFactor", {1, 1, 1});
      out.diffuseTransmissionColorTexture = texture(*e, "diffuseTransmissionColorTexture", true);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_clearcoat")) {
      out.clearcoat = number(*e, "clearcoatFactor", 0.0f, 0.0f, 1.0f);
      out.clearcoatTexture = texture(*e, "clearcoatTexture", false);
      out.clearcoatRoughness = number(*e, "clearcoatRoughnessFactor", 0.0f, 0.0f, 1.0f);
      out.clearcoatRoughnessTexture = texture(*e, "clearcoatRoughnessTexture", false);
      out.clearcoatNormalTexture = texture(*e, "clearcoatNormalTexture", false);
      if (const tinygltf::Value* n = member(*e, "clearcoatNormalTexture"))
        out.clearcoatNormalScale = number(*n, "scale", 1.0f);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_sheen")) {
      out.sheenColor = color(*e, "sheenColorFactor", {0, 0, 0});
      for (int k = 0; k < 3; ++k) out.sheenColor[k] = std::min(out.sheenColor[k], 1.0f);
      out.sheenColorTexture = texture(*e, "sheenColorTexture", true);
      out.sheenRoughness = number(*e, "sheenRoughnessFactor", 0.0f, 0.0f, 1.0f);
      out.sheenRoughnessTexture = texture(*e, "sheenRoughnessTexture", false);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_iridescence")) {
      out.iridescence = number(*e, "iridescenceFactor", 0.0f, 0.0f, 1.0f);
      out.iridescenceTexture = texture(*e, "iridescenceTexture", false);
      out.iridescenceIor = number(*e, "iridescenceIor", 1.3f, 1.0f, 10.0f);
      out.iridescenceThicknessMin = number(*e, "iridescenceThicknessMinimum", 100.0f, 0.0f, 1e5f);
      out.iridescenceThicknessMax = number(*e, "iridescenceThicknessMaximum", 400.0f, 0.0f, 1e5f);
      out.iridescenceThicknessTexture = texture(*e, "iridescenceThicknessTexture", false);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_anisotropy")) {
      out.anisotropyStrength = number(*e, "anisotropyStrength", 0.0f, 0.0f, 1.0f);
      out.anisotropyRotation = number(*e, "anisotropyRotation", 0.0f);
      out.anisotropyTexture = texture(*e, "anisotropyTexture", false);
    }
    if (const tinygltf::Value* e = extension(m_.extensions, "KHR_materials_pbrSpecularGlossiness")) convertSpecularGlossiness(*e, out);
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw SceneError(c_.file + ": material \"" + m_.name + "\" " + what);
  }

  TextureRef reference(int index, int texCoord, const tinygltf::Value* transform, bool srgb) {
    TextureRef ref;
    if (index == -1) return ref;
    if (index < 0) fail("has a texture index that is not a non-negative integer");
    ref.index = c_.texture(index, srgb, m_.name);
    ref.transform = textureTransform(transform, texCoord, c_.ignored);
    return ref;
  }

  TextureRef core(const tinygltf::TextureInfo& info, bool srgb) {
    return reference(info.index, info.texCoord, extension(info.extensions, "KHR_texture_transform"), srgb);
  }

  // A texture-info object inside an extension.
  TextureRef texture(const tinygltf::Value& ext, const char* key, bool srgb) {
    const tinygltf::Value* info = member(ext, key);
    if (info == nullptr) return {};
    const tinygltf::Value* extensions = member(*info, "extensions");
    return reference(textureIndex(info), int(number(*info, "texCoord", 0.0f, 0.0f, 1e6f)),
                     extensions != nullptr ? member(*extensions, "KHR_texture_transform") : nullptr, srgb);
  }

  void readCore(Material& out) {
    const auto& pbr = m_.pbrMetallicRoughness;
    const auto& f = pbr.baseColorFactor;
    if (f.size() == 4)
      for (int k = 0; k < 4; ++k)
        if (!std::isfinite(f[size_t(k)])) fail("has a non-finite base colour factor");
    if (f.size() == 4) out.baseColorFactor = {float(f[0]), float(f[1]), float(f[2]), float(f[3])};
    out.baseColorTexture = core(pbr.baseColorTexture, true);
    out.metallic = std::isfinite(pbr.metallicFactor) ? std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f) : 1.0f;
    out.roughness = std::isfinite(pbr.roughnessFactor) ? std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f) : 1.0f;
    out.metallicRoughnessTexture = core(pbr.metallicRoughnessTexture, false);
    if (m_.emissiveFactor.size() == 3)
      out.emissive = {float(m_.emissiveFactor[0]), float(m_.emissiveFactor[1]), float(m_.emissiveFactor[2])};
    out.emissiveTexture = core(m_.emissiveTexture, true);
    out.twoSided = m_.doubleSided;
    if (m_.alphaMode == "MASK") out.alphaMode = AlphaMode::Mask;
    else if (m_.alphaMode == "BLEND") out.alphaMode = AlphaMode::Blend;
    out.alphaCutoff = float(m_.alphaCutoff);
    const tinygltf::NormalTextureInfo& normal = m_.normalTexture;
    out.normalTexture = reference(normal.index, normal.texCoord, extension(normal.extensions, "KHR_texture_transform"), false);
    if (out.normalTexture.present()) out.normalScale = std::isfinite(normal.scale) ? float(normal.scale) : 1.0f;
    if (m_.occlusionTexture.index >= 0) c_.ignored.insert("occlusionTexture (a path tracer computes occlusion)");
  }

  // Specular-glossiness as metallic-roughness: metallic 0, base colour = diffuse, and the specular
  // colour as KHR_materials_specular's (F0 = 0.04 x specularColor = specular, F90 = 1); roughness =
  // 1 - glossiness, from the texture's alpha through a derived roughness texture.
  void convertSpecularGlossiness(const tinygltf::Value& e, Material& out) {
    out.metallic = 0.0f;
    out.metallicRoughnessTexture = {};
    out.ior = 1.5f;
    out.specular = 1.0f;
    Vec4 diffuse{1, 1, 1, 1};
    if (const tinygltf::Value* d = member(e, "diffuseFactor"); d != nullptr && d->IsArray() && d->ArrayLen() == 4)
      for (int k = 0; k < 4; ++k)
        if (d->Get(k).IsNumber() && std::isfinite(d->Get(k).GetNumberAsDouble()))
          (&diffuse.x)[k] = float(std::clamp(d->Get(k).GetNumberAsDouble(), 0.0, 1.0));
    out.baseColorFactor = diffuse;
    out.baseColorTexture = texture(e, "diffuseTexture", true);
    out.specularColor = color(e, "specularFactor", {1, 1, 1}) * 25.0f;  // F0 of ior 1.5 is 0.04
    const float glossiness = number(e, "glossinessFactor", 1.0f, 0.0f, 1.0f);
    out.roughness = 1.0f - glossiness;
    const TextureRef sg = texture(e, "specularGlossinessTexture", true);
    if (!sg.present()) return;
    out.specularColorTexture = sg;
    // The roughness texture: G = 1 - glossinessFactor x alpha (alpha is linear even in an sRGB image).
    const Texture& source = c_.scene.textures[size_t(sg.index)];
    Texture rough;
    rough.name = source.name + " (roughness from glossiness)";
    rough.srgb = false;
    Texture::Level level{source.mips[0].width, source.mips[0].height, std::vector<uint8_t>(source.mips[0].rgba.size(), 255)};
    for (size_t i = 0; i + 3 < level.rgba.size(); i += 4)
      level.rgba[i + 1] = uint8_t(std::lround(255.0f - glossiness * float(source.mips[0].rgba[i + 3])));
    rough.mips.push_back(std::move(level));
    rough.generateMips();
    out.roughness = 1.0f;
    out.metallicRoughnessTexture = {int32_t(c_.scene.textures.size()), sg.transform};
    c_.scene.textures.push_back(std::move(rough));
  }

  const tinygltf::Material& m_;
  GltfMaterialContext& c_;
};

}  // namespace

bool isSupportedMaterialExtension(const std::string& name) {
  for (const ExtensionTextures& e : extensionTextures())
    if (name == e.extension) return true;
  return false;
}

std::vector<GltfTextureUse> gltfMaterialTextures(const tinygltf::Material& m) {
  std::vector<GltfTextureUse> uses = {{m.pbrMetallicRoughness.baseColorTexture.index, true},
                                      {m.pbrMetallicRoughness.metallicRoughnessTexture.index, false},
                                      {m.emissiveTexture.index, true},
                                      {m.normalTexture.index, false}};
  for (const ExtensionTextures& e : extensionTextures())
    if (const tinygltf::Value* ext = extension(m.extensions, e.extension))
      for (const auto& [key, srgb] : e.textures) uses.push_back({textureIndex(member(*ext, key)), srgb});
  std::erase_if(uses, [](const GltfTextureUse& u) { return u.texture < 0; });
  return uses;
}

Material readGltfMaterial(const tinygltf::Material& m, GltfMaterialContext& context) {
  return MaterialReader(m, context).read();
}

std::vector<std::string> gltfVariantNames(const tinygltf::Model& model) {
  std::vector<std::string> names;
  const tinygltf::Value* e = extension(model.extensions, "KHR_materials_variants");
  const tinygltf::Value* variants = e != nullptr ? member(*e, "variants") : nullptr;
  if (variants == nullptr || !variants->IsArray()) return names;
  for (size_t i = 0; i < variants->ArrayLen(); ++i) {
    const tinygltf::Value* name = member(variants->Get(int(i)), "name");
    names.push_back(name != nullptr && name->IsString() ? name->Get<std::string>() : "variant " + std::to_string(i));
  }
  return names;
}

std::vector<std::pair<uint32_t, uint32_t>> gltfPrimitiveVariants(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                                                                 const std::string& where) {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  const tinygltf::Value* e = extension(prim.extensions, "KHR_materials_variants");
  const tinygltf::Value* mappings = e != nullptr ? member(*e, "mappings") : nullptr;
  if (mappings == nullptr || !mappings->IsArray()) return out;
  const size_t variantCount = gltfVariantNames(model).size();
  for (size_t i = 0; i < mappings->ArrayLen(); ++i) {
    const tinygltf::Value& mapping = mappings->Get(int(i));
    const int material = indexAt(mapping, "material");
    if (material < 0 || size_t(material) >= model.materials.size())
      throw SceneError(where + ": KHR_materials_variants mapping " + std::to_string(i) + " names no material of the file");
    const tinygltf::Value* variants = member(mapping, "variants");
    if (variants == nullptr || !variants->IsArray()) continue;
    for (size_t k = 0; k < variants->ArrayLen(); ++k) {
      const tinygltf::Value& v = variants->Get(int(k));
      const double variant = v.IsNumber() ? v.GetNumberAsDouble() : -1;
      if (!(variant >= 0 && variant < double(variantCount)) || variant != std::floor(variant))
        throw SceneError(where + ": KHR_materials_variants mapping " + std::to_string(i) + " names a variant the file does not declare (it declares " +
                         std::to_string(variantCount) + ")");
      out.emplace_back(uint32_t(variant), uint32_t(material));
    }
  }
  return out;
}

}  // namespace rtwave
