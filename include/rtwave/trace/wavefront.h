// The wavefront ray-tracing pipeline (SPEC §4): a program built from the user's WGSL stages, and a
// renderer that records  GENERATE -> (PREP -> TRACE -> SHADE) x maxDepth -> RESOLVE  in one submit per
// frame, with the bounce loop driven by the GPU (PREP turns live ray counts into indirect dispatches;
// the CPU never reads a count back during a frame).
//
// Bind groups: 0 per-pass parameters (dynamic-offset uniform ring) and ray state; 1 the scene
// (GpuScene); 2 the indirect arguments, bound only by PREP so no dispatch that consumes them as
// INDIRECT has them bound writable; 3 the user's bindings.
#pragma once

#include <cstdint>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/timestamps.h"
#include "rtwave/camera.h"
#include "rtwave/trace/gpu_scene.h"
#include "rtwave/trace/pixel_sums.h"

namespace rtwave {

// Mirrors struct RtParams in wavefront.wgsl.
struct WavefrontParams {
  uint32_t launchSize[2], tileFirst, tilePixels;
  uint32_t bounce, current, rayCapacity, maxDepth;
  uint32_t sampleIndex, samples, sampler;
  float fireflyClamp;
  float cameraEye[3], cameraTanHalfFov;
  float cameraForward[3], cameraAspect;
  float cameraRight[3], cameraLensRadius;
  float cameraUp[3], cameraFocusDistance;
  uint32_t lightSampler, pad[3];
};
static_assert(sizeof(WavefrontParams) == 128);

// struct RtRayState: a ray and, after TRACE, its hit, in one 64-byte line. (A 48-byte ray with the hit
// kept apart, 112 instead of 128 bytes per slot, traced 6% slower on lavapipe, the ray and its hit in
// two lines; on a GPU it would touch as many 32-byte sectors. BENCHMARKS.md.)
inline constexpr uint32_t kRayStateBytes = 64;
// Ray state a renderer keeps by default (rays, their sort orders and payloads): a frame whose rays
// would need more is traced in tiles. 128 MB holds 320k pixels of the path tracer's rays (400 bytes each).
inline constexpr uint64_t kDefaultRayStateBytes = 128'000'000;
inline constexpr uint32_t kFrameWordsPerPixel = 16; // RT_FRAME_WORDS
inline constexpr uint32_t kFrameOutputWord = 9;     // RT_FRAME_OUTPUT_WORD: the RGBA output floats
inline constexpr uint32_t kFrameVarianceWord = 15;  // RT_FRAME_MOMENT_WORD + 2: the variance of the mean's luminance
inline constexpr uint32_t kCounterWords = 12;     // rtCounters (rt_stages.wgsl)
inline constexpr uint32_t kTileCounterWords = 6;  // RT_TILE_COUNTERS: cleared before each tile
inline constexpr uint32_t kSortBins = 64;  // RT_BINS: the ray sorts' counts and cursors follow the counter words
// The largest struct Payload, in bytes per ray. Above it lavapipe's shader compiler slows down
// quadratically (measured: 512 B ~6 s, 1 KiB ~16 s, 2 KiB ~65 s, 4 KiB ~4 min for a program that
// indexes its payload array in a loop), and every byte is moved twice per bounce.
inline constexpr uint32_t kMaxPayloadBytes = 512;

// How the stages are scheduled. Wavefront is rtwave's design; Megakernel compiles the same user
// stages into one kernel (raygen, then a loop of inline traversal and shading per thread), the design
// it replaced, for A/B measurements.
enum class ExecutionMode { Wavefront, Megakernel };
// What rtSample1D/rtSample2D draw (rt_sampling.wgsl, SPEC §10): Owen-scrambled Sobol points, or a
// hash of (pixel, sample index, dimension). Values never depend on tiling or sharding.
enum class Sampler : uint32_t { Sobol = 0, Independent = 1 };
// "sobol" or "independent" (`--sampler`); nullopt for anything else.
std::optional<Sampler> parseSampler(std::string_view name);
// How rtSampleEmissive chooses among emissive triangles (rt_lights.wgsl): down the light tree by what
// each part can send to the shading point, or by power alone (the A/B baseline).
enum class LightSampler : uint32_t { Tree = 0, Power = 1 };
// "tree" or "power" (`--light-sampler`); nullopt for anything else.
std::optional<LightSampler> parseLightSampler(std::string_view name);

// Rounds a program may run: its own `// rtwave: max-depth N` line, else kDefaultMaxDepth (enough for
// a path tracer's bounces and shadow rays); --max-depth and ProgramDesc::maxDepth go up to kMaxProgramDepth.
inline constexpr uint32_t kDefaultMaxDepth = 8;
inline constexpr uint32_t kMaxProgramDepth = 64;

struct ProgramDesc {
  std::string source;                 // the user's WGSL: Payload, raygen, closesthit, miss[, resolve]
  std::string file = "program.wgsl";  // the name compiler messages use
  // Rounds of PREP -> TRACE -> SHADE (ray depth in Megakernel); 0: the source's `// rtwave: max-depth N`
  // line, else kDefaultMaxDepth. Rays emitted in the last round are counted (FrameStats::pastMaxDepth).
  uint32_t maxDepth = 0;
  bool orderedTraversal = true;
  ExecutionMode mode = ExecutionMode::Wavefront;
  // false where nothing will fill @group(3) (the command-line tool): a binding there is then an error
  // at its line, before anything is compiled.
  bool allowUserBindings = true;
};

// A buffer binding the user's code declares in @group(3).
struct UserBinding {
  uint32_t binding = 0;
  WGPUBufferBindingType type = WGPUBufferBindingType_Uniform;
  std::string name;
};

// The compiled stages. Throws gpu::ShaderError with lines and columns in the user's file.
class WavefrontProgram {
 public:
  WavefrontProgram(const gpu::Device& device, const ProgramDesc& desc);

