// The AOV program (aov.wgsl) run on a scene, for `render --aov` and the denoiser's guides (render,
// view and the browser's --denoise).
#pragma once

#include <memory>
#include <vector>

#include "programs/builtin_programs.h"
#include "rtwave/camera.h"
#include "rtwave/gpu/buffer.h"
#include "rtwave/trace/denoiser.h"
#include "rtwave/trace/temporal.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {

// One renderer and one output buffer for every kind asked for. The output is bound per tile: a
// tile's 16 bytes per pixel fit a binding, since its rays (128) do.
class AovRenderer {
 public:
  // `program`: the AOV program (compileAovProgram), outliving this. Throws rtwave::Error when the
  // image's AOV buffer is over the device's maxBufferSize.
  AovRenderer(const gpu::Device& device, const WavefrontProgram& program, GpuScene& scene, uint32_t width, uint32_t height,
              uint64_t maxRayStateBytes = kDefaultRayStateBytes);

  // RGBA floats per pixel of `kind` at the scene's current pose, seen by `camera`. `samples` > 1
  // (albedo only): the mean over that many rays through each pixel, where an image's first samples
  // pass (rtSample2D(0)), instead of one through its centre, with misses as white (the denoiser's
  // guide).
  std::vector<float> render(Aov kind, const Camera& camera, uint32_t samples = 1);
  // The same into `target` (16 bytes a pixel), without leaving the GPU.
  void renderInto(Aov kind, const Camera& camera, const gpu::Buffer& target, uint32_t samples = 1);
  // For progress reports (the first frame compiles the pipelines).
  [[nodiscard]] Renderer& renderer() noexcept { return renderer_; }

 private:
  void renderFrames(Aov kind, const Camera& camera, uint32_t samples);
  const gpu::Device& device_;
  uint32_t width_, height_;
  Renderer renderer_;
  gpu::Buffer params_, out_;
};

// The AOV program, compiled for `device`.
[[nodiscard]] std::unique_ptr<WavefrontProgram> compileAovProgram(const gpu::Device& device);

// What GuidedDenoiser::denoiseInPlace does to each frame: the spatial filter (--denoise), temporal
// accumulation with reprojection (views), or both (temporal first, as SVGF).
struct FrameFilters {
  bool spatial = true;
  bool temporal = false;
};

// The denoiser with its guides (render, view and the browser's --denoise), and in views temporal
// accumulation too: the AOV program's albedo and normal, rendered for the view being denoised. The albedo is averaged over `albedoSamples` of
// the image's pixel positions: lighting is demodulated by it, and an albedo seen at the pixel's centre
// alone, where a texture or an edge changes within the pixel, would turn the antialiased radiance
// there into outliers that the filter spreads (measured: +20% on the atrium's tiled floor).
class GuidedDenoiser {
 public:
  static constexpr uint32_t kAlbedoSamples = 16;
  // For views that move: the guides are rendered again at every move.
  static constexpr uint32_t kInteractiveAlbedoSamples = 4;
  GuidedDenoiser(const gpu::Device& device, GpuScene& scene, uint32_t width, uint32_t height,
                 uint64_t maxRayStateBytes = kDefaultRayStateBytes, uint32_t albedoSamples = kAlbedoSamples,
                 FrameFilters filters = {});

  // The linear image `rgba` seen by `camera`, denoised (on the host's side of the GPU); `variance`:
  // its luminance's per pixel (Renderer::readLuminanceVariance), or none.
  std::vector<float> denoise(const std::vector<float>& rgba, const Camera& camera, const std::vector<float>& variance = {});
  // The frame `renderer` last resolved, filtered in place on the GPU as `filters` say. The guides are
  // rendered again when `viewChanged` (the camera moved or the scene changed: the renderer was reset),
  // and the first time. `sceneMoves`: the scene itself changes (animations): temporal accumulation,
  // which follows the camera only, then keeps a short history so that moving objects do not smear.
  void denoiseInPlace(const Renderer& renderer, const Camera& camera, bool viewChanged, bool sceneMoves = false);
  // The history temporal accumulation keeps, in samples' weight: with a still scene, and a moving one.
  static constexpr float kStillSceneHistory = 32, kMovingSceneHistory = 4;
  // The guides' renderer, for progress reports (its first frame compiles the pipelines).
  [[nodiscard]] Renderer& guideRenderer() noexcept { return aovs_.renderer(); }

 private:
  const gpu::Device& device_;
  std::unique_ptr<WavefrontProgram> program_;
  AovRenderer aovs_;
  Denoiser denoiser_;
  uint32_t albedoSamples_;
  FrameFilters filters_;
  std::unique_ptr<TemporalAccumulator> temporal_;
  bool guided_ = false;
};

}  // namespace rtwave
