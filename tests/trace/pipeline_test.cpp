// The wavefront pipeline's contracts: overflow counted, exact accumulation of several rays of one
// pixel, maxDepth bounding the rounds, user bindings in SHADE, identity resolve, determinism, tiles,
// and compiler messages located in the user's file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/shader.h"
#include "gpu/test_device.h"
#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "programs/builtin_programs.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {
namespace {

struct Fixture {
  gpu::Device device = test::makeTestDevice();
  Scene scene;
  SceneAccel accel;
  std::unique_ptr<GpuScene> gpuScene;

  explicit Fixture(const std::string& sceneName = "triangle") : scene(loadScene(sceneName)), accel(buildSceneAccel(scene)) {
    gpuScene = std::make_unique<GpuScene>(device, scene, accel);
  }

  std::vector<float> render(const std::string& source, uint32_t maxDepth, RenderTargetDesc target, FrameStats* stats = nullptr,
                            const std::function<void(Renderer&)>& bind = {}) {
    ProgramDesc desc;
    desc.source = source;
    desc.file = "test.wgsl";
    desc.maxDepth = maxDepth;
    WavefrontProgram program(device, desc);
    Renderer renderer(device, program, *gpuScene, target);
    if (bind) bind(renderer);
    renderer.renderFrame(scene.camera);
    std::vector<float> image = renderer.readImage();
    if (stats) *stats = renderer.readStats();
    device.throwIfError();
    return image;
  }
};

// Quantisation of one rtAccumulate (RT_FIXED_SCALE = 2^24).
double fixedPoint(float v) { return std::nearbyint(double(v) * 16777216.0) / 16777216.0; }

TEST(Pipeline, RaysThatWouldOverflowAreCounted) {
  Fixture f;
  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() {
  for (var i = 0u; i < 3u; i++) { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
}
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0)); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(1.0)); }
)";
  FrameStats stats;
  const uint32_t w = 32, h = 16;
  const auto image = f.render(program, 1, {w, h, 2, 0}, &stats);
  // Three rays per pixel into two slots per pixel: one per pixel overflows, none is lost silently.
  EXPECT_EQ(stats.primary + stats.overflowed, 3u * w * h);
  EXPECT_EQ(stats.overflowed, uint64_t(w) * h);
  EXPECT_EQ(stats.traced, 2u * w * h);
  double total = 0;
  for (size_t i = 0; i < size_t(w) * h; ++i) total += image[i * 4];
  EXPECT_DOUBLE_EQ(total, 2.0 * w * h) << "every traced ray accumulated once";
}

TEST(Pipeline, SeveralRaysOfOnePixelSumExactly) {
  Fixture f;
  // Eight rays per pixel shade in the same SHADE pass, each adding a value that is not a power of two.
  const char* program = R"(
struct Payload { k: u32 }
fn raygen() {
  for (var i = 0u; i < 8u; i++) { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(i)); }
}
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(0.1, 1.0 / 3.0, -0.7) * f32(p.k + 1u)); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(0.1, 1.0 / 3.0, -0.7) * f32(p.k + 1u)); }
)";
  const uint32_t w = 16, h = 16;
  FrameStats stats;
  const auto image = f.render(program, 1, {w, h, 8, 0}, &stats);
  EXPECT_EQ(stats.overflowed, 0u);
  const float base[3] = {0.1f, 1.0f / 3.0f, -0.7f};
  for (int c = 0; c < 3; ++c) {
    double want = 0;  // the exact sum of the eight quantised contributions
    for (int k = 1; k <= 8; ++k) want += fixedPoint(base[c] * float(k));
    for (size_t i = 0; i < size_t(w) * h; ++i)
      ASSERT_EQ(double(image[i * 4 + c]), double(float(want))) << "pixel " << i << " channel " << c;
  }
}

