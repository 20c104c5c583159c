// EXT_texture_webp: WebP images (Debian's libwebp) in the native build; the browser build refuses
// them by name (web/src/codecs_unavailable.cpp), where the native one decodes them. image_decode.cpp
// checks their size against its limits first.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rtwave {

// The image's size from its header; false when the header is not a valid WebP one. Throws
// ImageDecodeError(context, ...) where WebP is not decoded (the browser build).
bool webpSize(std::span<const uint8_t> bytes, int& width, int& height, const std::string& context);

// RGBA8, rows top to bottom; empty when libwebp refuses the bytes (damaged or truncated).
[[nodiscard]] std::vector<uint8_t> decodeWebp(std::span<const uint8_t> bytes, int width, int height);

}  // namespace rtwave
