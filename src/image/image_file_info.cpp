// readImageFileInfo and the sums files of images rendered in parts (writeSumsExr, readSumsExr).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "image/exr_threads.h"
#include "image/png_chunks.h"
#include "rtwave/error.h"
#include "rtwave/image/image_io.h"

namespace rtwave {

namespace {

constexpr const char* kFirstSampleKey = "rtwave.firstSample";
constexpr const char* kSamplesKey = "rtwave.samples";
constexpr const char* kChannelNames = "RGB";

std::string sumChannel(int c, int word) { return std::string("sum.") + kChannelNames[c] + "." + std::to_string(word); }

ImageTags exrTags(const Imf::Header& header) {
  ImageTags tags;
  for (auto it = header.begin(); it != header.end(); ++it)
    if (const auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
      tags.emplace_back(it.name(), text->value());
  return tags;
}

// Scanlines per chunk of each OpenEXR compression (the OpenEXR file layout document).
int linesPerChunk(Imf::Compression c) {
  switch (c) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION: return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION: return 32;
    case Imf::DWAB_COMPRESSION: return 256;
    default: return 1;
  }
}

std::optional<std::vector<uint8_t>> fileBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) return std::nullopt;
  return bytes;
}

std::optional<ImageFileInfo> pngInfo(const std::vector<uint8_t>& bytes) {
  ImageFileInfo info;
  const auto chunks = png::readChunks(bytes);
  info.complete = chunks.has_value() && !chunks->empty() && (*chunks)[0].type == "IHDR" && (*chunks)[0].data.size() == 13;
  if (!info.complete) return info;
  const auto be = [](const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; };
  info.width = be((*chunks)[0].data.data());
  info.height = be((*chunks)[0].data.data() + 4);
  for (const png::Chunk& c : *chunks) {
    if (c.type != "tEXt") continue;
    const auto nul = std::find(c.data.begin(), c.data.end(), uint8_t(0));
    if (nul == c.data.end()) continue;
    info.tags.emplace_back(std::string(c.data.begin(), nul), std::string(nul + 1, c.data.end()));
  }
  return info;
}

// "PF\n<w> <h>\n<scale>\n" then w*h*channels floats.
std::optional<ImageFileInfo> pfmInfo(const std::vector<uint8_t>& bytes) {
  ImageFileInfo info;
  size_t at = 0;
  std::string lines[3];
  for (std::string& line : lines) {
    while (at < bytes.size() && bytes[at] != '\n') line.push_back(char(bytes[at++]));
    if (at++ >= bytes.size()) return info;
  }
  std::istringstream size(lines[1]);
  uint64_t w = 0, h = 0;
  if (!(size >> w >> h) || w == 0 || h == 0 || w > UINT32_MAX || h > UINT32_MAX) return info;
  const uint64_t channels = lines[0] == "PF" ? 3 : 1;
  info.width = uint32_t(w);
  info.height = uint32_t(h);
  info.complete = bytes.size() - at == w * h * channels * 4;
  return info;
}

// SOI, a start-of-frame segment for the size, and EOI as the last two bytes.
std::optional<ImageFileInfo> jpegInfo(const std::vector<uint8_t>& bytes) {
  ImageFileInfo info;
  for (size_t at = 2; at + 9 < bytes.size() && bytes[at] == 0xFF;) {
    const uint8_t marker = bytes[at + 1];
    const size_t length = size_t(bytes[at + 2]) << 8 | bytes[at + 3];
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      info.height = uint32_t(bytes[at + 5]) << 8 | bytes[at + 6];
      info.width = uint32_t(bytes[at + 7]) << 8 | bytes[at + 8];
      break;
    }
    at += 2 + length;
  }
  info.complete = info.width > 0 && bytes[bytes.size() - 2] == 0xFF && bytes.back() == 0xD9;
  return info;
}

}  // namespace