TEST(Pipeline, AccumulationIsExactOverAWideRange) {
  Fixture f;
  // Per pixel, eight rays in any order: red 2^39 + 3 - (2^39 - 2^20) (a float sum in that order loses
  // the 3),
  // green eight steps below the old 2^-16 resolution, blue eight values beyond the per-call limit.
  const char* program = R"(
struct Payload { k: u32 }
fn raygen() {
  for (var i = 0u; i < 8u; i++) { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(i)); }
}
fn value(k: u32) -> vec3f {
  var r = 0.0;
  if (k == 0u) { r = 549755813888.0; }
  if (k == 1u) { r = 3.0; }
  if (k == 2u) { r = -549754765312.0; }  // -(2^39 - 2^20)
  return vec3f(r, 1e-6, 1e30);
}
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(value(p.k)); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(value(p.k)); }
)";
  const uint32_t w = 16, h = 16;
  FrameStats stats;
  const auto image = f.render(program, 1, {w, h, 8, 0}, &stats);
  ASSERT_EQ(stats.overflowed, 0u);
  const double perCallLimit = 1099511627776.0 - 65536.0;  // 2^40 - 2^16
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    ASSERT_EQ(image[i * 4 + 0], 1048579.0f) << "pixel " << i;  // 2^20 + 3
    ASSERT_EQ(double(image[i * 4 + 1]), double(float(8 * fixedPoint(1e-6f)))) << "pixel " << i;
    ASSERT_EQ(double(image[i * 4 + 2]), 8 * perCallLimit) << "pixel " << i;
  }
}

TEST(Pipeline, MaxDepthBoundsTheRounds) {
  Fixture f;
  // Every ray emits a continuation: only maxDepth rounds run.
  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0)); rtEmitRay(rtRay(hit.position, -hit.rayDirection), p); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(1.0)); rtEmitRay(rtRay(ray.origin, ray.direction), p); }
)";
  for (uint32_t depth : {1u, 3u}) {
    FrameStats stats;
    const uint32_t w = 16, h = 8;
    const auto image = f.render(program, depth, {w, h, 2, 0}, &stats);
    EXPECT_EQ(stats.traced, uint64_t(w) * h * depth) << "maxDepth " << depth;
    EXPECT_EQ(stats.pastMaxDepth, uint64_t(w) * h) << "maxDepth " << depth;
    for (size_t i = 0; i < size_t(w) * h; ++i) ASSERT_EQ(image[i * 4], float(depth)) << "pixel " << i;
  }
}

TEST(Pipeline, UserGroup3BindingIsReadableInShade) {
  Fixture f;
  const char* program = R"(
struct Payload { unused: u32 }
struct Tint { color: vec4f }
@group(3) @binding(0) var<uniform> tint: Tint;
@group(3) @binding(1) var<storage, read> scale: array<f32>;
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(tint.color.rgb * scale[0]); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(tint.color.rgb * scale[1]); }
)";
  gpu::Buffer tint = gpu::Buffer::create(f.device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "tint");
  gpu::Buffer scale = gpu::Buffer::create(f.device, 8, WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst, "scale");
  const float color[4] = {0.25f, 0.5f, 0.75f, 1.0f}, scales[2] = {2.0f, 1.0f};
  gpu::uploadArray<float>(f.device, tint, color);
  gpu::uploadArray<float>(f.device, scale, scales);
  const uint32_t w = 64, h = 36;
  const auto image = f.render(program, 1, {w, h, 1, 0}, nullptr, [&](Renderer& r) {
    r.setUserBuffer(0, tint.get());
    r.setUserBuffer(1, scale.get());
  });
  // The centre pixel sees the triangle (scale 2), the corner misses it (scale 1).
  const size_t centre = (h / 2) * w + w / 2, corner = 0;
  EXPECT_EQ(image[centre * 4 + 0], 0.5f);
  EXPECT_EQ(image[centre * 4 + 2], 1.5f);
  EXPECT_EQ(image[corner * 4 + 0], 0.25f);
  EXPECT_EQ(image[corner * 4 + 1], 0.5f);
}

TEST(Pipeline, IdentityResolvePassesRadianceThrough) {
  Fixture f;
  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() {
  let id = rtLaunchId();
  rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(id.x + 1000u * id.y));
}
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(f32(p.unused % 1000u) / 64.0, f32(p.unused / 1000u) / 64.0, 3.25)); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(f32(p.unused % 1000u) / 64.0, f32(p.unused / 1000u) / 64.0, 3.25)); }
)";
  const uint32_t w = 40, h = 30;
  const auto image = f.render(program, 1, {w, h, 1, 0});
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const float* p = &image[(size_t(y) * w + x) * 4];
      ASSERT_EQ(p[0], float(x) / 64.0f) << x << "," << y;
      ASSERT_EQ(p[1], float(y) / 64.0f) << x << "," << y;
      ASSERT_EQ(p[2], 3.25f);
      ASSERT_EQ(p[3], 1.0f) << "identity resolve: alpha 1";
    }
}

