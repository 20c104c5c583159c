// glTF materials as files write them: the KHR_materials_* extensions with their textures and
// transforms, specular-glossiness converted, variants, the default material, extensionsRequired.
#include <gtest/gtest.h>

#include <stb_image_write.h>
#include <webp/encode.h>

#include <string>
#include <vector>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "support/meshopt_asset.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

Scene loadText(const std::string& gltf, LoadWarnings* warnings = nullptr) {
  return loadGltfFromMemory({reinterpret_cast<const uint8_t*>(gltf.data()), gltf.size()}, "materials.gltf", warnings);
}

// A 2x2 RGBA PNG as a data URI: texel alphas 0, 64, 128, 255.
std::string pngUri() {
  const uint8_t rgba[16] = {10, 20, 30, 0, 40, 50, 60, 64, 70, 80, 90, 128, 100, 110, 120, 255};
  std::vector<uint8_t> png;
  stbi_write_png_to_func([](void* out, void* data, int size) {
    auto* bytes = static_cast<std::vector<uint8_t>*>(out);
    bytes->insert(bytes->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  }, &png, 2, 2, 4, rgba, 8);
  return "data:image/png;base64," + test::base64(png);
}

// One triangle whose primitive uses material 0 of `materials` (or none, materialIndex < 0), with one
// texture (index 0) and `extra` spliced into the root object.
std::string fileWith(const std::string& materials, int materialIndex = 0, const std::string& extra = "",
                     const std::string& primitiveExtensions = "") {
  const std::string material = materialIndex >= 0 ? R"(,"material":)" + std::to_string(materialIndex) : "";
  return R"({"asset":{"version":"2.0"},)" + extra + R"("scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0})" + material + primitiveExtensions + R"(}]}],
"materials":[)" + materials + R"(],"images":[{"uri":")" + pngUri() + R"("}],"textures":[{"source":0}],
"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
"bufferViews":[{"buffer":0,"byteLength":36}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]})";
}

TEST(GltfMaterials, EveryRatifiedExtensionIsRead) {
  LoadWarnings warnings;
  const Scene s = loadText(fileWith(R"({"extensions":{
    "KHR_materials_ior":{"ior":1.7},
    "KHR_materials_specular":{"specularFactor":0.5,"specularColorFactor":[1,0.5,0.25],"specularColorTexture":{"index":0}},
    "KHR_materials_transmission":{"transmissionFactor":0.9,"transmissionTexture":{"index":0}},
    "KHR_materials_volume":{"thicknessFactor":0.2,"attenuationColor":[0.5,0.6,0.7],"attenuationDistance":3},
    "KHR_materials_dispersion":{"dispersion":0.3},
    "KHR_materials_clearcoat":{"clearcoatFactor":0.8,"clearcoatRoughnessFactor":0.1,
      "clearcoatNormalTexture":{"index":0,"scale":0.5,"extensions":{"KHR_texture_transform":{"offset":[0.25,0.5]}}}},
    "KHR_materials_sheen":{"sheenColorFactor":[0.9,0.8,0.7],"sheenRoughnessFactor":0.4,"sheenRoughnessTexture":{"index":0}},
    "KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":0.3,"diffuseTransmissionColorFactor":[1,0.5,0.5]},
    "KHR_materials_iridescence":{"iridescenceFactor":1,"iridescenceIor":1.4,"iridescenceThicknessMaximum":500},
    "KHR_materials_anisotropy":{"anisotropyStrength":0.6,"anisotropyRotation":1.5}}})"),
                           &warnings);
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_FLOAT_EQ(m.ior, 1.7f);
  EXPECT_FLOAT_EQ(m.specular, 0.5f);
  EXPECT_FLOAT_EQ(m.specularColor.z, 0.25f);
  ASSERT_TRUE(m.specularColorTexture.present());
  EXPECT_TRUE(s.textures[size_t(m.specularColorTexture.index)].srgb) << "specular colour is colour";
  EXPECT_FLOAT_EQ(m.transmission, 0.9f);
  ASSERT_TRUE(m.transmissionTexture.present());
  EXPECT_FALSE(s.textures[size_t(m.transmissionTexture.index)].srgb) << "transmission is data";
  EXPECT_FLOAT_EQ(m.thickness, 0.2f);
  EXPECT_FLOAT_EQ(m.attenuationColor.y, 0.6f);
  EXPECT_FLOAT_EQ(m.attenuationDistance, 3.0f);
  EXPECT_FLOAT_EQ(m.dispersion, 0.3f);
  EXPECT_FLOAT_EQ(m.clearcoat, 0.8f);
  EXPECT_FLOAT_EQ(m.clearcoatRoughness, 0.1f);
  ASSERT_TRUE(m.clearcoatNormalTexture.present());
  EXPECT_FLOAT_EQ(m.clearcoatNormalScale, 0.5f);
  EXPECT_FLOAT_EQ(m.clearcoatNormalTexture.transform.offset.y, 0.5f) << "every extension texture has its transform";
  EXPECT_FLOAT_EQ(m.sheenColor.x, 0.9f);
  EXPECT_FLOAT_EQ(m.sheenRoughness, 0.4f);
  EXPECT_TRUE(m.sheenRoughnessTexture.present());
  EXPECT_FLOAT_EQ(m.diffuseTransmission, 0.3f);
  EXPECT_FLOAT_EQ(m.diffuseTransmissionColor.y, 0.5f);
  EXPECT_FLOAT_EQ(m.iridescence, 1.0f);
  EXPECT_FLOAT_EQ(m.iridescenceIor, 1.4f);
  EXPECT_FLOAT_EQ(m.iridescenceThicknessMax, 500.0f);
  EXPECT_FLOAT_EQ(m.anisotropyStrength, 0.6f);
  EXPECT_FLOAT_EQ(m.anisotropyRotation, 1.5f);
  EXPECT_EQ(s.meshes[0].tangents.size(), 3u) << "a clearcoat normal map needs tangents";
}