  [[nodiscard]] uint32_t maxDepth() const noexcept { return maxDepth_; }
  [[nodiscard]] uint32_t payloadStride() const noexcept { return payloadStride_; }
  [[nodiscard]] const std::vector<UserBinding>& userBindings() const noexcept { return userBindings_; }
  // The rounds the program says its lighting needs (`// rtwave: min-depth N`; 0: it says nothing).
  // With maxDepth() below it the image lacks that lighting: the tool warns.
  [[nodiscard]] uint32_t minDepth() const noexcept { return minDepth_; }
  [[nodiscard]] ExecutionMode mode() const noexcept { return mode_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  // Whether the program declares its own resolve stage. Without one its output is linear radiance,
  // which the tool tone-maps and sRGB-encodes for display; with one, the program does that itself.
  [[nodiscard]] bool hasResolve() const noexcept { return hasResolve_; }

 private:
  friend class Renderer;
  std::string file_;
  ExecutionMode mode_ = ExecutionMode::Wavefront;
  uint32_t maxDepth_ = 1;
  uint32_t payloadStride_ = 0;
  bool hasResolve_ = false;
  std::vector<UserBinding> userBindings_;
  uint32_t minDepth_ = 0;
  gpu::BindGroupLayoutHandle group0_, scene_, args_, empty_, user_;
  gpu::ShaderModuleHandle module_;
  gpu::ComputePipelineHandle generate_, prep_, tracePaths_, traceShadows_, shade_, resolve_;  // wavefront
  gpu::ComputePipelineHandle sortForTraceCount_, sortForTraceScatter_, sortForShadeCount_, sortForShadeScatter_,
      sortPrefix_;
  gpu::ComputePipelineHandle megakernel_;                                // megakernel (with resolve_)
};

// Rays and work done in the last frame (all tiles).
struct FrameStats {
  uint64_t primary = 0, secondary = 0, shadow = 0;  // rays emitted, by kind
  uint64_t traced = 0;                              // rays TRACE processed
  uint64_t overflowed = 0;     // rays dropped because their buffer was full (raise raysPerPixel)
  uint64_t pastMaxDepth = 0;   // rays emitted in the last round, which nothing traces
};

struct RenderTargetDesc {
  uint32_t width = 0, height = 0;
  // Ray slots per pixel in each of the A/B buffers: a primary ray that emits a continuation and a
  // shadow ray needs 2. Rays beyond it are counted in FrameStats::overflowed.
  uint32_t raysPerPixel = 2;
  // Largest buffer binding to use; 0: the device's maxStorageBufferBindingSize. A frame whose ray
  // buffers would need more is rendered in tiles (row-major pixel ranges), all in one submit.
  uint64_t maxBindingBytes = 0;
  // Most bytes of ray state (Renderer::rayStateBytes) to keep; 0: no bound but the bindings'. Tiles
  // shrink to stay within it: a lower bound means more passes per frame.
  uint64_t maxRayStateBytes = kDefaultRayStateBytes;
  // What rtSample1D/rtSample2D draw.
  Sampler sampler = Sampler::Sobol;
  // > 0: every rtAccumulate is scaled so that its largest channel is at most this (the firefly
  // clamp: less noise from rare bright paths, for energy lost). 0: off, the unbiased default.
  float fireflyClamp = 0;
  // How light samples choose among emissive triangles.
  LightSampler lightSampler = LightSampler::Tree;
};

class Renderer {
 public:
  Renderer(const gpu::Device& device, const WavefrontProgram& program, GpuScene& scene, const RenderTargetDesc& target);

