#include "image/png_chunks.h"

#include <algorithm>
#include <array>

namespace rtwave::png {

namespace {

constexpr std::array<uint8_t, 8> kSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

uint32_t readBigEndian(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

void appendBigEndian(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
}

}  // namespace

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (uint8_t b : bytes) crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::vector<uint8_t> textChunk(const std::string& key, const std::string& text) {
  std::vector<uint8_t> body{'t', 'E', 'X', 't'};
  body.insert(body.end(), key.begin(), key.end());
  body.push_back(0);
  body.insert(body.end(), text.begin(), text.end());
  std::vector<uint8_t> chunk;
  appendBigEndian(chunk, uint32_t(body.size() - 4));
  chunk.insert(chunk.end(), body.begin(), body.end());
  appendBigEndian(chunk, crc32(body));
  return chunk;
}

std::optional<std::vector<Chunk>> readChunks(std::span<const uint8_t> file) {
  if (file.size() < kSignature.size() || !std::equal(kSignature.begin(), kSignature.end(), file.begin())) return std::nullopt;
  std::vector<Chunk> chunks;
  size_t at = kSignature.size();
  while (at + 12 <= file.size()) {
    const uint32_t length = readBigEndian(&file[at]);
    if (length > file.size() - at - 12) return std::nullopt;
    const std::span<const uint8_t> typeAndData = file.subspan(at + 4, size_t(length) + 4);
    if (crc32(typeAndData) != readBigEndian(&file[at + 8 + length])) return std::nullopt;
    chunks.push_back({std::string(typeAndData.begin(), typeAndData.begin() + 4), typeAndData.subspan(4)});
    at += size_t(length) + 12;
    if (chunks.back().type == "IEND") return chunks;
  }
  return std::nullopt;
}

}  // namespace rtwave::png
