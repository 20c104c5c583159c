// The scene model: meshes, materials, textures, instances, lights and a camera.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rtwave/animation.h"
#include "rtwave/camera.h"
#include "rtwave/math.h"

namespace rtwave {

// The most instances one scene holds: 2^20. The bounds are the TLAS buffers (112-byte instance records,
// 64-byte nodes) staying under WebGPU's default 128 MiB binding, and its sort's dispatch count. The
// loaders stop at it (a glTF node graph whose nodes share children can place far more).
inline constexpr uint32_t kMaxInstances = 1u << 20;

// Triangles with per-vertex attributes. `normals`, `uvs`, `colors` and `tangents` are empty or one per
// position.
struct Mesh {
  std::string name;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<Vec2> uvs;
  std::vector<Vec4> colors;               // empty or one linear RGBA per position (glTF COLOR_0)
  std::vector<Vec4> tangents;             // empty or one per position: xyz, w = bitangent sign (glTF TANGENT)
  std::vector<uint32_t> indices;          // 3 per triangle, each < positions.size()
  std::vector<uint32_t> triangleMaterial; // one per triangle: an index into Scene::materials
  // KHR_materials_variants: the materials a run of triangles (a glTF primitive) takes in variants
  // other than the file's default (Scene::selectVariant).
  struct VariantMaterials {
    uint32_t firstTriangle = 0, triangleCount = 0;
    uint32_t defaultMaterial = 0;  // the file's, without a variant
    std::vector<std::pair<uint32_t, uint32_t>> variantMaterial;  // (index into Scene::variants, material)
  };
  std::vector<VariantMaterials> variantMaterials;

  [[nodiscard]] size_t triangleCount() const { return indices.size() / 3; }
};

enum class AlphaMode : uint32_t { Opaque = 0, Mask = 1, Blend = 2 };

// KHR_texture_transform: uv' = offset + rotate(rotation) (scale * uv), rotation in radians,
// counter-clockwise in UV space as the extension defines it.
struct TextureTransform {
  Vec2 offset{0, 0};
  float rotation = 0.0f;
  Vec2 scale{1, 1};
  // The transform as the rows of a 2x3 affine matrix {a0, a1, a2, b0, b1, b2}:
  // uv' = (a0 u + a1 v + a2, b0 u + b1 v + b2), evaluated in that order (the GPU does the same).
  [[nodiscard]] std::array<float, 6> matrix() const;
  [[nodiscard]] Vec2 apply(Vec2 uv) const;
};

// A material's texture: an index into Scene::textures (-1: none) and its KHR_texture_transform.
struct TextureRef {
  int32_t index = -1;
  TextureTransform transform;
  [[nodiscard]] bool present() const { return index >= 0; }
};

// The textures of a material in the order of their GPU slots (RT_*_TEXTURE in rt_materials.wgsl).
enum class TextureSlot : uint32_t {
  BaseColor, MetallicRoughness, Emissive, Normal, Specular, SpecularColor, Transmission, Thickness,
  Clearcoat, ClearcoatRoughness, ClearcoatNormal, SheenColor, SheenRoughness, DiffuseTransmission,
  DiffuseTransmissionColor, Iridescence, IridescenceThickness, Anisotropy,
};
inline constexpr size_t kTextureSlotCount = 18;

// glTF 2.0 metallic-roughness with the ratified KHR_materials_* extensions, as glTF's Appendix B and
// the extensions layer them (examples/pathtracer implements it; README "Materials" lists it):
//   dielectric = fresnel_mix(ior, specular, base = mix(mix(diffuse, diffuse transmission), glass, transmission))
//   base material = mix(dielectric, metal, metallic); then sheen over it, then clearcoat over that.
// Each factor multiplies its texture's channel (named beside it). Material{} is a white Lambertian
// (metallic 0, specular 0: MTL "Ks 0 0 0"); gltfDefault() is glTF's default material.
struct Material {
  std::string name;
  Vec4 baseColorFactor{1, 1, 1, 1};  // linear RGBA; times the texture (sRGB RGBA) and the vertex colour
  TextureRef baseColorTexture;
  float metallic = 0.0f;
  float roughness = 1.0f;            // perceptual; GGX alpha = roughness^2
  TextureRef metallicRoughnessTexture;  // G scales roughness, B metallic
  Vec3 emissive{0, 0, 0};            // linear RGB radiance (glTF factor x KHR_materials_emissive_strength)
  TextureRef emissiveTexture;        // sRGB RGB
  TextureRef normalTexture;          // tangent-space normal map (linear), with the mesh's tangents
  float normalScale = 1.0f;          // scales the map's x and y
  bool twoSided = false;             // also emits from the back, when emissive
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;          // AlphaMode::Mask only
  bool unlit = false;                // KHR_materials_unlit: the base colour is the radiance seen

