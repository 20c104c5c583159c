// Decoding images from bytes a hostile file controls (stb_image): every size is checked from the
// image's header before anything is decoded, a file's images share one budget of decoded bytes, and an
// image whose decoder would read past the end of its bytes (truncated) is an error, never padded.
// Portable: the browser build decodes with the same code and the same limits.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtwave/error.h"
#include "rtwave/scene.h"

namespace rtwave {

// Why bytes could not be decoded: "<context>: <reason>", whole where it is thrown (the browser build
// cannot catch an exception to add the file's name on its way out).
class ImageDecodeError : public SceneError {
 public:
  ImageDecodeError(const std::string& context, const std::string& reason) : SceneError(context + ": " + reason) {}
};

// The most bytes one image may decode to: 8192 x 8192 RGBA8 (or a 16384 x 4096 HDR). An image of more
// is refused before it is decoded: a 44 kB 1-bit PNG can declare 16384 x 16384.
inline constexpr uint64_t kMaxDecodedImageBytes = uint64_t{256} << 20;
// The most bytes all of one scene's images may decode to together.
inline constexpr uint64_t kMaxDecodedSceneImageBytes = uint64_t{2} << 30;
// The most bytes an environment map may decode to (RGB floats): 8192 x 4096 fits, 16384 x 8192 does not.
inline constexpr uint64_t kMaxDecodedEnvironmentBytes = uint64_t{512} << 20;

// What the images of one scene may still decode to; charge() before each decode.
class ImageBudget {
 public:
  explicit ImageBudget(uint64_t bytes = kMaxDecodedSceneImageBytes) : left_(bytes) {}
  // Takes `bytes` from the budget; throws ImageDecodeError(context, ...) saying what is left when they
  // do not fit.
  void charge(uint64_t bytes, const std::string& context);

 private:
  uint64_t left_;
};

struct DecodedImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, rows top to bottom; 16-bit channels keep their high byte
};

struct DecodedHdrImage {
  uint32_t width = 0, height = 0;
  std::vector<float> rgb;  // width * height * 3, linear, rows top to bottom
};

// Decodes a PNG, JPEG, BMP, TGA, GIF (first frame) or WebP (EXT_texture_webp; the native build) image
// to RGBA8; PSD, PIC, PNM and HDR are refused. Throws ImageDecodeError with stb's own reason, the image's size when it is over
// kMaxDecodedImageBytes or `budget`, or "truncated" when its bytes end before its pixels do.
// `context` starts every message ("scene.gltf: image 3 (\"wood.png\")").
DecodedImage decodeImage(std::span<const uint8_t> bytes, ImageBudget& budget, const std::string& context);

// What decodeImage would take for `bytes` (width x height x 4), from the image's header alone, with
// the same refusals for what it cannot or will not decode (format, size over kMaxDecodedImageBytes).
uint64_t declaredImageBytes(std::span<const uint8_t> bytes, const std::string& context);

// Decodes a Radiance HDR image to linear RGB floats, under kMaxDecodedEnvironmentBytes. Throws
// ImageDecodeError as decodeImage does, and when the image holds no texels.
DecodedHdrImage decodeHdrImage(std::span<const uint8_t> bytes, const std::string& context);

// An equirectangular environment from a Radiance HDR file's bytes: decodeHdrImage's checks, and
// texels that are finite and not negative. Messages start "<context>: ".
EnvironmentMap decodeEnvironmentMap(std::span<const uint8_t> bytes, const std::string& context);

// Whether `bytes` start like a WebP file (RIFF....WEBP).
bool isWebp(std::span<const uint8_t> bytes);

// Whether `bytes` start like a Radiance HDR file.
bool looksLikeHdr(std::span<const uint8_t> bytes);

}  // namespace rtwave