  // Binds a buffer to a @group(3) binding the program declares (all must be set before rendering).
  void setUserBuffer(uint32_t binding, WGPUBuffer buffer, uint64_t offset = 0, uint64_t size = WGPU_WHOLE_SIZE);
  // Binds `bytesPerPixel` bytes per pixel of `buffer` (the whole image, row-major) so that each tile
  // sees only its own pixels: the shader indexes it by rtTilePixelIndex(). For per-pixel outputs
  // larger than one binding may be (an 8K AOV on a 128 MiB binding limit).
  void setUserBufferPerPixel(uint32_t binding, WGPUBuffer buffer, uint32_t bytesPerPixel);

  // Records and submits one frame: one sample per pixel, added to the accumulated image. The first
  // frame goes to the queue one stage at a time, so that a stage that never finishes (an endless loop
  // in user code) can be named; later frames go in one submit (unless stage progress asks otherwise).
  void renderFrame(const Camera& camera);
  // Called as the GPU finishes each stage of a frame that goes to the queue stage by stage: the first
  // frame, and later ones when the frame before took over `stagedAfterSeconds` of wall time (so long
  // frames report progress and short ones stay one submit). `stage` is named as a GPU timeout would
  // name it; `done` of `total` stages of the frame have finished.
  using StageProgress = std::function<void(const std::string& stage, uint32_t done, uint32_t total)>;
  void setStageProgress(StageProgress callback, double stagedAfterSeconds = 1.0);
  // Blocks until the last frame has finished. Throws GpuTimeoutError naming the program's file and
  // the stage still running when the device's GPU timeout passed (the whole frame after the first).
  // readImage, readStats and readRays call it first.
  void waitFrame() const;
  // The next frame starts a new accumulation, its first sample the sample index `firstSample`
  // (rtSampleIndex()): a part of a still rendered elsewhere draws its samples' own random numbers.
  void resetAccumulation(uint32_t firstSample = 0) noexcept {
    samples_ = 0;
    firstSample_ = firstSample;
  }
  [[nodiscard]] uint32_t samples() const noexcept { return samples_; }
  [[nodiscard]] uint32_t firstSample() const noexcept { return firstSample_; }