// A shading program over the atrium, with shadow rays and a second bounce.
constexpr const char* kShadingProgram = R"(
struct Payload { throughput: vec3f, kind: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(vec3f(1.0), 0u)); }
fn closesthit(p: Payload, hit: RtHit) {
  if (p.kind == 1u) { return; }  // shadow ray blocked
  let n = select(-hit.normal, hit.normal, hit.frontFace);
  let albedo = rtBaseColor(hit).rgb;
  rtAccumulate(p.throughput * albedo * rtAmbient());
  var shadow = rtRay(hit.position + n * 1e-3, rtSunDirection());
  shadow.flags = RT_FLAG_TERMINATE_ON_FIRST_HIT;
  rtEmitRay(shadow, Payload(p.throughput * albedo * max(dot(n, rtSunDirection()), 0.0) * rtSunColor(), 1u));
}
fn miss(p: Payload, ray: RtRayDesc) {
  if (p.kind == 1u) { rtAccumulate(p.throughput); } else { rtAccumulate(p.throughput * rtAmbient()); }
}
fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f {
  let mapped = radiance / (1.0 + radiance);
  return vec4f(pow(mapped, vec3f(1.0 / 2.2)), 1.0);
}
)";

TEST(Pipeline, TheSameFrameRendersBitIdenticallyTwice) {
  Fixture f("atrium");
  const RenderTargetDesc target{96, 54, 2, 0};
  FrameStats stats;
  const auto a = f.render(kShadingProgram, 2, target, &stats);
  const auto b = f.render(kShadingProgram, 2, target);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0);
  EXPECT_GT(stats.shadow, 0u);
  EXPECT_EQ(stats.overflowed, 0u);
}

TEST(Pipeline, TilesRenderTheSameImage) {
  Fixture f("atrium");
  const auto whole = f.render(kShadingProgram, 2, {96, 54, 2, 0});
  // A binding limit of 64 KiB forces ray buffers of 256 pixels: 21 tiles in one submit.
  ProgramDesc desc{kShadingProgram, "test.wgsl", 2, true};
  WavefrontProgram program(f.device, desc);
  Renderer tiled(f.device, program, *f.gpuScene, {96, 54, 2, 64 * 1024});
  EXPECT_GT(tiled.tileCount(), 1u);
  tiled.renderFrame(f.scene.camera);
  const auto pieces = tiled.readImage();
  EXPECT_EQ(std::memcmp(whole.data(), pieces.data(), whole.size() * 4), 0);
  // The same from a bound on the ray state instead of the bindings.
  RenderTargetDesc bounded{96, 54, 2, 0, 200 * 1024};
  Renderer small(f.device, program, *f.gpuScene, bounded);
  EXPECT_GT(small.tileCount(), 1u);
  EXPECT_LE(small.rayStateBytes(), bounded.maxRayStateBytes);
  small.renderFrame(f.scene.camera);
  const auto bits = small.readImage();
  EXPECT_EQ(std::memcmp(whole.data(), bits.data(), whole.size() * 4), 0);
}

// A 1080p frame keeps its rays and payloads within the default bound.
TEST(Pipeline, RayStateAt1080pStaysWithinTheDefaultBound) {
  Fixture f("triangle");
  WavefrontProgram program(f.device, ProgramDesc{kShadingProgram, "test.wgsl", 2, true});
  Renderer r(f.device, program, *f.gpuScene, {1920, 1080});
  EXPECT_LE(r.rayStateBytes(), kDefaultRayStateBytes);
  EXPECT_GT(r.rayStateBytes(), kDefaultRayStateBytes * 3 / 4);  // the bound is used, not wasted
  EXPECT_GE(uint64_t(r.tilePixels()) * r.tileCount(), 1920u * 1080u);
  Renderer unbounded(f.device, program, *f.gpuScene, {1920, 1080, 2, 0, 0});
  EXPECT_LT(unbounded.tileCount(), r.tileCount());
  // A bound below one tile of 64 pixels is refused, naming it.
  try {
    Renderer tiny(f.device, program, *f.gpuScene, {1920, 1080, 2, 0, 4096});
    ADD_FAILURE() << "a 4096-byte ray-state bound was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ray-state bound of 4096 bytes"), std::string::npos) << e.what();
  }
}