TEST(GltfMaterials, UnlitIsRead) {
  const Scene s = loadText(fileWith(R"({"extensions":{"KHR_materials_unlit":{}}})"));
  EXPECT_TRUE(s.materials[0].unlit);
}

// KHR_materials_pbrSpecularGlossiness as metallic-roughness: F0 = specular (0.04 x 25 x specular
// through KHR_materials_specular's colour), roughness = 1 - glossiness (a derived texture when the
// glossiness comes from the texture's alpha).
TEST(GltfMaterials, SpecularGlossinessBecomesMetallicRoughness) {
  const Scene plain = loadText(fileWith(R"({"extensions":{"KHR_materials_pbrSpecularGlossiness":{
    "diffuseFactor":[0.5,0.4,0.3,1],"specularFactor":[0.04,0.2,0.4],"glossinessFactor":0.25}}})"));
  const Material& m = plain.materials[0];
  EXPECT_FLOAT_EQ(m.metallic, 0.0f);
  EXPECT_FLOAT_EQ(m.baseColorFactor.y, 0.4f);
  EXPECT_FLOAT_EQ(m.roughness, 0.75f);
  EXPECT_NEAR(m.specularColor.x * 0.04f, 0.04f, 1e-6f);
  EXPECT_NEAR(m.specularColor.z * 0.04f, 0.4f, 1e-6f);
  const Scene textured = loadText(fileWith(R"({"extensions":{"KHR_materials_pbrSpecularGlossiness":{
    "glossinessFactor":0.5,"specularGlossinessTexture":{"index":0}}}})"));
  const Material& t = textured.materials[0];
  ASSERT_TRUE(t.metallicRoughnessTexture.present());
  EXPECT_FLOAT_EQ(t.roughness, 1.0f);
  const Texture& rough = textured.textures[size_t(t.metallicRoughnessTexture.index)];
  EXPECT_FALSE(rough.srgb);
  // Texel 3 has alpha 255: roughness 1 - 0.5 = 0.5 -> 128 in G.
  EXPECT_EQ(rough.mips[0].rgba[3 * 4 + 1], 128);
  EXPECT_EQ(rough.mips[0].rgba[0 * 4 + 1], 255) << "alpha 0: glossiness 0, roughness 1";
}