  // Blocks: the resolved image, RGBA float per pixel, row-major from the top-left pixel.
  std::vector<float> readImage() const;
  // Blocks: per pixel, the variance of the image's luminance there (of the mean over its samples,
  // from their spread; -1 under two samples).
  std::vector<float> readLuminanceVariance() const;
  // Blocks: the exact sums rtAccumulate holds, with the sample range they cover.
  PixelSums readSums() const;
  // Blocks: counters of the last frame.
  FrameStats readStats() const;
  // Blocks: `count` rays of ray buffer `buffer` (0 = A, 1 = B) as the last frame left them (benchmarks
  // feed the same rays to other tracers): path rays from the bottom of the buffer, or shadow rays
  // from its top. Wavefront mode only.
  enum class RayKind { Path, Shadow };
  std::vector<Ray> readRays(uint32_t buffer, uint32_t count, RayKind kind) const;

  [[nodiscard]] uint32_t tileCount() const noexcept { return uint32_t(tiles_.size()); }
  // The frame buffers RESOLVE writes: per pixel kFrameWordsPerPixel words, the RGBA output floats at
  // word kFrameOutputWord (for presenting without a readback).
  struct FrameTile {
    uint32_t first, pixels;
    WGPUBuffer frame;
  };
  [[nodiscard]] std::vector<FrameTile> frameTiles() const;
  [[nodiscard]] uint32_t width() const noexcept { return target_.width; }
  [[nodiscard]] uint32_t height() const noexcept { return target_.height; }
  [[nodiscard]] uint32_t tilePixels() const noexcept { return tilePixels_; }
  [[nodiscard]] uint32_t rayCapacity() const noexcept { return capacity_; }
  // Bytes of ray state allocated: the A/B ray records and payloads and the ray sorts' orders.
  [[nodiscard]] uint64_t rayStateBytes() const noexcept;
  // Timestamps of every pass of a frame, in the order of passNames().
  [[nodiscard]] gpu::PassTimer& timer() noexcept { return *timer_; }
  [[nodiscard]] const std::vector<std::string>& passNames() const noexcept { return passNames_; }

 private:
  struct Tile {
    uint32_t first, pixels;
    gpu::Buffer frame;
    gpu::BindGroupHandle group0;
  };
  // Blocks: per pixel, `count` frame words from word `first`, in image order.
  std::vector<uint32_t> readFrameWords(uint32_t first, uint32_t count) const;
  void assignUserBuffer(const gpu::BufferBinding& binding, uint32_t bytesPerPixel);
  void rebuildUserGroup();
  // "SHADE round 2 (closesthit or miss) of tile 3/21": what a timeout names.
  [[nodiscard]] std::string stageLabel(std::string_view pass, std::optional<uint32_t> round, size_t tile) const;

  struct PendingWork {
    std::string stage;  // what a timeout names
    WGPUFuture done;
    uint32_t stagesDone = 0, stagesTotal = 0;  // for StageProgress: stages finished once this one is; 0: not reported
    bool endsFrame = false;
  };

  const gpu::Device& device_;
  const WavefrontProgram& program_;
  GpuScene& scene_;
  RenderTargetDesc target_;
  uint32_t tilePixels_ = 0, capacity_ = 0, paramStride_ = 256;
  uint32_t samples_ = 0, firstSample_ = 0;
  uint64_t frameIndex_ = 0;
  gpu::Buffer params_, rays_, payloads_, counters_, indirect_;
  gpu::BindGroupHandle argsGroup_, emptyGroup_;
  std::vector<gpu::BindGroupHandle> userGroups_;  // one per tile, or one for all
  std::vector<gpu::BufferBinding> userBuffers_;
  std::vector<uint32_t> userBytesPerPixel_;       // per binding: 0, or bound per tile
  std::vector<Tile> tiles_;
  std::unique_ptr<gpu::PassTimer> timer_;
  std::vector<std::string> passNames_;
  // The last submission not yet waited for: renderFrame waits before recording, so there is at most one.
  mutable std::optional<PendingWork> pending_;
  StageProgress stageProgress_;
  double stagedAfterSeconds_ = 1.0;
  std::chrono::steady_clock::time_point frameStart_;
  mutable double lastFrameSeconds_ = 0;  // wall time from renderFrame to the frame's end
};

}  // namespace rtwave
