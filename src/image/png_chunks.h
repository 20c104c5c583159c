// PNG's chunk structure (ISO/IEC 15948 §5): what writePng adds to stb's output (tEXt chunks) and what
// readImageFileInfo checks (every chunk's CRC, up to IEND).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace rtwave::png {

struct Chunk {
  std::string type;
  std::span<const uint8_t> data;
};

// The CRC-32 PNG puts after each chunk's type and data.
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc = 0);

// A tEXt chunk (length, type, key NUL text, CRC) for `key` and `text`.
std::vector<uint8_t> textChunk(const std::string& key, const std::string& text);

// The chunks of a PNG file, stopping at IEND; nullopt when the signature is wrong, a chunk runs past
// the end or its CRC does not match, or IEND is missing.
std::optional<std::vector<Chunk>> readChunks(std::span<const uint8_t> file);

}  // namespace rtwave::png