// Khronos' ClearCoatTest as Debian ships it: every coated material's clearcoat, with its textures
// (the coat's factor, roughness and normal maps), read without a warning about it.
TEST(GltfMaterials, KhronosClearCoatTestIsReadWithItsTextures) {
  LoadWarnings warnings;
  const Scene s = loadGltf(test::kClearCoatTest, &warnings);
  for (const std::string& w : warnings.messages) EXPECT_EQ(w.find("clearcoat"), std::string::npos) << w;
  auto material = [&](const std::string& name) -> const Material& {
    for (const Material& m : s.materials)
      if (m.name == name) return m;
    ADD_FAILURE() << "no material " << name;
    return s.materials[0];
  };
  EXPECT_FLOAT_EQ(material("Simple_Coated").clearcoat, 1.0f);
  EXPECT_FLOAT_EQ(material("Simple_Coated").clearcoatRoughness, 0.03f);
  EXPECT_FLOAT_EQ(material("Simple_Base").clearcoat, 0.0f);
  EXPECT_TRUE(material("Partial_Coated").clearcoatTexture.present());
  EXPECT_TRUE(material("RoughVariations_Coated").clearcoatRoughnessTexture.present());
  EXPECT_TRUE(material("CoatNorm_Coated").clearcoatNormalTexture.present());
  EXPECT_FALSE(material("CoatNorm_Coated").normalTexture.present()) << "the coat's normal map is its own";
  EXPECT_TRUE(material("SharedNorm_Coated").clearcoatNormalTexture.present());
}

// The specular-glossiness BoxTextured: diffuse texture as base colour, specular 0.2 as F0 (a specular
// colour of 5 over ior 1.5's 0.04), glossiness 1 as roughness 0.
TEST(GltfMaterials, KhronosSpecularGlossinessBoxIsConverted) {
  const Scene s = loadGltf(test::kBoxSpecularGlossiness);
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_TRUE(m.baseColorTexture.present());
  EXPECT_FLOAT_EQ(m.metallic, 0.0f);
  EXPECT_NEAR(m.roughness, 0.0f, 1e-6f);
  EXPECT_NEAR(m.specularColor.x * 0.04f, 0.2f, 1e-6f);
}

TEST(GltfMaterials, VariantsSelectTheirMaterials) {
  const std::string gltf = fileWith(R"({"name":"red"},{"name":"blue"})", 0,
                                    R"("extensions":{"KHR_materials_variants":{"variants":[{"name":"plain"},{"name":"ocean"}]}},)",
                                    R"(,"extensions":{"KHR_materials_variants":{"mappings":[{"material":1,"variants":[1]}]}})");
  Scene s = loadText(gltf);
  ASSERT_EQ(s.variants, (std::vector<std::string>{"plain", "ocean"}));
  EXPECT_EQ(s.meshes[0].triangleMaterial[0], 0u) << "the file's default";
  s.selectVariant("plain");
  EXPECT_EQ(s.meshes[0].triangleMaterial[0], 0u) << "unmapped in this variant: unchanged";
  s.selectVariant("ocean");
  EXPECT_EQ(s.meshes[0].triangleMaterial[0], 1u);
  s.selectVariant("plain");
  EXPECT_EQ(s.meshes[0].triangleMaterial[0], 0u) << "a variant that does not map it restores the default";
  s.selectVariant("ocean");
  s.selectVariant("");
  EXPECT_EQ(s.meshes[0].triangleMaterial[0], 0u) << "no variant: the file's default";
  try {
    s.selectVariant("desert");
    ADD_FAILURE() << "an unknown variant was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(R"(no material variant "desert")"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(R"("plain", "ocean")"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadText(fileWith(R"({"name":"red"})", 0,
                                 R"("extensions":{"KHR_materials_variants":{"variants":[{"name":"plain"}]}},)",
                                 R"(,"extensions":{"KHR_materials_variants":{"mappings":[{"material":0,"variants":[3]}]}})")),
               SceneError);
}

TEST(GltfMaterials, PrimitivesWithoutAMaterialGetTheGltfDefault) {
  const Scene s = loadText(fileWith(R"({"name":"unused"})", -1));
  const Material& m = s.materials[s.meshes[0].triangleMaterial[0]];
  EXPECT_EQ(m.name, "default");
  EXPECT_FLOAT_EQ(m.baseColorFactor.x, 1.0f);
  EXPECT_FLOAT_EQ(m.metallic, 1.0f);
  EXPECT_FLOAT_EQ(m.roughness, 1.0f);
  EXPECT_FLOAT_EQ(m.specular, 1.0f);
}