// 21 tiles x (GENERATE + 64 rounds of 3 + RESOLVE) = 4075 passes, more than a query set's 4096
// timestamps hold: the frame still renders, timing the first kMaxTimedPasses passes.
TEST(Pipeline, FramesWithMorePassesThanAQuerySetHoldsRender) {
  Fixture f("atrium");
  ProgramDesc desc{kShadingProgram, "test.wgsl", 64, true};
  WavefrontProgram program(f.device, desc);
  Renderer r(f.device, program, *f.gpuScene, {96, 54, 2, 64 * 1024});
  ASSERT_GT(r.passNames().size(), gpu::kMaxTimedPasses);
  r.renderFrame(f.scene.camera);
  const auto image = r.readImage();
  f.device.throwIfError();
  if (!r.timer().enabled()) GTEST_SKIP() << "timestamp-query is not available on this adapter";
  EXPECT_EQ(r.timer().maxPasses(), gpu::kMaxTimedPasses);
  const std::optional<gpu::PassTimings> t = r.timer().flush();
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->microseconds.size(), gpu::kMaxTimedPasses);
}

// A buffer bound per pixel is sliced per tile: every pixel writes its own row-major index through
// rtTilePixelIndex(), into a poisoned buffer, across 21 tiles.
TEST(Pipeline, PerPixelUserBuffersAreSlicedPerTile) {
  Fixture f;
  const char* program = R"(
struct Payload { unused: u32 }
@group(3) @binding(0) var<storage, read_write> perPixel: array<vec4u>;
fn mark() {
  let id = rtLaunchId();
  perPixel[rtTilePixelIndex()] = vec4u(id.y * rtLaunchSize().x + id.x, id.x, id.y, 7u);
}
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { mark(); }
fn miss(p: Payload, ray: RtRayDesc) { mark(); }
)";
  WavefrontProgram prog(f.device, ProgramDesc{program, "test.wgsl", 1, true});
  const uint32_t w = 96, h = 54;
  Renderer r(f.device, prog, *f.gpuScene, {w, h, 2, 64 * 1024});
  ASSERT_GT(r.tileCount(), 1u);
  gpu::Buffer out = gpu::Buffer::create(f.device, uint64_t(w) * h * 16, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst,
                                        "per pixel");
  gpu::fillWords(f.device, out, 0xDEADBEEFu);
  r.setUserBufferPerPixel(0, out.get(), 16);
  r.renderFrame(f.scene.camera);
  r.waitFrame();
  const std::vector<uint32_t> words = gpu::readArray<uint32_t>(f.device, out, size_t(w) * h * 4);
  f.device.throwIfError();
  for (uint32_t i = 0; i < w * h; ++i) {
    ASSERT_EQ(words[4 * i], i) << "pixel " << i;
    ASSERT_EQ(words[4 * i + 1], i % w) << "pixel " << i;
    ASSERT_EQ(words[4 * i + 3], 7u) << "pixel " << i;
  }
}

TEST(Pipeline, SamplesAccumulateAcrossFrames) {
  Fixture f;
  const char* program = R"(
struct Payload { unused: u32 }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(f32(rtSampleIndex()))); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(f32(rtSampleIndex()))); }
)";
  ProgramDesc desc{program, "test.wgsl", 1, true};
  WavefrontProgram prog(f.device, desc);
  Renderer r(f.device, prog, *f.gpuScene, {8, 8, 1, 0});
  for (int s = 0; s < 4; ++s) r.renderFrame(f.scene.camera);
  EXPECT_EQ(r.readImage()[0], (0.0f + 1 + 2 + 3) / 4) << "the mean of samples 0..3";
  r.resetAccumulation();
  r.renderFrame(f.scene.camera);
  EXPECT_EQ(r.readImage()[0], 0.0f);
}

