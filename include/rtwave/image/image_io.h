// Reading images (textures through stb_image, Radiance HDR environments) and writing them (PNG,
// PFM, OpenEXR).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include <cstdint>
#include <vector>

#include "rtwave/image/display.h"  // toRgba8, which writers of display values use
#include "rtwave/scene.h"
#include "rtwave/trace/pixel_sums.h"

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

// Text fields an output file carries (PNG tEXt chunks, OpenEXR string attributes): what made it, so
// that a re-run can tell a finished frame of the same job from anything else (SPEC §12).
using ImageTags = std::vector<std::pair<std::string, std::string>>;

// Writes an RGBA8 image (rows top to bottom) as PNG, with `tags` as tEXt chunks (keys of 1-79
// Latin-1 characters). Throws rtwave::Error naming the file on failure.
void writePng(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba,
              const ImageTags& tags = {});

// Writes an RGBA8 image (rows top to bottom) as a baseline JPEG of `quality` 1..100 (alpha dropped).
void writeJpeg(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba,
               int quality = 95);

// Writes the first `channels` floats (3: RGB, "PF"; 1: grey, "Pf") of each RGBA pixel (rows top to
// bottom) as a little-endian PFM (which stores the bottom row first). Infinities are kept.
void writePfm(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba,
              int channels = 3);

// Writes the first `channels` floats of each RGBA pixel (rows top to bottom) as an OpenEXR file of
// 32-bit float channels (3: R, G, B; 1: Y), ZIP-compressed scanlines, linear (no transfer function),
// with `tags` as string attributes.
void writeExr(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba,
              int channels = 3, const ImageTags& tags = {});

// A part of an image rendered in pieces, as an OpenEXR file: R, G, B (float) hold the part's own
// mean radiance, for viewers; sum.R.0 .. sum.B.2 (32-bit unsigned) the exact 96-bit sums, least
// significant word first; the attributes rtwave.firstSample and rtwave.samples the sample range, and
// `tags` the rest.
void writeSumsExr(const std::filesystem::path& file, const PixelSums& sums, const ImageTags& tags);
// Reads a file writeSumsExr wrote, with its tags. Throws rtwave::Error naming the file and what is
// wrong (not an OpenEXR file, truncated, no sums channels, no sample range).
PixelSums readSumsExr(const std::filesystem::path& file, ImageTags* tags);

// What an image file's header and structure say, without decoding its pixels: its size, its tags,
// and whether it is whole (a PNG's chunks all present with good CRCs up to IEND, an OpenEXR file's
// every scanline, a PFM's or JPEG's bytes to its end). nullopt when it is missing or not one of the
// four formats.
struct ImageFileInfo {
  uint32_t width = 0, height = 0;
  ImageTags tags;
  bool complete = false;
};
std::optional<ImageFileInfo> readImageFileInfo(const std::filesystem::path& file);

}  // namespace rtwave
