// The scene model: meshes, materials, textures, instances, lights and a camera.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rtwave/camera.h"
#include "rtwave/math.h"

namespace rtwave {

// The most instances one scene holds: 2^20. The bounds are the TLAS buffers (112-byte instance records,
// 64-byte nodes) staying under WebGPU's default 128 MiB binding, and its sort's dispatch count. The
// loaders stop at it (a glTF node graph whose nodes share children can place far more).
inline constexpr uint32_t kMaxInstances = 1u << 20;

// Triangles with per-vertex attributes. `normals` and `uvs` are empty or one per position.
struct Mesh {
  std::string name;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<Vec2> uvs;
  std::vector<uint32_t> indices;          // 3 per triangle, each < positions.size()
  std::vector<uint32_t> triangleMaterial; // one per triangle: an index into Scene::materials

  [[nodiscard]] size_t triangleCount() const { return indices.size() / 3; }
};

enum class AlphaMode : uint32_t { Opaque = 0, Mask = 1, Blend = 2 };

struct Material {
  std::string name;
  Vec4 baseColorFactor{1, 1, 1, 1};  // linear RGBA
  int32_t baseColorTexture = -1;     // index into Scene::textures, -1: none
  Vec3 emissive{0, 0, 0};            // linear RGB radiance
  bool twoSided = false;
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;          // AlphaMode::Mask only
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

// Light from a direction at infinity.
struct Sun {
  Vec3 direction{0.3f, 1.0f, 0.2f};  // towards the sun, normalized when used
  Vec3 color{3.0f, 2.9f, 2.7f};      // linear RGB irradiance
};

struct Scene {
  std::string name;
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Instance> instances;
  Sun sun;
  Vec3 ambient{0.25f, 0.3f, 0.4f};  // sky / ambient radiance for rays that miss
  Camera camera;                    // the scene's default view

  // Triangles in the meshes (each mesh once).
  [[nodiscard]] size_t meshTriangleCount() const;
  // Triangles in the world (each mesh once per instance).
  [[nodiscard]] size_t instancedTriangleCount() const;
  // World bounds of every instance.
  [[nodiscard]] Aabb worldBounds() const;
};

}  // namespace rtwave