TEST(Pipeline, SyntaxErrorReportsTheLineInTheUsersFile) {
  Fixture f;
  const char* program =
      "struct Payload { unused: u32 }\n"                                            // 1
      "fn raygen() {\n"                                                             // 2
      "  rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u));\n"                 // 3
      "}\n"                                                                         // 4
      "fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0)); }\n"       // 5
      "fn miss(p: Payload, ray: RtRayDesc) {\n"                                     // 6
      "  rtAccumulate(vec3f(1.0) +* 2.0);\n"                                        // 7
      "}\n";
  ProgramDesc desc{program, "user.wgsl", 1, true};
  try {
    WavefrontProgram prog(f.device, desc);
    FAIL() << "expected a ShaderError";
  } catch (const gpu::ShaderError& e) {
    ASSERT_FALSE(e.messages().empty());
    EXPECT_EQ(e.messages()[0].file, "user.wgsl");
    EXPECT_EQ(e.messages()[0].line, 7u) << e.what();
    EXPECT_NE(std::string(e.what()).find("user.wgsl:7:"), std::string::npos) << e.what();
  }
}

// A program whose line 2 is `declaration`, the rest a valid program.
std::string programWithLine2(const std::string& declaration) {
  return "struct Payload { unused: u32 }\n" + declaration +
         "\n"
         "fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }\n"
         "fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0)); }\n"
         "fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(0.5)); }\n";
}

// Bindings over the device's limits and names that collide with rtwave's are compile errors located
// in the user's file (the Dawn error would name rtwave's generated module, or no line at all).
TEST(Pipeline, BindingsOverTheLimitsAndReservedNamesPointAtTheUsersLine) {
  Fixture f;
  const WGPULimits& limits = f.device.limits();
  std::string fourStorage;  // one more than the device leaves the user
  const uint32_t allowed = limits.maxStorageBuffersPerShaderStage - 7;
  for (uint32_t i = 0; i <= allowed; ++i)
    fourStorage += "@group(3) @binding(" + std::to_string(i) + ") var<storage, read> s" + std::to_string(i) + ": vec4f; ";
  const std::pair<std::string, std::string> cases[] = {
      {"@group(3) @binding(" + std::to_string(limits.maxBindingsPerBindGroup) + ") var<uniform> u: vec4f;",
       "maxBindingsPerBindGroup"},
      {"@group(4) @binding(0) var<uniform> u: vec4f;", "maxBindGroups"},
      {"@group(1) @binding(0) var<uniform> u: vec4f;", "@group(1) is rtwave's"},
      {"@group(3) @binding(0) var<uniform> u: vec4f; @group(3) @binding(0) var<uniform> v: vec4f;", "declared twice"},
      {fourStorage, "maxStorageBuffersPerShaderStage"},
      {"fn rtAccumulate(x: vec3f) {}", "\"rtAccumulate\" is declared by rtwave"},
      {"struct RtHit { t: f32 }", "\"RtHit\" is declared by rtwave"},
  };
  for (const auto& [line2, expect] : cases) {
    SCOPED_TRACE(line2);
    try {
      WavefrontProgram prog(f.device, ProgramDesc{programWithLine2(line2), "user.wgsl", 1, true});
      ADD_FAILURE() << "compiled";
    } catch (const gpu::ShaderError& e) {
      ASSERT_EQ(e.messages().size(), 1u) << e.what();
      EXPECT_EQ(e.messages()[0].file, "user.wgsl");
      EXPECT_EQ(e.messages()[0].line, 2u) << e.what();
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
}

// A payload over kMaxPayloadBytes is refused before the (slow) compilation of the stages.
TEST(Pipeline, OversizedPayloadsAreRefusedNamingTheLimit) {
  Fixture f;
  const std::string program = "\nstruct Payload { data: array<vec4f, 40> }\n"
                              "fn raygen() { var p: Payload; rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), p); }\n"
                              "fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(p.data[3].rgb); }\n"
                              "fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(p.data[1].rgb); }\n";
  try {
    WavefrontProgram prog(f.device, ProgramDesc{program, "big.wgsl", 1, true});
    FAIL() << "compiled";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.wgsl:2: struct Payload takes about 640 bytes per ray, over rtwave's limit of " +
                                         std::to_string(kMaxPayloadBytes)),
              std::string::npos)
        << e.what();
  }
}