std::optional<ImageFileInfo> readImageFileInfo(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  // The magic number first: OpenEXR reads its own file (a part is tens of MB), the others are parsed whole.
  uint8_t magic[4] = {};
  {
    std::ifstream in(file, std::ios::binary);
    if (!in.read(reinterpret_cast<char*>(magic), 4)) return std::nullopt;
  }
  if (magic[0] == 0x76 && magic[1] == 0x2F && magic[2] == 0x31 && magic[3] == 0x01) {  // OpenEXR's magic number
    ImageFileInfo info;
    useExrThreads();
    try {
      Imf::InputFile in(file.string().c_str());
      const Imath::Box2i window = in.header().dataWindow();
      info.width = uint32_t(window.max.x - window.min.x + 1);
      info.height = uint32_t(window.max.y - window.min.y + 1);
      info.tags = exrTags(in.header());
      // isComplete() reads only the offset table: every chunk is read raw too, which fails on a file
      // cut short in its last chunk.
      info.complete = in.isComplete();
      for (int y = window.min.y; info.complete && y <= window.max.y; y += linesPerChunk(in.header().compression())) {
        const char* data = nullptr;
        int size = 0;
        in.rawPixelData(y, data, size);
      }
    } catch (const std::exception&) {
      info.complete = false;
    }
    return info;
  }
  const std::optional<std::vector<uint8_t>> bytes = fileBytes(file);
  if (!bytes || bytes->size() < 4) return std::nullopt;
  const std::vector<uint8_t>& b = *bytes;
  if (b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G') return pngInfo(b);
  if (b[0] == 'P' && (b[1] == 'F' || b[1] == 'f') && b[2] == '\n') return pfmInfo(b);
  if (b[0] == 0xFF && b[1] == 0xD8) return jpegInfo(b);
  return std::nullopt;
}

void writeSumsExr(const std::filesystem::path& file, const PixelSums& sums, const ImageTags& tags) {
  const size_t pixels = size_t(sums.width) * sums.height;
  if (sums.words.size() != pixels * kSumWordsPerPixel) throw Error(file.string() + ": the sums do not match their size");
  const std::vector<float> mean = meanRadiance(sums);
  useExrThreads();
  try {
    Imf::Header header(int(sums.width), int(sums.height));
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : tags) header.insert(key, Imf::StringAttribute(value));
    header.insert(kFirstSampleKey, Imf::StringAttribute(std::to_string(sums.firstSample)));
    header.insert(kSamplesKey, Imf::StringAttribute(std::to_string(sums.samples)));
    Imf::FrameBuffer frame;
    const size_t meanRow = size_t(sums.width) * 4 * sizeof(float), sumRow = size_t(sums.width) * kSumWordsPerPixel * 4;
    for (int c = 0; c < 3; ++c) {
      const std::string name(1, kChannelNames[c]);
      header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      frame.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(mean.data() + c)), 16, meanRow));
      for (int w = 0; w < 3; ++w) {
        header.channels().insert(sumChannel(c, w), Imf::Channel(Imf::UINT));
        frame.insert(sumChannel(c, w),
                     Imf::Slice(Imf::UINT, reinterpret_cast<char*>(const_cast<uint32_t*>(sums.words.data() + 3 * c + w)),
                                kSumWordsPerPixel * 4, sumRow));
      }
    }
    Imf::OutputFile out(file.string().c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(int(sums.height));
  } catch (const std::exception& e) {
    throw Error(file.string() + ": cannot write the OpenEXR file: " + e.what());
  }
}

PixelSums readSumsExr(const std::filesystem::path& file, ImageTags* tags) {
  PixelSums sums;
  useExrThreads();
  try {
    Imf::InputFile in(file.string().c_str());
    const Imf::Header& header = in.header();
    if (!in.isComplete()) throw Error(file.string() + ": the OpenEXR file is truncated");
    const Imath::Box2i window = header.dataWindow();
    sums.width = uint32_t(window.max.x - window.min.x + 1);
    sums.height = uint32_t(window.max.y - window.min.y + 1);
    const auto number = [&](const char* key) {
      const auto* a = header.findTypedAttribute<Imf::StringAttribute>(key);
      if (a == nullptr) throw Error(file.string() + ": not a part of an image rendered in parts: no " + key + " attribute");
      try {
        size_t used = 0;
        const unsigned long v = std::stoul(a->value(), &used);
        if (used == a->value().size() && v <= UINT32_MAX) return uint32_t(v);
      } catch (const std::exception&) {
      }
      throw Error(file.string() + ": its " + key + " attribute is not a sample count: \"" + a->value() + "\"");
    };
    sums.firstSample = number(kFirstSampleKey);
    sums.samples = number(kSamplesKey);
    sums.words.assign(size_t(sums.width) * sums.height * kSumWordsPerPixel, 0u);
    Imf::FrameBuffer frame;
    char* base = reinterpret_cast<char*>(sums.words.data()) -
                 (ptrdiff_t(window.min.x) + ptrdiff_t(window.min.y) * sums.width) * kSumWordsPerPixel * 4;
    for (int c = 0; c < 3; ++c)
      for (int w = 0; w < 3; ++w) {
        const Imf::Channel* channel = header.channels().findChannel(sumChannel(c, w));
        if (channel == nullptr || channel->type != Imf::UINT)
          throw Error(file.string() + ": not a part of an image rendered in parts: no 32-bit unsigned channel " + sumChannel(c, w));
        frame.insert(sumChannel(c, w), Imf::Slice(Imf::UINT, base + (3 * c + w) * 4, kSumWordsPerPixel * 4,
                                                  size_t(sums.width) * kSumWordsPerPixel * 4));
      }
    in.setFrameBuffer(frame);
    in.readPixels(window.min.y, window.max.y);
    if (tags != nullptr) *tags = exrTags(header);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(file.string() + ": cannot read the OpenEXR file: " + e.what());
  }
  return sums;
}

}  // namespace rtwave
