// The rtwave tool, run as a user runs it: outputs, exit codes and one-line errors.
#include <gtest/gtest.h>

#include <stb_image.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include <ImfRgbaFile.h>
#include <nlohmann/json.hpp>

#include "cli/cli_support.h"
#include "rtwave/camera.h"
#include "rtwave/loaders.h"

namespace rtwave {
namespace {

TEST_F(Cli, RenderWritesAPngOfTheRequestedSize) {
  const Result r = run("render cubes:2 --size 64x40 -o " + path("cubes.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0, c = 0;
  ASSERT_TRUE(stbi_info(path("cubes.png").c_str(), &w, &h, &c)) << r.output;
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 40);
}

// SPEC §11: a scene that cannot fit is refused before any BVH build (which takes ~30 s for this one),
// with the limit, the size it needs and what would make it fit; `info` says so without a GPU.
TEST_F(Cli, ASceneOverTheDeviceIsRefusedBeforeItsBvhsAreBuilt) {
  const Result adapter = run("info");
  if (adapter.output.find("maxStorageBufferBindingSize                    134217728 / 134217728") == std::string::npos)
    GTEST_SKIP() << "the device's binding is not WebGPU's default 128 MiB";
  const auto start = std::chrono::steady_clock::now();
  const Result r = run("render terrain:3000000 -o " + path("big.png"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 15.0);
  EXPECT_EQ(r.exitCode, 1) << r.output;
  for (const char* part : {"terrain:3000000", "refused before building its BVHs", "maxStorageBufferBindingSize of 134,217,728",
                           "156,064,992", "at most about 2,201,734 unique triangles"})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << " not in: " << r.output;
  EXPECT_FALSE(fs::exists(path("big.png")));
  const Result info = run("info terrain:3000000");
  EXPECT_EQ(info.exitCode, 0) << info.output;
  EXPECT_NE(info.output.find("fits: no"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("at least 148.8 MiB, 116.3% (does not fit)"), std::string::npos) << info.output;
  const Result fits = run("info terrain:1000000");
  EXPECT_NE(fits.output.find("fits: yes"), std::string::npos) << fits.output;
}

TEST_F(Cli, TriangleImageIsBitIdenticalAcrossRuns) {
  ASSERT_EQ(run("render triangle --size 96x64 -o " + path("a.png")).exitCode, 0);
  ASSERT_EQ(run("render triangle --size 96x64 -o " + path("b.png")).exitCode, 0);
  const std::string a = readAll(path("a.png")), b = readAll(path("b.png"));
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

// PFM: "PF", width height, scale (negative: little-endian), then RGB floats from the bottom row up.
TEST_F(Cli, DepthAovOfTheTriangleIsTheDistanceToItsPlane) {
  const int W = 80, H = 60;
  const Result r = run("render triangle --aov depth --size 80x60 -o " + path("depth.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> depth = readPfm(path("depth.pfm"), w, h, 1);  // one channel: "Pf"
  ASSERT_EQ(w, W);
  ASSERT_EQ(h, H);
  ASSERT_EQ(depth.size(), size_t(W) * H);
  const Camera camera = makeProceduralScene("triangle").camera;  // eye (0, 0, 2.5), the triangle in z = 0
  size_t hits = 0, misses = 0;
  for (int y = 0; y < H; y += 3)
    for (int x = 0; x < W; x += 3) {
      const Ray ray = primaryRay(camera, uint32_t(x), uint32_t(y), W, H);
      const float t = -ray.origin.z / ray.direction.z;  // distance to z = 0 along the normalized ray
      const Vec3 p = ray.origin + ray.direction * t;
      // Inside the triangle (-1,-1), (1,-1), (0,1), away from its edges by a margin.
      const bool inside = p.y > -1 + 1e-3f && p.y < 1 - 1e-3f && std::abs(p.x) < (1 - p.y) / 2 - 1e-3f;
      const bool outside = p.y < -1 - 1e-3f || p.y > 1 + 1e-3f || std::abs(p.x) > (1 - p.y) / 2 + 1e-3f;
      const float got = depth[size_t(y) * W + x];
      if (inside) {
        ++hits;
        EXPECT_NEAR(got, t, 1e-5f * t) << "pixel " << x << "," << y;
      } else if (outside) {
        ++misses;
        EXPECT_TRUE(std::isinf(got) && got > 0) << "pixel " << x << "," << y << " is a miss: +inf, got " << got;
      }
    }
  EXPECT_GT(hits, 20u);
  EXPECT_GT(misses, 20u);
}

TEST_F(Cli, BenchJsonHasEveryPass) {
  const Result r = run("bench triangle --size 32x32 --frames 3 --warmup 1 --json " + path("bench.json"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(readAll(path("bench.json")));
  for (const char* key : {"adapter", "scene", "size", "date", "passes", "total", "rays"}) EXPECT_TRUE(j.contains(key)) << key;
  std::vector<std::string> names;
  for (const auto& p : j["passes"]) names.push_back(p["name"]);
  for (const char* pass : {"TLAS build", "GENERATE", "PREP 0", "TRACE 0", "SHADE 0", "RESOLVE"})
    EXPECT_NE(std::find(names.begin(), names.end(), pass), names.end()) << pass;
  EXPECT_EQ(j["rays"]["primary"], 32 * 32);
}

// --ray-state-mb bounds the ray state by tracing in tiles; the image is the same as in one tile.
TEST_F(Cli, RayStateBoundTilesTheFrame) {
  const Result r = run("bench triangle --size 256x256 --frames 1 --warmup 0 --ray-state-mb 2 --json " + path("bounded.json"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(readAll(path("bounded.json")));
  EXPECT_LE(j["ray_state"]["bytes"].get<uint64_t>(), 2000000u);
  EXPECT_GT(j["ray_state"]["tiles"].get<uint32_t>(), 1u);
  EXPECT_EQ(j["rays"]["primary"], 256 * 256);
  EXPECT_NE(r.output.find("ray state: "), std::string::npos) << r.output;
  ASSERT_EQ(run("render triangle --size 256x256 --ray-state-mb 2 -o " + path("bounded.pfm")).exitCode, 0);
  ASSERT_EQ(run("render triangle --size 256x256 --ray-state-mb 0 -o " + path("whole.pfm")).exitCode, 0);
  EXPECT_EQ(readAll(path("bounded.pfm")), readAll(path("whole.pfm")));
}

TEST_F(Cli, BadArgumentsExitTwoWithOneLine) {
  for (const char* args : {"render", "render triangle --size 10", "render triangle --spp 0", "render triangle --aov colour",
                           "render triangle --camera 1,2,3", "render triangle --no-such-option", "frobnicate"}) {
    const Result r = run(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << args << "\n" << r.output;
  }
}

TEST_F(Cli, BadInputsExitNonZeroNamingTheProblem) {
  std::ofstream(path("broken.gltf")) << "{ \"asset\": { \"version\": \"2.0\" }, \"meshes\": [ { \"primitives\": [ { \"attributes\": { \"POSITION\": 7 } } ] } ], \"nodes\": [ { \"mesh\": 0 } ] }";
  std::ofstream(path("bad.wgsl")) << "struct Payload { x: u32 }\nfn raygen() {}\nfn closesthit(p: Payload, h: RtHit) {}\n"
                                     "fn miss(p: Payload, r: RtRayDesc) {\n  let y = ;\n}\n";
  const struct {
    std::string args, expect;
  } cases[] = {
      {"render " + path("missing.glb"), "missing.glb: no such file"},
      {"render " + path("broken.gltf"), "broken.gltf"},
      {"render triangle --program " + path("bad.wgsl"), "bad.wgsl:5:"},
      {"render triangle --program nope", "not a built-in program"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    EXPECT_NE(r.exitCode, 0) << c.args;
    EXPECT_EQ(ownLines(r.output), 1u) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
  }
}

// The interactive window under a virtual X server: 30 frames of moving instances, the last saved.
TEST_F(Cli, ViewUnderXvfbSavesANonBlankScreenshot) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run (Debian package xvfb) is not installed";
  const std::string command = "xvfb-run -a " + std::string(RTWAVE_CLI) + " view cubes:3 --size 96x64 --frames 30 --animate --screenshot " +
                              path("view.png") + " > " + path("view.log") + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << readAll(path("view.log"));
  int w = 0, h = 0, c = 0;
  unsigned char* pixels = stbi_load(path("view.png").c_str(), &w, &h, &c, 4);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 96);
  EXPECT_EQ(h, 64);
  size_t differing = 0;
  for (int i = 1; i < w * h; ++i) differing += std::memcmp(pixels + 4 * i, pixels, 4) != 0;
  stbi_image_free(pixels);
  EXPECT_GT(differing, size_t(w * h / 20)) << "the screenshot is (nearly) one colour";
}

// view --denoise shows what render --denoise writes for the same samples (4: the first frame and
// three more of a still view), within the few ulps the fly camera's rays differ by, and smoother
// than the view without it.
TEST_F(Cli, ViewDenoisesWhatItShowsAsRenderDoes) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run (Debian package xvfb) is not installed";
  const std::string scene = " materials --size 64x36 ";
  for (const char* denoise : {"", " --denoise"}) {
    const std::string name = std::string(denoise).empty() ? "raw.pfm" : "view.pfm";
    const std::string command = "xvfb-run -a " + std::string(RTWAVE_CLI) + " view" + scene + "--frames 3" + denoise + " --screenshot " +
                                path(name) + " > " + path("view.log") + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << readAll(path("view.log"));
  }
  Result r = run("render" + scene + "--spp 4 --denoise -o " + path("render.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> view = readPfm(path("view.pfm"), w, h), raw = readPfm(path("raw.pfm"), w, h),
                           render = readPfm(path("render.pfm"), w, h);
  ASSERT_EQ(view.size(), size_t(64 * 36 * 3));
  double difference = 0, total = 0, roughView = 0, roughRaw = 0;
  for (size_t i = 0; i < view.size(); ++i) {
    ASSERT_TRUE(std::isfinite(view[i])) << i;
    difference += std::abs(view[i] - render[i]);
    total += std::abs(render[i]);
    if (i >= 3 && i % (64 * 3) >= 3) {  // against the pixel to the left
      roughView += std::abs(view[i] - view[i - 3]);
      roughRaw += std::abs(raw[i] - raw[i - 3]);
    }
  }
  EXPECT_LT(difference, 0.01 * total) << "view --denoise and render --denoise of the same samples";
  EXPECT_LT(roughView * 1.5, roughRaw) << "denoised, neighbouring pixels differ less";
}

// A closesthit that loops for ever on the triangle's hits (never on a miss) when `condition` holds.
std::string endlessProgram(const std::string& condition) {
  return R"(struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(payload: Payload, hit: RtHit) {
  var i = 0u;
  loop {
    if (!()" + condition + R"() && i > 3u) { break; }
    i = i + 1u;
    rtAccumulate(vec3f(f32(i & 1u) * 1e-6));
  }
}
fn miss(payload: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(0.1)); }
)";
}

// The GPU watchdog: the process exits 1 soon after --gpu-timeout with one line naming the file and the
// stage (`timeout` kills a process that hangs, failing the test instead of the suite).
TEST_F(Cli, EndlessLoopInAUserStageIsReportedAndTheProcessExits) {
  std::ofstream(path("loop.wgsl")) << endlessProgram("hit.t > 0.0");
  const auto start = std::chrono::steady_clock::now();
  const Result r = run("render triangle --size 32x32 --gpu-timeout 2 --program " + path("loop.wgsl") + " -o " + path("x.png"),
                       "timeout -s KILL 60 ");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  EXPECT_EQ(r.exitCode, 1) << r.output;
  const std::string expected = "rtwave: " + path("loop.wgsl") + ": SHADE round 0 (closesthit or miss) did not finish within 2 s";
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  // At most the "first frame is still running" notice before it, and nothing after it.
  EXPECT_LE(ownLines(r.output), 2u) << r.output;
  EXPECT_EQ(r.output.substr(r.output.rfind("rtwave: ")).rfind(expected, 0), 0u) << r.output;
}

TEST_F(Cli, EndlessLoopInALaterFrameNamesTheFrame) {
  std::ofstream(path("loop.wgsl")) << endlessProgram("hit.t > 0.0 && rtSampleIndex() == 2u");
  const Result r = run("render triangle --size 32x32 --spp 4 --gpu-timeout 2 --program " + path("loop.wgsl") + " -o " + path("x.png"),
                       "timeout -s KILL 60 ");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("loop.wgsl: frame 2"), std::string::npos) << r.output;
}

// The progress line is redrawn at most ~10 times a second, however many samples there are.
TEST_F(Cli, ProgressRedrawsAtMostTenTimesASecond) {
  const auto start = std::chrono::steady_clock::now();
  const Result r = run("render triangle --size 8x8 --spp 3000 -o " + path("x.png"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exitCode, 0) << r.output;
  size_t redraws = 0;
  for (char c : r.output) redraws += c == '\r';
  EXPECT_LE(double(redraws), 10.0 * seconds + 2) << seconds << " s";
}

// Long work says what it is doing within a second (loading, compiling, which stage of which sample),
// and short work says nothing.
TEST_F(Cli, LongRendersShowProgressWithinASecondAndShortOnesStayQuiet) {
  // Big enough that the first frame's passes outlast the quiet second on any host this runs on.
  const Result slow = run("render atrium --size 640x360 --spp 2 -o " + path("a.png"));
  ASSERT_EQ(slow.exitCode, 0) << slow.output;
  EXPECT_NE(slow.output.find("[1 s] "), std::string::npos) << slow.output;
  EXPECT_NE(slow.output.find(" samples"), std::string::npos) << slow.output;
  EXPECT_NE(slow.output.find(" done: "), std::string::npos) << "no stage of the first frame was shown\n" << slow.output;
  const Result bench = run("bench atrium --size 320x180 --warmup 1 --frames 2");
  ASSERT_EQ(bench.exitCode, 0) << bench.output;
  EXPECT_NE(bench.output.find("[1 s] "), std::string::npos) << bench.output;
  EXPECT_NE(bench.output.find("measuring frame 2/2"), std::string::npos) << bench.output;
  const auto start = std::chrono::steady_clock::now();
  const Result quick = run("render triangle --size 8x8 -o " + path("t.png"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(quick.exitCode, 0) << quick.output;
  // Only a run that finished within the quiet second can be held to silence (a loaded host is slower).
  if (seconds < 0.9) {
    EXPECT_EQ(quick.output.find('\r'), std::string::npos) << quick.output;
  }
}

TEST_F(Cli, HelpListsEveryOptionWithItsDefault) {
  const Result r = run("render --help");
  EXPECT_EQ(r.exitCode, 0);
  for (const char* option : {"--program", "--size", "--camera", "--spp", "--max-depth", "--adapter", "--output", "--aov",
                             "--gpu-timeout", "--mode", "--env", "--env-intensity", "--sun", "--sun-angle", "--tonemap",
                             "--exposure", "--aperture", "--focus-distance"})
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
  EXPECT_NE(r.output.find("640x360"), std::string::npos) << "the --size default";
}

// The top-left pixel of the triangle scene misses the triangle: it shows the environment.
const char* kMissPixelScene = "render triangle --program pathtracer --sun off --env 0.5,0.25,0.125 --size 24x16 --spp 2 ";

TEST_F(Cli, PngIsToneMappedAndSrgbEncoded) {
  auto corner = [&](const std::string& options) {
    const Result r = run(std::string(kMissPixelScene) + options + " -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    int w = 0, h = 0, c = 0;
    unsigned char* px = stbi_load(path("x.png").c_str(), &w, &h, &c, 4);
    std::array<int, 3> out{-1, -1, -1};
    if (px != nullptr) out = {px[0], px[1], px[2]};
    stbi_image_free(px);
    return out;
  };
  auto srgb8 = [](double v) {
    v = std::min(1.0, v);
    return int(std::lround(255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055)));
  };
  EXPECT_EQ(corner("--tonemap none"), (std::array<int, 3>{srgb8(0.5), srgb8(0.25), srgb8(0.125)}));
  EXPECT_EQ(corner(""), (std::array<int, 3>{srgb8(0.5), srgb8(0.25), srgb8(0.125)})) << "the default is none";
  EXPECT_EQ(corner("--exposure 1"), (std::array<int, 3>{srgb8(1.0), srgb8(0.5), srgb8(0.25)}));
  EXPECT_EQ(corner("--tonemap reinhard"), (std::array<int, 3>{srgb8(0.5 / 1.5), srgb8(0.25 / 1.25), srgb8(0.125 / 1.125)}));
}

TEST_F(Cli, PfmAndExrHoldLinearRadianceUntouchedByTheDisplayOptions) {
  const std::string options = std::string(kMissPixelScene) + "--tonemap agx --exposure 3 -o ";
  ASSERT_EQ(run(options + path("x.pfm")).exitCode, 0);
  const Result r = run(options + path("x.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> pfm = readPfm(path("x.pfm"), w, h);
  ASSERT_EQ(pfm.size(), size_t(24 * 16 * 3));
  EXPECT_EQ(pfm[0], 0.5f);
  EXPECT_EQ(pfm[1], 0.25f);
  EXPECT_EQ(pfm[2], 0.125f);
  Imf::RgbaInputFile exr(path("x.exr").c_str());
  const Imath::Box2i window = exr.dataWindow();
  ASSERT_EQ(window.max.x - window.min.x + 1, 24);
  ASSERT_EQ(window.max.y - window.min.y + 1, 16);
  std::vector<Imf::Rgba> pixels(24 * 16);
  exr.setFrameBuffer(pixels.data() - window.min.x - window.min.y * 24, 1, 24);
  exr.readPixels(window.min.y, window.max.y);
  EXPECT_EQ(float(pixels[0].r), 0.5f);
  EXPECT_EQ(float(pixels[0].g), 0.25f);
  EXPECT_EQ(float(pixels[0].b), 0.125f);
  // The whole image agrees with the PFM (half precision aside: RgbaInputFile reads halves).
  for (size_t i = 0; i < pixels.size(); ++i)
    ASSERT_NEAR(float(pixels[i].g), pfm[i * 3 + 1], 1e-3f * std::max(1.0f, pfm[i * 3 + 1])) << "pixel " << i;
}

// A flat (not run-length encoded) Radiance HDR file of one colour.
void writeHdr(const std::string& file, int w, int h, float r, float g, float b) {
  std::ofstream out(file, std::ios::binary);
  out << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " << h << " +X " << w << "\n";
  const float m = std::max({r, g, b});
  int e = 0;
  const float scale = std::frexp(m, &e) * 256.0f / m;
  const unsigned char rgbe[4] = {(unsigned char)(r * scale), (unsigned char)(g * scale), (unsigned char)(b * scale),
                                 (unsigned char)(e + 128)};
  for (int i = 0; i < w * h; ++i) out.write(reinterpret_cast<const char*>(rgbe), 4);
}

TEST_F(Cli, HdrEnvironmentIsWhatMissingRaysSee) {
  writeHdr(path("sky.hdr"), 32, 16, 0.5f, 0.25f, 2.0f);  // exactly representable in RGBE
  const Result r = run("render triangle --program pathtracer --sun off --env " + path("sky.hdr") +
                       " --env-intensity 3 --size 24x16 -o " + path("x.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> pfm = readPfm(path("x.pfm"), w, h);
  ASSERT_FALSE(pfm.empty());
  EXPECT_FLOAT_EQ(pfm[0], 1.5f);
  EXPECT_FLOAT_EQ(pfm[1], 0.75f);
  EXPECT_FLOAT_EQ(pfm[2], 6.0f);
  const Result notHdr = run("render triangle --env " + path("x.pfm") + " --size 8x8 -o " + path("y.png"));
  EXPECT_NE(notHdr.exitCode, 0);
  EXPECT_NE(notHdr.output.find("not a Radiance HDR"), std::string::npos) << notHdr.output;
}

TEST_F(Cli, WithoutLightsThePathTracerRendersBlack) {
  const Result r = run("render atrium --sun off --env 0,0,0 --size 32x18 --spp 2 -o " + path("x.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> pfm = readPfm(path("x.pfm"), w, h);
  ASSERT_EQ(pfm.size(), size_t(32 * 18 * 3));
  for (float v : pfm) ASSERT_EQ(v, 0.0f);
  // The sun alone lights it.
  ASSERT_EQ(run("render atrium --env 0,0,0 --size 32x18 --spp 2 -o " + path("sun.pfm")).exitCode, 0);
  double sum = 0;
  for (float v : readPfm(path("sun.pfm"), w, h)) sum += v;
  EXPECT_GT(sum, 1.0);
}

// The first bytes of each format rtwave writes.
bool hasSignature(const std::string& file, const std::string& kind) {
  const std::string bytes = readAll(file).substr(0, 8);
  if (kind == "png") return bytes == std::string("\x89PNG\r\n\x1a\n", 8);
  if (kind == "jpg") return bytes.substr(0, 3) == "\xFF\xD8\xFF";
  if (kind == "pfm") return bytes.substr(0, 3) == "PF\n";
  if (kind == "exr") return bytes.substr(0, 4) == "\x76\x2f\x31\x01";
  return false;
}

TEST_F(Cli, OutputsAreWhatTheirExtensionSays) {
  for (const char* name : {"x.png", "x.jpg", "x.jpeg", "x.JPG", "x.pfm", "x.exr"}) {
    const Result r = run("render triangle --size 8x8 -o " + path(name));
    ASSERT_EQ(r.exitCode, 0) << name << "\n" << r.output;
    std::string ext = fs::path(name).extension().string().substr(1);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_TRUE(hasSignature(path(name), ext == "jpeg" ? "jpg" : ext)) << name;
  }
  for (const char* name : {"x.bmp", "noext", "x.png.txt", "x.tga"}) {
    const Result r = run("render triangle --size 8x8 -o " + path(name));
    EXPECT_EQ(r.exitCode, 2) << name << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find(".png or .jpg"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(path(name))) << name;
  }
}

// An AOV over the binding limit is written tile by tile like a render: 4096x2304 depth floats are
// 151 MB against lavapipe's 128 MiB binding.
TEST_F(Cli, LargeAovsAreTiledAndEveryPixelIsWritten) {
  const Result r = run("render triangle --aov depth --size 4096x2304 -o " + path("depth.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> depth = readPfm(path("depth.pfm"), w, h, 1);
  ASSERT_EQ(depth.size(), size_t(4096) * 2304);
  size_t nan = 0, hits = 0;
  for (float d : depth) {
    nan += std::isnan(d);  // the AOV buffer is poisoned with NaN before the frame
    hits += std::isfinite(d);
  }
  EXPECT_EQ(nan, 0u);
  EXPECT_GT(hits, depth.size() / 10);
}

TEST_F(Cli, CameraIsOneArgumentOfCommasOrSpacesAndTheSceneMayFollowIt) {
  const Result a = run("render --camera 0,0.5,3,0,0.5,0,40 triangle --size 24x16 -o " + path("a.pfm"));
  ASSERT_EQ(a.exitCode, 0) << a.output;
  const Result b = run("render triangle --camera \"0 0.5 3 0 0.5 0 40\" --size 24x16 -o " + path("b.pfm"));
  ASSERT_EQ(b.exitCode, 0) << b.output;
  const Result c = run("render triangle --camera \"0, 0.5, 3, 0, 0.5, 0, 0, 1, 0, 40\" --size 24x16 -o " + path("c.pfm"));
  ASSERT_EQ(c.exitCode, 0) << c.output;
  const Result d = run("render triangle --camera=-0.5,0.5,3,0,0.5,0,40 --size 24x16 -o " + path("d.pfm"));
  ASSERT_EQ(d.exitCode, 0) << d.output;
  EXPECT_EQ(readAll(path("a.pfm")), readAll(path("b.pfm")));
  EXPECT_EQ(readAll(path("a.pfm")), readAll(path("c.pfm")));
  EXPECT_NE(readAll(path("a.pfm")), readAll(path("d.pfm")));
  const Result e = run("render triangle --size 24x16 -o " + path("e.pfm"));
  EXPECT_NE(readAll(path("a.pfm")), readAll(path("e.pfm"))) << "--camera was ignored";
  for (const char* bad : {"\"0 0.5 3 0 0.5 0\"", "0,0,3,0,0,0,0", "0,0,3,0,0,3,40", "0,0,3,x,0,0,40", "0,0,3,0,0,0,0,0,1,40"}) {
    const Result r = run(std::string("render triangle --camera ") + bad + " -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 2) << bad << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << bad << "\n" << r.output;
  }
}

TEST_F(Cli, HelpShowsPlaceholdersNotTypes) {
  for (const char* command : {"render --help", "bench --help", "view --help", "info --help"}) {
    const Result r = run(command);
    EXPECT_EQ(r.exitCode, 0) << command;
    for (const char* noise : {"UINT", "FLOAT", "INT in", "TEXT"}) EXPECT_EQ(r.output.find(noise), std::string::npos) << command << ": " << noise << "\n" << r.output;
  }
  EXPECT_NE(run("render --help").output.find("--max-depth D "), std::string::npos);
}

TEST_F(Cli, AnAdapterChosenByTheEnvironmentIsNamedAsSuch) {
  const Result r = run("info", "RTWAVE_ADAPTER=no-such-adapter ");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("$RTWAVE_ADAPTER"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("--adapter"), std::string::npos) << r.output;
}

TEST_F(Cli, ViewScreenshotIsWhatItsExtensionSays) {
  for (const char* name : {"s.jpg", "s.pfm"}) {
    const std::string command = "xvfb-run -a " + std::string(RTWAVE_CLI) + " view triangle --size 32x24 --frames 2 --screenshot " +
                                path(name) + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << name;
    EXPECT_TRUE(hasSignature(path(name), fs::path(name).extension().string().substr(1))) << name;
  }
  const Result r = run("view triangle --frames 1 --screenshot " + path("s.gif"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_EQ(ownLines(r.output), 1u) << r.output;
}

// Renders `common` with each of two option sets into files `outA` and `outB` and expects the same
// bytes.
void expectSameRender(const std::string& common, const std::string& a, const std::string& b, const std::string& outA,
                      const std::string& outB) {
  const Result ra = run(common + " " + a + " -o " + outA);
  ASSERT_EQ(ra.exitCode, 0) << ra.output;
  const Result rb = run(common + " " + b + " -o " + outB);
  ASSERT_EQ(rb.exitCode, 0) << rb.output;
  EXPECT_EQ(readAll(outA), readAll(outB)) << a << " vs " << b;
}

// Bounces in every round, from a small program of the tests' own (the built-in path tracer's full
// BSDF takes lavapipe over a minute to compile as a megakernel).
TEST_F(Cli, WavefrontAndMegakernelModesRenderTheSameMultiBounceImage) {
  const std::string program = std::string(RTWAVE_SOURCE_DIR) + "/tests/cli/programs/diffuse_bounces.wgsl";
  expectSameRender("render atrium --size 32x18 --spp 2 --program " + program, "--mode wavefront", "--mode megakernel",
                   path("w.pfm"), path("m.pfm"));
}

// The two TLAS builders make different trees over the same instances; the tie rule makes the closest
// hit independent of the order a traversal meets triangles in, so the image is the same to the bit.
TEST_F(Cli, BothTlasBuildersRenderTheSameImage) {
  expectSameRender("render atrium --size 32x18 --spp 2 --max-depth 4", "--tlas ploc", "--tlas lbvh", path("p.pfm"), path("l.pfm"));
  EXPECT_NE(run("render triangle --tlas bvh -o " + path("x.png")).exitCode, 0);
}

TEST_F(Cli, LightingOptionsAreChecked) {
  for (const char* bad : {"--env 1,2", "--env " "/nonexistent.hdr", "--sun 0,0,0", "--sun 1,1", "--env -1,0,0"}) {
    const Result r = run(std::string("render triangle --size 8x8 ") + bad + " -o " + path("x.png"));
    EXPECT_NE(r.exitCode, 0) << bad;
    EXPECT_EQ(ownLines(r.output), 1u) << bad << ": " << r.output;
  }
}

}  // namespace
}  // namespace rtwave