TEST(GltfMaterials, DielectricsKeepTheirSpecularLayerAtRoughnessOne) {
  const Scene s = loadText(fileWith(R"({"pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":1}})"));
  EXPECT_FLOAT_EQ(s.materials[0].specular, 1.0f) << "the withdrawn rule made this a Lambertian";
}

TEST(GltfMaterials, RequiredMaterialExtensionsRtwaveReadsLoad) {
  const Scene s = loadText(fileWith(R"({"extensions":{"KHR_materials_transmission":{"transmissionFactor":1}}})", 0,
                                    R"("extensionsUsed":["KHR_materials_transmission","KHR_materials_volume"],
                                       "extensionsRequired":["KHR_materials_transmission","KHR_materials_volume"],)"));
  EXPECT_FLOAT_EQ(s.materials[0].transmission, 1.0f);
}

// A 4x2 lossless WebP of known texels.
std::vector<uint8_t> webpBytes() {
  uint8_t rgba[4 * 2 * 4];
  for (int i = 0; i < 8; ++i) {
    rgba[i * 4] = uint8_t(30 * i);
    rgba[i * 4 + 1] = uint8_t(255 - 30 * i);
    rgba[i * 4 + 2] = 7;
    rgba[i * 4 + 3] = 255;
  }
  uint8_t* out = nullptr;
  const size_t size = WebPEncodeLosslessRGBA(rgba, 4, 2, 16, &out);
  std::vector<uint8_t> bytes(out, out + size);
  WebPFree(out);
  return bytes;
}

TEST(GltfMaterials, WebpTexturesAreDecoded) {
  const std::vector<uint8_t> webp = webpBytes();
  // Image 0: the WebP, image 1: the PNG fallback; the texture's EXT_texture_webp source is 0.
  std::string gltf = fileWith(R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}})", 0,
                              R"("extensionsUsed":["EXT_texture_webp"],"extensionsRequired":["EXT_texture_webp"],)");
  auto replace = [&](const std::string& from, const std::string& to) { gltf.replace(gltf.find(from), from.size(), to); };
  replace(R"("textures":[{"source":0}])", R"("textures":[{"source":1,"extensions":{"EXT_texture_webp":{"source":0}}}])");
  replace(R"("images":[{"uri":")", R"("images":[{"uri":"data:image/webp;base64,)" + test::base64(webp) + R"("},{"uri":")");
  const Scene s = loadText(gltf);
  ASSERT_EQ(s.textures.size(), 1u);
  const Texture::Level& level = s.textures[0].mips[0];
  ASSERT_EQ(level.width, 4u);
  ASSERT_EQ(level.height, 2u);
  EXPECT_EQ(level.rgba[5 * 4], 150);
  EXPECT_EQ(level.rgba[5 * 4 + 1], 105);
  // Truncated, it is refused by name.
  std::vector<uint8_t> cut(webp.begin(), webp.begin() + long(webp.size() / 2));
  std::string truncated = fileWith(R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}})");
  truncated.replace(truncated.find(R"("images":[{"uri":")"), std::string(R"("images":[{"uri":")").size(),
                    R"("images":[{"uri":"data:image/webp;base64,)" + test::base64(cut) + R"("},{"uri":")");
  try {
    (void)loadText(truncated);
    ADD_FAILURE() << "a truncated WebP loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("WebP"), std::string::npos) << e.what();
  }
}

TEST(GltfMaterials, Ktx2OnlyTexturesAreRefusedByName) {
  std::string gltf = fileWith(R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}})");
  const std::string from = R"("textures":[{"source":0}])";
  gltf.replace(gltf.find(from), from.size(), R"("textures":[{"extensions":{"KHR_texture_basisu":{"source":0}}}])");
  try {
    (void)loadText(gltf);
    ADD_FAILURE() << "a KTX2-only texture loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("KHR_texture_basisu"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rtwave
