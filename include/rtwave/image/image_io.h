// Reading images (textures through stb_image, Radiance HDR environments) and writing them (PNG,
// PFM, OpenEXR).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <cstdint>
#include <vector>

#include "rtwave/image/display.h"  // toRgba8, which writers of display values use
#include "rtwave/scene.h"

namespace rtwave {

class ImageBudget;

// Decodes `file` into an RGBA8 texture with its mip chain, charging `budget` (a scene's images share
// one). Throws SceneError("<file> (<usedBy>): ...") when the file is missing, a directory, truncated,
// over the decode limits or cannot be decoded (with the decoder's reason).
Texture loadTextureFile(const std::filesystem::path& file, const std::string& usedBy, ImageBudget& budget);

// Decodes an equirectangular environment: a Radiance .hdr file (linear RGB). Throws rtwave::Error
// naming the file when it is missing, not an .hdr image, empty, truncated, over 512 MiB decoded
// (checked from its header, before decoding) or not finite.
EnvironmentMap loadEnvironmentMap(const std::filesystem::path& file);

}  // namespace rtwave

namespace rtwave {

// Writes an RGBA8 image (rows top to bottom) as PNG. Throws rtwave::Error naming the file on failure.
void writePng(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba);

// Writes an RGBA8 image (rows top to bottom) as a baseline JPEG of `quality` 1..100 (alpha dropped).
void writeJpeg(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba,
               int quality = 95);

}  // namespace rtwave

namespace rtwave {

// Writes the first `channels` floats (3: RGB, "PF"; 1: grey, "Pf") of each RGBA pixel (rows top to
// bottom) as a little-endian PFM (which stores the bottom row first). Infinities are kept.
void writePfm(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba,
              int channels = 3);

// Writes the first `channels` floats of each RGBA pixel (rows top to bottom) as an OpenEXR file of
// 32-bit float channels (3: R, G, B; 1: Y), ZIP-compressed scanlines, linear (no transfer function).
void writeExr(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba,
              int channels = 3);

}  // namespace rtwave
