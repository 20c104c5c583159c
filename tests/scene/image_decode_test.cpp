// Images from hostile bytes: sizes refused from the header before any decode, truncated images refused
// rather than padded, the decoder's own reason kept, and a glTF's external files found only in its
// own folder.
#include <gtest/gtest.h>

#include <stb_image_write.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <unistd.h>
#include <string>

#include "image/image_decode.h"
#include "rtwave/error.h"
#include "rtwave/image/image_io.h"
#include "rtwave/loaders.h"
#include "support/meshopt_asset.h"

namespace rtwave {
namespace {

std::span<const uint8_t> bytesOf(const std::string& s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }

std::string be32(uint32_t v) {
  const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  return {b, 4};
}

// A PNG that is only a header: 1-bit grey of `w` x `h` (stb does not check CRCs).
std::string pngHeader(uint32_t w, uint32_t h) {
  std::string ihdr = "IHDR" + be32(w) + be32(h) + std::string("\x01\x00\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(0) + be32(0) + "IEND" + be32(0);
}

// `w` x `h` RGB noise (every byte matters to the decoder), encoded by stb_image_write.
std::string encoded(const char* format, int w, int h) {
  std::vector<uint8_t> rgb(size_t(w) * h * 3);
  uint32_t state = 12345;
  for (uint8_t& b : rgb) b = uint8_t((state = state * 1664525u + 1013904223u) >> 24);
  std::string out;
  auto sink = [](void* context, void* data, int size) { static_cast<std::string*>(context)->append(static_cast<char*>(data), size_t(size)); };
  if (std::strcmp(format, "png") == 0) stbi_write_png_to_func(sink, &out, w, h, 3, rgb.data(), w * 3);
  if (std::strcmp(format, "jpg") == 0) stbi_write_jpg_to_func(sink, &out, w, h, 3, rgb.data(), 90);
  if (std::strcmp(format, "bmp") == 0) stbi_write_bmp_to_func(sink, &out, w, h, 3, rgb.data());
  if (std::strcmp(format, "tga") == 0) {
    stbi_write_tga_with_rle = 0;
    stbi_write_tga_to_func(sink, &out, w, h, 3, rgb.data());
  }
  if (std::strcmp(format, "hdr") == 0) {
    std::vector<float> f(rgb.begin(), rgb.end());
    stbi_write_hdr_to_func(sink, &out, w, h, 3, f.data());
  }
  return out;
}

double secondsFor(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ImageDecode, OversizedImagesAreRefusedFromTheirHeaderAtOnce) {
  const auto start = std::chrono::steady_clock::now();
  ImageBudget budget;
  const std::string bomb = pngHeader(16384, 16384);
  const std::string e = errorOf([&] { (void)decodeImage(bytesOf(bomb), budget, "test"); });
  EXPECT_NE(e.find("16384x16384"), std::string::npos) << e;
  EXPECT_NE(e.find("over rtwave's limit of 256 MiB per image"), std::string::npos) << e;
  const std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 13000 +X 13000\n";
  const std::string h = errorOf([&] { (void)decodeHdrImage(bytesOf(hdr), "test"); });
  EXPECT_NE(h.find("13000x13000"), std::string::npos) << h;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0) << "decoded before refusing";
}

TEST(ImageDecode, AScenesImagesShareOneBudget) {
  ImageBudget budget(100);
  const std::string png = encoded("png", 4, 4);  // 64 bytes decoded
  EXPECT_EQ(decodeImage(bytesOf(png), budget, "test").rgba.size(), 64u);
  const std::string e = errorOf([&] { (void)decodeImage(bytesOf(png), budget, "test"); });
  EXPECT_NE(e.find("36 bytes left, this one needs 64 bytes"), std::string::npos) << e;
}

TEST(ImageDecode, EmptyImagesAreErrors) {
  ImageBudget budget;
  EXPECT_NE(errorOf([&] { (void)decodeImage({}, budget, "test"); }).find("empty"), std::string::npos);
  const std::string e = errorOf([&] { (void)decodeHdrImage(bytesOf("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 16\n"), "test"); });
  EXPECT_FALSE(e.empty()) << "a 16x0 environment map decoded";
}

TEST(ImageDecode, WholeImagesDecodeAndTruncatedOnesAreRefusedInEveryFormat) {
  for (const char* format : {"png", "jpg", "bmp", "tga", "hdr"}) {
    SCOPED_TRACE(format);
    const std::string whole = encoded(format, 37, 23);
    ASSERT_GT(whole.size(), 200u);
    ImageBudget budget;
    if (std::strcmp(format, "hdr") == 0) {
      const DecodedHdrImage image = decodeHdrImage(bytesOf(whole), "test");
      EXPECT_EQ(image.width, 37u);
      EXPECT_EQ(image.rgb.size(), 37u * 23u * 3u);
    } else {
      const DecodedImage image = decodeImage(bytesOf(whole), budget, "test");
      EXPECT_EQ(image.width, 37u);
      EXPECT_EQ(image.height, 23u);
    }
    for (size_t cut : {whole.size() / 2, whole.size() - 40}) {
      const std::string part = whole.substr(0, cut);
      const std::string e = errorOf([&] {
        if (std::strcmp(format, "hdr") == 0) (void)decodeHdrImage(bytesOf(part), "test");
        else (void)decodeImage(bytesOf(part), budget, "test");
      });
      EXPECT_FALSE(e.empty()) << "a truncated image (" << cut << " of " << whole.size() << " bytes) decoded";
    }
  }
}

TEST(ImageDecode, HdrRunsOfLengthZeroAreRefusedNotLoopedOn) {
  // stb's HDR decoder never ends on a run of length 0 (2 2 0 8: an RLE scanline 8 pixels wide).
  std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n" + std::string("\x02\x02\x00\x08", 4) + std::string(64, '\0');
  const std::string e = errorOf([&] { (void)decodeHdrImage(bytesOf(hdr), "test"); });
  EXPECT_NE(e.find("bad run-length data in scanline 0"), std::string::npos) << e;
}

TEST(ImageDecode, AnImageDeclaringMorePixelsThanItsBytesCanHoldIsRefusedAtOnce) {
  // A fuzzing find: 67 bytes that stb reads as a 2056x16136 TGA, which it would decode twice (against
  // two paddings) before the truncation showed: 2 s in Release, 15 s under ASan.
  std::ifstream in(std::string(RTWAVE_SOURCE_DIR) + "/fuzz/seeds/tga_declares_2056x16136.tga", std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_EQ(bytes.size(), 67u);
  ImageBudget budget;
  std::string e;
  EXPECT_LT(secondsFor([&] { e = errorOf([&] { (void)decodeImage(bytesOf(bytes), budget, "test"); }); }), 0.2);
  EXPECT_NE(e.find("its 67 bytes cannot hold 2056x16136 pixels"), std::string::npos) << e;
  // A whole image compressed as far as its format goes still passes: a flat 1024x1024 JPEG and TGA.
  const std::vector<uint8_t> grey(1024 * 1024 * 3, 128);
  auto sink = [](void* context, void* data, int size) { static_cast<std::string*>(context)->append(static_cast<char*>(data), size_t(size)); };
  std::string jpg, tga;
  stbi_write_jpg_to_func(sink, &jpg, 1024, 1024, 3, grey.data(), 50);
  stbi_write_tga_with_rle = 1;
  stbi_write_tga_to_func(sink, &tga, 1024, 1024, 3, grey.data());
  EXPECT_EQ(decodeImage(bytesOf(jpg), budget, "test").width, 1024u) << jpg.size() << " bytes";
  EXPECT_EQ(decodeImage(bytesOf(tga), budget, "test").width, 1024u) << tga.size() << " bytes";
}

TEST(ImageDecode, TheDecodersReasonIsKept) {
  ImageBudget budget;
  const std::string e = errorOf([&] { (void)decodeImage(bytesOf("this is not an image at all, just text"), budget, "test"); });
  EXPECT_NE(e.find("unknown image type"), std::string::npos) << e;
}

class GltfFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("rtwave_gltf_files_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "model");
    std::filesystem::create_directories(dir_ / "elsewhere");
    cwd_ = std::filesystem::current_path();
  }
  void TearDown() override {
    std::filesystem::current_path(cwd_);
    std::filesystem::remove_all(dir_);
  }
  // A textured triangle whose image has `uri`, written as model/scene.gltf.
  std::string writeModel(const std::string& uri) {
    const std::string gltf = R"({"asset": {"version": "2.0"},
      "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
      "images": [{"uri": ")" + uri + R"("}], "textures": [{"source": 0}],
      "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}], "nodes": [{"mesh": 0}]})";
    const std::string file = (dir_ / "model" / "scene.gltf").string();
    std::ofstream(file) << gltf;
    return file;
  }
  std::filesystem::path dir_, cwd_;
};

TEST_F(GltfFiles, ImagesResolveAgainstTheFilesFolderOnlyNeverTheCurrentDirectory) {
  const std::string file = writeModel("tex.png");
  std::ofstream(dir_ / "elsewhere" / "tex.png", std::ios::binary) << encoded("png", 4, 4);
  std::filesystem::current_path(dir_ / "elsewhere");
  const std::string e = errorOf([&] { (void)loadScene(file); });
  EXPECT_EQ(e.rfind(file, 0), 0u) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  std::filesystem::copy_file(dir_ / "elsewhere" / "tex.png", dir_ / "model" / "tex.png");
  EXPECT_EQ(loadScene(file).textures.size(), 1u);
}

TEST_F(GltfFiles, AnImageUriNamingADirectoryIsAnError) {
  std::filesystem::create_directories(dir_ / "model" / "folder.png");
  const std::string file = writeModel("folder.png");
  const std::string e = errorOf([&] { (void)loadScene(file); });
  EXPECT_NE(e.find("is a directory"), std::string::npos) << e;
}

TEST_F(GltfFiles, ATruncatedTextureIsAnErrorNamingTheImage) {
  const std::string jpg = encoded("jpg", 64, 64);
  std::ofstream(dir_ / "model" / "cut.jpg", std::ios::binary) << jpg.substr(0, jpg.size() / 2);
  const std::string file = writeModel("cut.jpg");
  const std::string e = errorOf([&] { (void)loadScene(file); });
  EXPECT_EQ(e.rfind(file + ": image 0 (\"cut.jpg\"): ", 0), 0u) << e;
}

TEST(HostileImages, AnImageInAMeshoptFallbackBufferIsCheckedOnTheBufferAsRead) {
  // Buffer 1 declares 10^6 bytes but, as an EXT_meshopt_compression fallback with no uri, holds none:
  // the image's view must be checked against what is really there.
  const std::string gltf = R"({"asset": {"version": "2.0"}, "extensionsUsed": ["EXT_meshopt_compression"],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"},
                {"byteLength": 1000000, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 1, "byteOffset": 0, "byteLength": 900000}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "images": [{"bufferView": 1, "mimeType": "image/png"}], "textures": [{"source": 0}],
    "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}], "nodes": [{"mesh": 0}]})";
  const std::string e = errorOf([&] { (void)loadGltfFromMemory(bytesOf(gltf), "fallback.gltf"); });
  EXPECT_EQ(e.rfind("fallback.gltf", 0), 0u) << e;
  EXPECT_NE(e.find("image 0"), std::string::npos) << e;
  EXPECT_NE(e.find("runs past the end of buffer 1"), std::string::npos) << e;
}

TEST(HostileImages, AScenesImagesAreChargedToTheBudgetBeforeAnyIsDecoded) {
  // Nine 8192x8192 PNG headers with no pixels: 9 x 256 MiB is over the 2 GiB a scene may decode. Were
  // the first decoded before the others were sized, its missing pixels would be the error.
  std::string images, textures, materials;
  const std::string header = pngHeader(8192, 8192);
  const std::string png = "data:image/png;base64," + test::base64(std::vector<uint8_t>(header.begin(), header.end()));
  for (int i = 0; i < 9; ++i) {
    images += std::string(i ? "," : "") + R"({"uri": ")" + png + R"("})";
    textures += std::string(i ? "," : "") + R"({"source": )" + std::to_string(i) + "}";
    materials += std::string(i ? "," : "") + R"({"pbrMetallicRoughness": {"baseColorTexture": {"index": )" + std::to_string(i) + "}}}";
  }
  const std::string gltf = R"({"asset": {"version": "2.0"},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "images": [)" + images + R"(], "textures": [)" + textures + R"(], "materials": [)" + materials + R"(],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}], "nodes": [{"mesh": 0}]})";
  const std::string e = errorOf([&] { (void)loadGltfFromMemory(bytesOf(gltf), "nine.gltf"); });
  EXPECT_EQ(e.rfind("nine.gltf: image 8: the scene's images would decode to more than rtwave's limit of 2 GiB", 0), 0u) << e;
}

TEST(HostileImages, EnvironmentMapsAreCheckedBeforeDecoding) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / ("rtwave_bomb_" + std::to_string(::getpid()) + ".hdr");
  std::ofstream(file, std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 13000 +X 13000\n";
  const std::string e = errorOf([&] { (void)loadEnvironmentMap(file); });
  std::filesystem::remove(file);
  EXPECT_EQ(e.rfind("--env " + file.string(), 0), 0u) << e;
  EXPECT_NE(e.find("over rtwave's limit"), std::string::npos) << e;
  std::filesystem::create_directories(file);
  const std::string d = errorOf([&] { (void)loadEnvironmentMap(file); });
  std::filesystem::remove(file);
  EXPECT_NE(d.find("is a directory"), std::string::npos) << d;
}

}  // namespace
}  // namespace rtwave
