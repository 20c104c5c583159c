#include "rtwave/image/image_io.h"

#include <fstream>
#include <iterator>

#include "image/image_decode.h"
#include "rtwave/error.h"

namespace rtwave {

namespace {

// The file's bytes; nullopt when it is not a regular file or cannot be read.
std::optional<std::vector<uint8_t>> readFileBytes(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) return std::nullopt;
  return bytes;
}

std::string whyUnreadable(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) return "is a directory, not an image file";
  if (!std::filesystem::exists(file, ec)) return "no such file";
  return "cannot be read";
}

}  // namespace

Texture loadTextureFile(const std::filesystem::path& file, const std::string& usedBy, ImageBudget& budget) {
  const std::optional<std::vector<uint8_t>> bytes = readFileBytes(file);
  if (!bytes) throw SceneError(file.string() + " (" + usedBy + "): " + whyUnreadable(file));
  DecodedImage image = decodeImage(*bytes, budget, file.string() + " (" + usedBy + "): unreadable image");
  Texture tex;
  tex.name = file.filename().string();
  Texture::Level level;
  level.width = image.width;
  level.height = image.height;
  level.rgba = std::move(image.rgba);
  tex.mips.push_back(std::move(level));
  tex.generateMips();
  return tex;
}

EnvironmentMap loadEnvironmentMap(const std::filesystem::path& file) {
  const std::optional<std::vector<uint8_t>> bytes = readFileBytes(file);
  if (!bytes) throw Error("--env " + file.string() + ": " + whyUnreadable(file));
  if (!looksLikeHdr(*bytes)) throw Error("--env " + file.string() + ": not a Radiance HDR (.hdr) image");
  return decodeEnvironmentMap(*bytes, "--env " + file.string());
}

}  // namespace rtwave

#include <stb_image_write.h>

#include "image/png_chunks.h"

namespace rtwave {

void writePng(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba,
              const ImageTags& tags) {
  if (rgba.size() != size_t(width) * height * 4) throw Error(file.string() + ": image data does not match its size");
  std::vector<uint8_t> bytes;
  const auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (stbi_write_png_to_func(append, &bytes, int(width), int(height), 4, rgba.data(), int(width * 4)) == 0 || bytes.size() < 12)
    throw Error(file.string() + ": cannot encode the PNG file");
  // The tags go just before IEND, the last 12 bytes stb writes.
  std::vector<uint8_t> text;
  for (const auto& [key, value] : tags) {
    if (key.empty() || key.size() > 79) throw Error(file.string() + ": a PNG text key has 1 to 79 characters: \"" + key + "\"");
    const std::vector<uint8_t> chunk = png::textChunk(key, value);
    text.insert(text.end(), chunk.begin(), chunk.end());
  }
  bytes.insert(bytes.end() - 12, text.begin(), text.end());
  std::ofstream out(file, std::ios::binary);
  if (!out) throw Error(file.string() + ": cannot write the PNG file");
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) throw Error(file.string() + ": writing the PNG file failed");
}

void writeJpeg(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba,
               int quality) {
  if (rgba.size() != size_t(width) * height * 4) throw Error(file.string() + ": image data does not match its size");
  std::vector<uint8_t> rgb(size_t(width) * height * 3);  // JPEG has no alpha
  for (size_t i = 0; i < size_t(width) * height; ++i)
    for (int c = 0; c < 3; ++c) rgb[i * 3 + size_t(c)] = rgba[i * 4 + size_t(c)];
  if (stbi_write_jpg(file.string().c_str(), int(width), int(height), 3, rgb.data(), quality) == 0)
    throw Error(file.string() + ": cannot write the JPEG file");
}

}  // namespace rtwave

#include <fstream>

namespace rtwave {

void writePfm(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba,
              int channels) {
  if (rgba.size() != size_t(width) * height * 4) throw Error(file.string() + ": image data does not match its size");
  if (channels != 1 && channels != 3) throw Error(file.string() + ": a PFM file holds 1 or 3 channels");
  std::ofstream out(file, std::ios::binary);
  if (!out) throw Error(file.string() + ": cannot write the PFM file");
  out << (channels == 1 ? "Pf\n" : "PF\n") << width << " " << height << "\n-1.0\n";
  std::vector<float> row(size_t(width) * size_t(channels));
  for (uint32_t y = height; y-- > 0;) {
    for (uint32_t x = 0; x < width; ++x)
      for (int c = 0; c < channels; ++c) row[size_t(x) * channels + c] = rgba[(size_t(y) * width + x) * 4 + c];
    out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
  }
  if (!out) throw Error(file.string() + ": writing the PFM file failed");
}

}  // namespace rtwave

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include "image/exr_threads.h"

namespace rtwave {

void writeExr(const std::filesystem::path& file, uint32_t width, uint32_t height, const std::vector<float>& rgba,
              int channels, const ImageTags& tags) {
  if (rgba.size() != size_t(width) * height * 4) throw Error(file.string() + ": image data does not match its size");
  if (channels != 1 && channels != 3) throw Error(file.string() + ": rtwave writes OpenEXR files of 1 or 3 channels");
  useExrThreads();
  try {
    Imf::Header header(static_cast<int>(width), static_cast<int>(height));
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : tags) header.insert(key, Imf::StringAttribute(value));
    const char* rgb[3] = {"R", "G", "B"};
    const char* gray[1] = {"Y"};
    const char** names = channels == 1 ? gray : rgb;
    Imf::FrameBuffer frame;
    for (int c = 0; c < channels; ++c) {
      header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
      // Read in place from the RGBA floats: x stride 16 bytes, y stride one row.
      frame.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(rgba.data() + c)),
                                        4 * sizeof(float), size_t(width) * 4 * sizeof(float)));
    }
    Imf::OutputFile out(file.string().c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(int(height));
  } catch (const std::exception& e) {
    throw Error(file.string() + ": cannot write the OpenEXR file: " + e.what());
  }
}

}  // namespace rtwave
