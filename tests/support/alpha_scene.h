// A scene of alpha-tested cards for the alpha tests: MASK cards cut by a texture, BLEND cards of
// alpha 0.4, MASK cards whose vertex colours fade them out, around an opaque box.
#pragma once

#include <cmath>

#include "rtwave/scene.h"
#include "scene/mesh_builder.h"

namespace rtwave::test {

inline Scene alphaCardsScene() {
  Scene scene;
  scene.name = "alpha cards";
  // A leaf-like cut-out: opaque inside wobbly discs, transparent between them.
  Texture leaf;
  leaf.name = "leaf";
  Texture::Level level{64, 64, std::vector<uint8_t>(64 * 64 * 4)};
  for (uint32_t y = 0; y < 64; ++y)
    for (uint32_t x = 0; x < 64; ++x) {
      const float u = (float(x) + 0.5f) / 32.0f - 1.0f, v = (float(y) + 0.5f) / 32.0f - 1.0f;
      const float r = std::sqrt(u * u + v * v) + 0.15f * std::sin(7.0f * std::atan2(v, u));
      uint8_t* p = &level.rgba[(size_t(y) * 64 + x) * 4];
      p[0] = 60;
      p[1] = 140;
      p[2] = 40;
      p[3] = uint8_t(std::clamp((0.8f - r) * 6.0f, 0.0f, 1.0f) * 255.0f);
    }
  leaf.mips.push_back(std::move(level));
  leaf.generateMips();
  scene.textures.push_back(std::move(leaf));

  Material mask;
  mask.name = "leaf mask";
  mask.baseColorTexture.index = 0;
  mask.alphaMode = AlphaMode::Mask;
  mask.alphaCutoff = 0.5f;
  mask.twoSided = true;
  Material blend;
  blend.name = "glass blend";
  blend.baseColorFactor = {0.8f, 0.9f, 1.0f, 0.4f};
  blend.alphaMode = AlphaMode::Blend;
  Material fade = mask;
  fade.name = "fading mask";
  fade.baseColorTexture.index = -1;
  Material stone;
  stone.name = "stone";
  scene.materials = {mask, blend, fade, stone};

  for (uint32_t material : {0u, 1u, 2u}) {
    MeshBuilder b("card");
    b.quad({-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}, material, {2, 2});
    Mesh m = b.take();
    if (material == 2) {
      for (const Vec3& p : m.positions) m.colors.push_back({1, 1, 1, p.x + 0.5f});  // alpha 0 at -x, 1 at +x
    }
    scene.meshes.push_back(std::move(m));
  }
  MeshBuilder box("box");
  box.box({{-1, -1, -1}, {1, 1, 1}}, 3);
  scene.meshes.push_back(box.take());

  uint32_t custom = 0;
  for (int i = 0; i < 60; ++i) {
    const uint32_t mesh = i < 40 ? 0 : i < 50 ? 1 : 2;
    const float a = float(i) * 2.39996f, y = float(i % 7) - 3.0f;
    const Vec3 at{4.0f * std::cos(a), y, 4.0f * std::sin(a)};
    const Mat3x4 xf = Mat3x4::translation(at) * Mat3x4::rotation(normalize(Vec3{0.3f, 1.0f, 0.1f * float(i % 5)}), a) *
                      Mat3x4::scale({2.0f, 2.0f, 1.0f});
    scene.instances.push_back({mesh, xf, custom++, 0xFF});
  }
  scene.instances.push_back({3, Mat3x4::identity(), custom++, 0xFF});
  scene.camera = {{0, 0, 9}, {0, 0, 0}, {0, 1, 0}, 60.0f};
  return scene;
}

}  // namespace rtwave::test
