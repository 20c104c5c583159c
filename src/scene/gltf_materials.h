// glTF materials: the core metallic-roughness model and the KHR_materials_* extensions rtwave reads,
// into include/rtwave/scene.h's Material, with each texture's KHR_texture_transform.
// KHR_materials_pbrSpecularGlossiness is converted (exactly) to metallic 0 with KHR_materials_specular.
#pragma once

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "rtwave/scene.h"

namespace tinygltf {
class Model;
struct Material;
struct Primitive;
}  // namespace tinygltf

namespace rtwave {

// Whether rtwave reads the material (or texture) extension `name`.
[[nodiscard]] bool isSupportedMaterialExtension(const std::string& name);

// A texture a material uses: the glTF texture index and whether it holds colour (decoded from sRGB).
struct GltfTextureUse {
  int texture;
  bool srgb;
};
// Every texture `m` uses, core and extensions, for the image budget's prepass.
[[nodiscard]] std::vector<GltfTextureUse> gltfMaterialTextures(const tinygltf::Material& m);

struct GltfMaterialContext {
  const std::string& file;
  Scene& scene;  // textures are added to it
  // The Scene texture for glTF texture `index` decoded as sRGB or linear (SceneError when invalid).
  std::function<int32_t(int index, bool srgb, const std::string& material)> texture;
  std::set<std::string>& ignored;  // features read but not applied, named once by the caller
};

[[nodiscard]] Material readGltfMaterial(const tinygltf::Material& m, GltfMaterialContext& context);

// KHR_materials_variants: the variant names at the file's root, and a primitive's mappings as
// (variant, material) pairs (SceneError naming `where` when they point past the file's lists).
[[nodiscard]] std::vector<std::string> gltfVariantNames(const tinygltf::Model& model);
[[nodiscard]] std::vector<std::pair<uint32_t, uint32_t>> gltfPrimitiveVariants(const tinygltf::Model& model,
                                                                             const tinygltf::Primitive& prim,
                                                                             const std::string& where);

}  // namespace rtwave
