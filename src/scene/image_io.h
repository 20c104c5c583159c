// Reading texture images (PNG, JPEG, ... through stb_image) and writing PNG.
#pragma once

#include <filesystem>
#include <string>

#include <cstdint>
#include <vector>

#include "rtwave/scene.h"

namespace rtwave {

// Decodes `file` into an RGBA8 texture with its mip chain. Throws SceneError("<file> (<usedBy>): ...")
// when the file is missing or cannot be decoded.
Texture loadTextureFile(const std::filesystem::path& file, const std::string& usedBy);

}  // namespace rtwave

namespace rtwave {

// Writes an RGBA8 image (rows top to bottom) as PNG. Throws rtwave::Error naming the file on failure.
void writePng(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba);

// Linear float RGBA (as Renderer::readImage returns) to RGBA8: clamped to [0, 1], no tone mapping or
// gamma (the program's resolve stage does those).
std::vector<uint8_t> toRgba8(const std::vector<float>& rgba);

}  // namespace rtwave

namespace rtwave {

// Writes RGB floats (from RGBA, rows top to bottom) as a little-endian PFM (which stores the bottom
// row first). Infinities are kept.
void writePfm(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba);

}  // namespace rtwave