  // KHR_materials_ior and KHR_materials_specular: the dielectric's Fresnel F0 = ((ior-1)/(ior+1))^2
  // x specularColor, F90 = 1, both x specular. specular 0 removes the layer (MTL "Ks 0 0 0").
  float ior = 1.5f;
  float specular = 0.0f;
  TextureRef specularTexture;        // A
  Vec3 specularColor{1, 1, 1};
  TextureRef specularColorTexture;   // sRGB RGB

  // KHR_materials_transmission: the share of the dielectric base that is glass (refracting through
  // the microfacets, tinted by the base colour) rather than diffuse.
  float transmission = 0.0f;
  TextureRef transmissionTexture;    // R
  // KHR_materials_volume: thickness > 0 makes the mesh the boundary of a medium (rays refract into it
  // and are attenuated by Beer-Lambert over the distance they travel); 0 is thin-walled.
  float thickness = 0.0f;
  TextureRef thicknessTexture;       // G (rtwave traces the real thickness; the map only says > 0)
  Vec3 attenuationColor{1, 1, 1};    // the colour white light has after attenuationDistance inside
  float attenuationDistance = 0.0f;  // 0: infinite (no attenuation)
  float dispersion = 0.0f;           // KHR_materials_dispersion: 20 / Abbe number; 0 none

  // KHR_materials_diffuse_transmission: the share of the diffuse lobe that passes to the other side.
  float diffuseTransmission = 0.0f;
  TextureRef diffuseTransmissionTexture;       // A
  Vec3 diffuseTransmissionColor{1, 1, 1};
  TextureRef diffuseTransmissionColorTexture;  // sRGB RGB

  // KHR_materials_clearcoat: a dielectric (ior 1.5) GGX layer over everything, with its own normal.
  float clearcoat = 0.0f;
  TextureRef clearcoatTexture;       // R
  float clearcoatRoughness = 0.0f;
  TextureRef clearcoatRoughnessTexture;  // G
  TextureRef clearcoatNormalTexture;
  float clearcoatNormalScale = 1.0f;

  // KHR_materials_sheen: a Charlie-distribution layer over the base, albedo-scaled.
  Vec3 sheenColor{0, 0, 0};
  TextureRef sheenColorTexture;      // sRGB RGB
  float sheenRoughness = 0.0f;
  TextureRef sheenRoughnessTexture;  // A

  // KHR_materials_iridescence: a thin film (ior, thickness in nm) over the base's specular layers.
  float iridescence = 0.0f;
  TextureRef iridescenceTexture;     // R
  float iridescenceIor = 1.3f;
  float iridescenceThicknessMin = 100.0f, iridescenceThicknessMax = 400.0f;
  TextureRef iridescenceThicknessTexture;  // G: mix(min, max, g); max without the texture

  // KHR_materials_anisotropy: GGX stretched along the direction `rotation` (radians, from the
  // tangent towards the bitangent); strength 0 is isotropic.
  float anisotropyStrength = 0.0f;
  float anisotropyRotation = 0.0f;
  TextureRef anisotropyTexture;      // RG: direction in tangent space, B: strength

