#include "image/webp_decode.h"

#include <webp/decode.h>

namespace rtwave {

bool webpSize(std::span<const uint8_t> bytes, int& width, int& height, const std::string&) {
  return WebPGetInfo(bytes.data(), bytes.size(), &width, &height) != 0 && width > 0 && height > 0;
}

std::vector<uint8_t> decodeWebp(std::span<const uint8_t> bytes, int width, int height) {
  std::vector<uint8_t> rgba(size_t(width) * size_t(height) * 4);
  const int stride = width * 4;
  if (WebPDecodeRGBAInto(bytes.data(), bytes.size(), rgba.data(), rgba.size(), stride) == nullptr) return {};
  return rgba;
}

}  // namespace rtwave
