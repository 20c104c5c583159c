#include "image/image_decode.h"
#include "image/webp_decode.h"

#include <stb_image.h>

#include <cstdio>
#include <cstring>
#include <functional>
#include <string_view>

namespace rtwave {

namespace {

std::string sizeText(uint64_t bytes) {
  if (bytes >= (uint64_t{1} << 30)) return std::to_string((bytes + (uint64_t{1} << 29)) >> 30) + " GiB";
  if (bytes >= (uint64_t{1} << 20)) return std::to_string((bytes + (uint64_t{1} << 19)) >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

std::string stbReason() {
  const char* reason = stbi_failure_reason();
  return reason != nullptr && *reason != '\0' ? reason : "not a readable image";
}

bool isPng(std::span<const uint8_t> bytes) {
  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kSignature, 8) == 0;
}

// The image's size from its header, checked against `maxBytes` for `bytesPerTexel` before any decode.
void checkDeclaredSize(std::span<const uint8_t> bytes, uint64_t bytesPerTexel, uint64_t maxBytes, int& width, int& height,
                       const std::string& context) {
  if (bytes.empty()) throw ImageDecodeError(context, "the image is empty (0 bytes)");
  if (bytes.size() > uint64_t(INT32_MAX)) throw ImageDecodeError(context, "the image is over 2 GiB of encoded bytes");
  int components = 0;
  if (stbi_info_from_memory(bytes.data(), int(bytes.size()), &width, &height, &components) == 0)
    throw ImageDecodeError(context, stbReason());
  if (width <= 0 || height <= 0)
    throw ImageDecodeError(context, "the image is " + std::to_string(width) + "x" + std::to_string(height) + ": it holds no texels");
  const uint64_t decoded = uint64_t(width) * uint64_t(height) * bytesPerTexel;
  if (decoded > maxBytes)
    throw ImageDecodeError(context, "the image is " + std::to_string(width) + "x" + std::to_string(height) + ", " + sizeText(decoded) +
                           " decoded, over rtwave's limit of " + sizeText(maxBytes) + " per image");
}

// One stb decode of `in` to `channels` values per texel (stbi_load_from_memory or stbi_loadf_from_memory):
// the pixels, or empty when stb fails or finds another size than the header declared.
template <typename T, typename Load>
std::vector<T> stbDecode(Load load, std::span<const uint8_t> in, int width, int height, int channels) {
  int w = 0, h = 0, c = 0;
  T* pixels = load(in.data(), int(in.size()), &w, &h, &c, channels);
  std::vector<T> out;
  if (pixels == nullptr) return out;
  if (w == width && h == height) out.assign(pixels, pixels + size_t(width) * size_t(height) * size_t(channels));
  stbi_image_free(pixels);
  return out;
}

// Runs `decode` on `bytes` followed by zeros and again followed by 0xff bytes, and returns the first
// result when both agree. stb pads a short stream with zeros where its format lets it (JPEG, HDR, BMP,
// TGA...), so a truncated image decodes "successfully": a decoder that reads past the end of the
// bytes sees the two paddings differ. `decode` returns the decoded pixels, empty on failure.
template <typename Pixels>
Pixels decodeRefusingTruncation(std::span<const uint8_t> bytes, const std::function<Pixels(std::span<const uint8_t>)>& decode,
                               const std::string& context) {
  if (isPng(bytes)) {
    // stb reads a PNG chunk by chunk and fails on a missing one: no padding can make one whole.
    Pixels pixels = decode(bytes);
    if (pixels.empty()) throw ImageDecodeError(context, stbReason());
    return pixels;
  }
  constexpr size_t kPadding = 4096;
  std::vector<uint8_t> padded(bytes.begin(), bytes.end());
  padded.resize(bytes.size() + kPadding, 0x00);
  auto hashOf = [](const Pixels& p) {
    return std::hash<std::string_view>{}({reinterpret_cast<const char*>(p.data()), p.size() * sizeof(p[0])});
  };
  size_t firstHash = 0;
  bool firstDecoded = false;
  {
    const Pixels first = decode(padded);  // one decoded copy at a time: keep its hash only
    firstDecoded = !first.empty();
    if (firstDecoded) firstHash = hashOf(first);
  }
  const std::string firstReason = firstDecoded ? "" : stbReason();
  std::fill(padded.begin() + std::ptrdiff_t(bytes.size()), padded.end(), uint8_t{0xff});
  Pixels second = decode(padded);
  if (!firstDecoded && second.empty()) throw ImageDecodeError(context, firstReason);
  if (firstDecoded != !second.empty() || hashOf(second) != firstHash)
    throw ImageDecodeError(context, "the image is truncated: its " + std::to_string(bytes.size()) + " bytes end before its pixels do");
  return second;
}

// Why stb must not see `bytes` as a Radiance HDR image, or "" when it may. Walks the stream as stb's
// decoder does (stb 2022-09: flat scanlines below 8 or from 32768 pixels wide, else RLE ones, flat
// for the rest of the image from the first scanline without the RLE mark), because that decoder loops
// forever on a run of length 0 and reads zeros past the end: neither may reach it.
std::string hdrStreamProblem(std::span<const uint8_t> bytes) {
  size_t at = 0;
  std::string line;
  auto readLine = [&]() {
    line.clear();
    while (at < bytes.size() && bytes[at] != '\n') line.push_back(char(bytes[at++]));
    if (at >= bytes.size()) return false;
    ++at;
    return true;
  };
  do {
    if (!readLine()) return "the image is truncated: its header has no end";
  } while (!line.empty());
  if (!readLine()) return "the image is truncated: no resolution line";
  unsigned long height = 0, width = 0;
  char tail = 0;
  if (std::sscanf(line.c_str(), "-Y %lu +X %lu%c", &height, &width, &tail) < 2)
    return "unsupported resolution line \"" + line.substr(0, 40) + "\" (rtwave reads \"-Y H +X W\" images)";
  const uint64_t pixels = uint64_t(width) * height;
  auto truncated = [&]() {
    return "the image is truncated: its " + std::to_string(bytes.size()) + " bytes end before its " + std::to_string(width) + "x" +
           std::to_string(height) + " pixels do";
  };
  auto take = [&](uint64_t n) {
    if (n > bytes.size() - at) return false;
    at += size_t(n);
    return true;
  };
  if (width < 8 || width >= 32768) return take(pixels * 4) ? "" : truncated();
  for (uint64_t row = 0; row < height; ++row) {
    if (!take(4)) return truncated();
    const uint8_t* mark = bytes.data() + at - 4;
    if (mark[0] != 2 || mark[1] != 2 || (mark[2] & 0x80) != 0) return take(pixels * 4 - 4) ? "" : truncated();
    if ((uint64_t(mark[2]) << 8 | mark[3]) != width) return "scanline " + std::to_string(row) + " is not " + std::to_string(width) + " pixels long";
    for (int channel = 0; channel < 4; ++channel)
      for (uint64_t x = 0; x < width;) {
        if (!take(1)) return truncated();
        uint64_t count = bytes[at - 1];
        const bool run = count > 128;
        if (run) count -= 128;
        if (count == 0 || count > width - x)
          return "bad run-length data in scanline " + std::to_string(row) + " (a run of " + std::to_string(count) + " at pixel " +
                 std::to_string(x) + " of " + std::to_string(width) + ")";
        if (!take(run ? 1 : count)) return truncated();
        x += count;
      }
  }
  return "";
}

// Formats stb decodes that rtwave does not take: no texture comes in them, and their decoders are the
// least exercised of stb's.
const char* refusedFormat(std::span<const uint8_t> bytes) {
  auto startsWith = [&](std::string_view magic) {
    return bytes.size() >= magic.size() && std::memcmp(bytes.data(), magic.data(), magic.size()) == 0;
  };
  if (startsWith("8BPS")) return "PSD";
  if (startsWith("\x53\x80\xF6\x34")) return "Softimage PIC";
  if (startsWith("P5") || startsWith("P6")) return "PNM";
  if (startsWith("#?")) return "Radiance HDR";
  return nullptr;
}

// The most pixels a byte of each format can encode, above its best possible compression: a TGA
// run packet holds 128 pixels in 2 bytes or more; a BMP (stb reads it uncompressed) 8 pixels a byte
// at 1 bit each; a baseline or progressive JPEG needs a bit per 8x8 block in its DC scan; GIF's LZW
// codes of 12 bits stand for at most 4096 pixels. PNG is not bounded: stb fails at once on a short one.
// An image that declares more pixels than its bytes can hold is truncated, and refused before stb
// decodes (and pads) megabytes of nothing.
uint64_t maxPixelsPerByte(std::span<const uint8_t> bytes) {
  auto startsWith = [&](std::string_view magic) {
    return bytes.size() >= magic.size() && std::memcmp(bytes.data(), magic.data(), magic.size()) == 0;
  };
  if (isPng(bytes)) return UINT64_MAX;
  if (startsWith("BM")) return 8;
  if (startsWith("GIF8")) return 4096;
  if (startsWith("\xff\xd8")) return 512;
  return 64;  // TGA, which has no magic: stb tries it last
}

}  // namespace

void ImageBudget::charge(uint64_t bytes, const std::string& context) {
  if (bytes > left_)
    throw ImageDecodeError(context, "the scene's images would decode to more than rtwave's limit of " +
                           sizeText(kMaxDecodedSceneImageBytes) + " together (" + sizeText(left_) + " left, this one needs " +
                           sizeText(bytes) + ")");
  left_ -= bytes;
}

namespace {

// A texture's size from its header, with every refusal declaredImageBytes documents.
struct TextureSize {
  int width = 0, height = 0;
  uint64_t decodedBytes = 0;  // RGBA8
};
TextureSize textureSize(std::span<const uint8_t> bytes, const std::string& context) {
  if (const char* format = refusedFormat(bytes))
    throw ImageDecodeError(context, std::string("a ") + format + " image; rtwave reads textures in PNG, JPEG, BMP, TGA, GIF or WebP");
  TextureSize size;
  if (isWebp(bytes)) {
    if (!webpSize(bytes, size.width, size.height, context)) throw ImageDecodeError(context, "not a valid WebP image (its header)");
    const uint64_t decoded = uint64_t(size.width) * uint64_t(size.height) * 4;
    if (decoded > kMaxDecodedImageBytes)
      throw ImageDecodeError(context, "the image is " + std::to_string(size.width) + "x" + std::to_string(size.height) + ", " +
                                          sizeText(decoded) + " decoded, over rtwave's limit of " + sizeText(kMaxDecodedImageBytes) +
                                          " per image");
    size.decodedBytes = decoded;
    return size;
  }
  checkDeclaredSize(bytes, 4, kMaxDecodedImageBytes, size.width, size.height, context);
  const uint64_t pixels = uint64_t(size.width) * uint64_t(size.height), perByte = maxPixelsPerByte(bytes);
  if (perByte != UINT64_MAX && pixels > uint64_t(bytes.size()) * perByte)
    throw ImageDecodeError(context, "the image is truncated: its " + std::to_string(bytes.size()) + " bytes cannot hold " +
                                        std::to_string(size.width) + "x" + std::to_string(size.height) + " pixels");
  size.decodedBytes = pixels * 4;
  return size;
}

}  // namespace

uint64_t declaredImageBytes(std::span<const uint8_t> bytes, const std::string& context) {
  return textureSize(bytes, context).decodedBytes;
}

DecodedImage decodeImage(std::span<const uint8_t> bytes, ImageBudget& budget, const std::string& context) {
  const TextureSize size = textureSize(bytes, context);
  const int width = size.width, height = size.height;
  budget.charge(size.decodedBytes, context);
  const std::function<std::vector<uint8_t>(std::span<const uint8_t>)> decode = [&](std::span<const uint8_t> in) {
    return stbDecode<stbi_uc>(stbi_load_from_memory, in, width, height, 4);
  };
  DecodedImage image;
  image.width = uint32_t(width);
  image.height = uint32_t(height);
  if (isWebp(bytes)) {
    // libwebp refuses a truncated stream itself: no padding to compare.
    image.rgba = decodeWebp(bytes, width, height);
    if (image.rgba.empty()) throw ImageDecodeError(context, "the WebP image could not be decoded (damaged or truncated)");
    return image;
  }
  image.rgba = decodeRefusingTruncation(bytes, decode, context);
  return image;
}

bool isWebp(std::span<const uint8_t> bytes) {
  return bytes.size() >= 12 && std::memcmp(bytes.data(), "RIFF", 4) == 0 && std::memcmp(bytes.data() + 8, "WEBP", 4) == 0;
}

bool looksLikeHdr(std::span<const uint8_t> bytes) {
  return bytes.size() <= uint64_t(INT32_MAX) && stbi_is_hdr_from_memory(bytes.data(), int(bytes.size())) != 0;
}

DecodedHdrImage decodeHdrImage(std::span<const uint8_t> bytes, const std::string& context) {
  if (!looksLikeHdr(bytes)) throw ImageDecodeError(context, "not a Radiance HDR (.hdr) image");
  int width = 0, height = 0;
  checkDeclaredSize(bytes, 3 * sizeof(float), kMaxDecodedEnvironmentBytes, width, height, context);
  if (const std::string problem = hdrStreamProblem(bytes); !problem.empty()) throw ImageDecodeError(context, problem);
  DecodedHdrImage image;
  image.width = uint32_t(width);
  image.height = uint32_t(height);
  image.rgb = stbDecode<float>(stbi_loadf_from_memory, bytes, width, height, 3);  // hdrStreamProblem walked every byte it reads
  if (image.rgb.empty()) throw ImageDecodeError(context, stbReason());
  return image;
}

EnvironmentMap decodeEnvironmentMap(std::span<const uint8_t> bytes, const std::string& context) {
  const DecodedHdrImage image = decodeHdrImage(bytes, context + ": unreadable HDR image");
  EnvironmentMap map;
  map.width = image.width;
  map.height = image.height;
  map.texels.resize(size_t(image.width) * image.height);
  for (size_t i = 0; i < map.texels.size(); ++i) {
    map.texels[i] = {image.rgb[3 * i], image.rgb[3 * i + 1], image.rgb[3 * i + 2]};
    if (!isFinite(map.texels[i]) || map.texels[i].x < 0 || map.texels[i].y < 0 || map.texels[i].z < 0)
      throw ImageDecodeError(context, "holds negative or non-finite radiance");
  }
  return map;
}

}  // namespace rtwave