  [[nodiscard]] bool emits() const { return emissive.x > 0 || emissive.y > 0 || emissive.z > 0; }
  // The textures by TextureSlot.
  [[nodiscard]] std::array<const TextureRef*, kTextureSlotCount> textureSlots() const;
  // glTF's default material: base colour 1, metallic 1, roughness 1, with the dielectric layer.
  [[nodiscard]] static Material gltfDefault();
};

// An RGBA8 image with its mip chain: mips[0] is the full image, each next level half the size
// (rounded down, at least 1), down to 1x1.
struct Texture {
  struct Level {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4 bytes, rows top to bottom
  };
  std::string name;
  bool srgb = true;  // base colour textures hold sRGB-encoded values
  std::vector<Level> mips;

  // Builds mips[1..] from mips[0] with a 2x2 box filter.
  void generateMips();
};

struct Instance {
  uint32_t mesh = 0;           // index into Scene::meshes
  Mat3x4 objectToWorld;        // must be invertible
  uint32_t customIndex = 0;    // free for the user's shaders (rtInstanceCustomIndex)
  uint32_t mask = 0xFF;        // visibility mask, tested against a ray's mask
};

// Light from a direction at infinity: a disc of the given angular diameter (0: a point).
struct Sun {
  bool enabled = true;
  Vec3 direction{0.3f, 1.0f, 0.2f};  // towards the sun, normalized when used
  Vec3 color{3.0f, 2.9f, 2.7f};      // linear RGB irradiance on a surface facing it
  float angularDiameterDegrees = 0.53f;
};

// An equirectangular (latitude-longitude) RGB float image: pixel (0, 0) is the top-left, +Y up; a
// direction d maps to u = 0.5 + atan2(d.z, d.x) / 2pi, v = acos(d.y) / pi.
struct EnvironmentMap {
  uint32_t width = 0, height = 0;
  std::vector<Vec3> texels;  // linear radiance, rows top to bottom
  [[nodiscard]] bool empty() const { return texels.empty(); }
};

// Radiance arriving from infinitely far in every direction: `map` (when not empty) or the constant
// `color`, times `intensity`. Rays that miss every surface see it.
struct Environment {
  Vec3 color{0.25f, 0.3f, 0.4f};
  EnvironmentMap map;
  float intensity = 1.0f;
  // The mean radiance over all directions (the constant ambient of simpler programs).
  [[nodiscard]] Vec3 mean() const;
};

// A glTF KHR_lights_punctual light, in world space. Its colour x intensity is taken radiometrically:
// radiant intensity (W/sr) for point and spot lights, irradiance (W/m^2) for directional ones.
struct PunctualLight {
  enum class Type : uint32_t { Point = 0, Spot = 1, Directional = 2 };
  Type type = Type::Point;
  Vec3 position{0, 0, 0};
  Vec3 direction{0, 0, -1};  // where it shines (spot, directional); unit
  Vec3 intensity{1, 1, 1};   // colour x intensity
  float range = 0.0f;        // 0: unlimited; else glTF's smooth window to zero at `range`
  float innerConeAngle = 0.0f, outerConeAngle = 0.7853982f;  // spot, radians
};
inline constexpr size_t kMaxPunctualLights = 4096;

struct Scene {
  std::string name;
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Instance> instances;
  Sun sun;
  Environment environment;
  std::vector<PunctualLight> lights;
  Camera camera;                    // the scene's default view
  bool cameraFramesBounds = false;  // `camera` was placed to frame the world bounds (the file has none)
  std::vector<std::string> variants;  // KHR_materials_variants names, in the file's order
  SceneAnimation animation;           // what moves (empty for a static scene); poseScene applies it

  // Gives the triangles the materials of variant `name` (KHR_materials_variants); those the variant
  // does not map get the file's default, as does every triangle for "". Throws rtwave::Error naming
  // the variants there are.
  void selectVariant(const std::string& name);

  // Removes the meshes no instance uses (the indices of instances and deformations follow).
  void dropUnusedMeshes();

  // Triangles in the meshes (each mesh once).
  [[nodiscard]] size_t meshTriangleCount() const;
  // Triangles in the world (each mesh once per instance).
  [[nodiscard]] size_t instancedTriangleCount() const;
  // World bounds of every instance.
  [[nodiscard]] Aabb worldBounds() const;
};

}  // namespace rtwave
