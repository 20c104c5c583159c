// The exact sums a still's parts are made of (SPEC §12): host arithmetic that mirrors the GPU's,
// sample ranges rendered apart that add up to the whole, and the files that carry them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "render/render_support.h"
#include "rtwave/image/image_io.h"
#include "rtwave/trace/pixel_sums.h"

#include <stb_image.h>

namespace rtwave {
namespace {

std::array<uint32_t, 3> fixedOf(int64_t units) {  // a 96-bit two's-complement value from 64 bits
  const uint64_t u = uint64_t(units);
  return {uint32_t(u), uint32_t(u >> 32), units < 0 ? 0xFFFFFFFFu : 0u};
}

TEST(PixelSums, FixedToFloatRoundsOnceToNearestEven) {
  EXPECT_EQ(fixedToFloat(fixedOf(1 << 24).data()), 1.0f);
  EXPECT_EQ(fixedToFloat(fixedOf(-(1 << 24)).data()), -1.0f);
  EXPECT_EQ(fixedToFloat(fixedOf(1).data()), std::ldexp(1.0f, -24));
  EXPECT_EQ(fixedToFloat(fixedOf(0).data()), 0.0f);
  // 2^50 units is 2^26, where floats are 8 = 2^27 units apart: 2^26 units more is half a step (a tie,
  // to even), one unit beyond it rounds up (the sticky bit).
  const int64_t base = int64_t(1) << 50;
  EXPECT_EQ(fixedToFloat(fixedOf(base + (int64_t(1) << 26)).data()), std::ldexp(1.0f, 26));  // tie, to even
  EXPECT_EQ(fixedToFloat(fixedOf(base + (int64_t(1) << 26) + 1).data()), std::ldexp(1.0f, 26) + 8.0f);
  const uint32_t top[3] = {0, 0, 0x40000000u};  // 2^94 units = 2^70
  EXPECT_EQ(fixedToFloat(top), std::ldexp(1.0f, 70));
}

TEST(PixelSums, AddSumsCarriesAcrossWordsAndWrapsLikeTheGpu) {
  std::vector<uint32_t> total = {0xFFFFFFFFu, 0xFFFFFFFFu, 0u};
  addSums(total, {1u, 0u, 0u});
  EXPECT_EQ(total, (std::vector<uint32_t>{0u, 0u, 1u}));
  const std::array<uint32_t, 3> minusFive = fixedOf(-5);
  std::vector<uint32_t> negative(minusFive.begin(), minusFive.end());
  const std::array<uint32_t, 3> three = fixedOf(3);
  addSums(negative, {three.begin(), three.end()});
  const std::array<uint32_t, 3> minusTwo = fixedOf(-2);
  EXPECT_EQ(negative, (std::vector<uint32_t>{minusTwo.begin(), minusTwo.end()}));
  EXPECT_THROW(addSums(total, {1u}), Error);
}

Scene litSphere() {
  Material m;
  m.baseColorFactor = {0.7f, 0.5f, 0.3f, 1.0f};
  Environment env;
  env.color = {0.9f, 1.0f, 1.1f};
  return test::sphereScene(m, env, 24);
}

// The host's mean of the sums is the GPU's (1 sample: no division to differ by), and samples
// rendered as two ranges, starting at their own sample indices, add up to the sums of all of them.
TEST(PixelSums, RangesRenderedApartAddUpToTheWholeBitForBit) {
  const Scene scene = litSphere();
  gpu::Device device = test::makeTestDevice();
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  const BuiltinProgram pt = *findBuiltinProgram("pathtracer");
  const WavefrontProgram program(device, {std::string(pt.source), "pathtracer.wgsl"});
  Renderer renderer(device, program, gpuScene, {24, 16});
  const auto render = [&](uint32_t first, uint32_t count) {
    renderer.resetAccumulation(first);
    for (uint32_t i = 0; i < count; ++i) renderer.renderFrame(scene.camera);
    return renderer.readSums();
  };
  PixelSums one = render(0, 1);
  const std::vector<float> gpuImage = renderer.readImage();
  const std::vector<float> hostImage = meanRadiance(one);
  ASSERT_EQ(gpuImage.size(), hostImage.size());
  EXPECT_EQ(std::memcmp(gpuImage.data(), hostImage.data(), gpuImage.size() * 4), 0);

  const PixelSums whole = render(0, 5);
  EXPECT_EQ(whole.firstSample, 0u);
  EXPECT_EQ(whole.samples, 5u);
  PixelSums a = render(0, 2);
  const PixelSums b = render(2, 3);
  EXPECT_EQ(b.firstSample, 2u);
  EXPECT_NE(a.words, b.words);
  addSums(a.words, b.words);
  EXPECT_EQ(a.words, whole.words);
  // Not a tautology: starting the second range at sample 0 draws other random numbers.
  PixelSums c = render(0, 2);
  addSums(c.words, render(0, 3).words);
  EXPECT_NE(c.words, whole.words);
  device.throwIfError();
}

class ImageFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("rtwave-image-files-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(ImageFiles, SumsSurviveAnExrRoundTripWithTheirTags) {
  PixelSums sums{5, 3, 17, 4, {}};
  for (uint32_t i = 0; i < 5 * 3 * kSumWordsPerPixel; ++i) sums.words.push_back(i * 2654435761u);
  writeSumsExr(path("part.exr"), sums, {{"rtwave.job", "abc"}, {"rtwave.scene", "x y"}});
  ImageTags tags;
  const PixelSums back = readSumsExr(path("part.exr"), &tags);
  EXPECT_EQ(back.width, 5u);
  EXPECT_EQ(back.height, 3u);
  EXPECT_EQ(back.firstSample, 17u);
  EXPECT_EQ(back.samples, 4u);
  EXPECT_EQ(back.words, sums.words);
  const auto has = [&](const std::string& k, const std::string& v) {
    return std::find(tags.begin(), tags.end(), std::pair(k, v)) != tags.end();
  };
  EXPECT_TRUE(has("rtwave.job", "abc"));
  EXPECT_TRUE(has("rtwave.scene", "x y"));
  const std::optional<ImageFileInfo> info = readImageFileInfo(path("part.exr"));
  ASSERT_TRUE(info);
  EXPECT_TRUE(info->complete);
  // Cut short, it is incomplete, and reading its sums says so.
  const uintmax_t size = std::filesystem::file_size(path("part.exr"));
  std::filesystem::resize_file(path("part.exr"), size - 40);
  EXPECT_FALSE(readImageFileInfo(path("part.exr"))->complete);
  EXPECT_THROW(readSumsExr(path("part.exr"), nullptr), Error);
}

TEST_F(ImageFiles, PngTagsAndCompletenessAreRead) {
  const std::vector<uint8_t> rgba(7 * 4 * 4, 200);
  writePng(path("a.png"), 7, 4, rgba, {{"rtwave.job", "0123"}, {"Comment", "made by a test"}});
  std::optional<ImageFileInfo> info = readImageFileInfo(path("a.png"));
  ASSERT_TRUE(info);
  EXPECT_TRUE(info->complete);
  EXPECT_EQ(info->width, 7u);
  EXPECT_EQ(info->height, 4u);
  EXPECT_EQ(info->tags, (ImageTags{{"rtwave.job", "0123"}, {"Comment", "made by a test"}}));
  // Still a PNG every decoder reads.
  int w = 0, h = 0, c = 0;
  EXPECT_TRUE(stbi_info(path("a.png").c_str(), &w, &h, &c));
  // One byte changed or the end cut off: not complete.
  std::string bytes;
  {
    std::ifstream in(path("a.png"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string flipped = bytes;
  flipped[40] = char(flipped[40] ^ 1);
  std::ofstream(path("b.png"), std::ios::binary) << flipped;
  EXPECT_FALSE(readImageFileInfo(path("b.png"))->complete);
  std::ofstream(path("c.png"), std::ios::binary) << bytes.substr(0, bytes.size() - 6);
  EXPECT_FALSE(readImageFileInfo(path("c.png"))->complete);
  EXPECT_FALSE(readImageFileInfo(path("missing.png")));
  writePfm(path("d.pfm"), 3, 2, std::vector<float>(24, 0.5f));
  info = readImageFileInfo(path("d.pfm"));
  ASSERT_TRUE(info);
  EXPECT_TRUE(info->complete);
  EXPECT_EQ(info->width, 3u);
  std::filesystem::resize_file(path("d.pfm"), std::filesystem::file_size(path("d.pfm")) - 4);
  EXPECT_FALSE(readImageFileInfo(path("d.pfm"))->complete);
}

}  // namespace
}  // namespace rtwave