TEST(Pipeline, MissingStagesAreNamed) {
  Fixture f;
  ProgramDesc desc{"struct Payload { x: u32 }\nfn raygen() {}\nfn miss(p: Payload, r: RtRayDesc) {}\n", "user.wgsl", 1, true};
  try {
    WavefrontProgram prog(f.device, desc);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("closesthit"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

// On an adapter that offers only WebGPU's defaults (8 storage buffers per stage, 128 MiB per binding,
// 256 MiB per buffer) 1080p and 4K frames render, tiled, with a user storage buffer in group 3.
TEST(Pipeline, FullHdAnd4KRenderOnDefaultLimits) {
  gpu::DeviceOptions options = test::testDeviceOptions();
  options.defaultLimitsOnly = true;
  gpu::Device device = gpu::Device::create(options);
  ASSERT_EQ(device.limits().maxStorageBuffersPerShaderStage, 8u);
  const Scene scene = loadScene("triangle");
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  const char* program = R"(
struct Payload { unused: u32 }
@group(3) @binding(0) var<storage, read> value: array<f32>;
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(value[0])); }
fn miss(p: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(0.0)); }
)";
  WavefrontProgram prog(device, {program, "test.wgsl", 1, true});
  gpu::Buffer value = gpu::Buffer::create(device, 4, WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst, "value");
  const float one[1] = {1.0f};
  gpu::uploadArray<float>(device, value, one);
  for (auto [w, h] : {std::pair{1920u, 1080u}, std::pair{3840u, 2160u}}) {
    Renderer r(device, prog, gpuScene, {w, h});
    EXPECT_LE(uint64_t(r.rayCapacity()) * 2 * kRayStateBytes, device.limits().maxStorageBufferBindingSize);
    r.setUserBuffer(0, value.get());
    r.renderFrame(scene.camera);
    const auto image = r.readImage();
    const FrameStats stats = r.readStats();
    EXPECT_GT(r.tileCount(), 1u) << w << "x" << h;
    EXPECT_EQ(stats.primary, uint64_t(w) * h);
    EXPECT_EQ(stats.overflowed, 0u);
    EXPECT_EQ(image[(size_t(h / 2) * w + w / 2) * 4], 1.0f) << "the centre pixel sees the triangle";
    EXPECT_EQ(image[0], 0.0f) << "the corner misses it";
    device.throwIfError();
  }
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

std::vector<float> renderInMode(Fixture& f, const std::string& source, uint32_t maxDepth, ExecutionMode mode,
                                FrameStats* stats) {
  ProgramDesc desc{source, "test.wgsl", maxDepth, true, mode};
  WavefrontProgram program(f.device, desc);
  Renderer renderer(f.device, program, *f.gpuScene, {128, 72});
  renderer.renderFrame(f.scene.camera);
  *stats = renderer.readStats();
  return renderer.readImage();
}

// The megakernel runs the same user stages: with exact, order-independent accumulation a
// deterministic program gives the same bits in both modes.
TEST(Megakernel, TriangleRendersBitIdenticallyInBothModes) {
  Fixture f("triangle");
  const std::string source(findBuiltinProgram("triangle")->source);
  FrameStats a, b;
  const auto wave = renderInMode(f, source, 1, ExecutionMode::Wavefront, &a);
  const auto mega = renderInMode(f, source, 1, ExecutionMode::Megakernel, &b);
  EXPECT_EQ(std::memcmp(wave.data(), mega.data(), wave.size() * 4), 0);
  EXPECT_EQ(a.traced, b.traced);
}

TEST(Megakernel, SponzaWithShadowsAndABounceMatchesTheWavefront) {
  Fixture f("atrium");
  const auto builtin = findBuiltinProgram("sponza");
  const std::string source(builtin->source);
  FrameStats a, b;
  const auto wave = renderInMode(f, source, 0, ExecutionMode::Wavefront, &a);
  const auto mega = renderInMode(f, source, 0, ExecutionMode::Megakernel, &b);
  EXPECT_EQ(std::memcmp(wave.data(), mega.data(), wave.size() * 4), 0);
  EXPECT_EQ(a.primary, b.primary);
  EXPECT_EQ(a.secondary, b.secondary);
  EXPECT_EQ(a.shadow, b.shadow);
  EXPECT_EQ(a.traced, b.traced);
  EXPECT_EQ(b.overflowed, 0u);
}

}  // namespace
}  // namespace rtwave
