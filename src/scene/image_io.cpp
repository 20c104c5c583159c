#include "scene/image_io.h"

#include <stb_image.h>

#include <cstring>

#include "rtwave/error.h"

namespace rtwave {

Texture loadTextureFile(const std::filesystem::path& file, const std::string& usedBy) {
  int w = 0, h = 0, channels = 0;
  stbi_uc* pixels = stbi_load(file.string().c_str(), &w, &h, &channels, 4);
  if (pixels == nullptr)
    throw SceneError(file.string() + " (" + usedBy + "): unreadable image: " + stbi_failure_reason());
  Texture tex;
  tex.name = file.filename().string();
  Texture::Level level;
  level.width = uint32_t(w);
  level.height = uint32_t(h);
  level.rgba.resize(size_t(w) * size_t(h) * 4);
  std::memcpy(level.rgba.data(), pixels, level.rgba.size());
  stbi_image_free(pixels);
  tex.mips.push_back(std::move(level));
  tex.generateMips();
  return tex;
}

}  // namespace rtwave
