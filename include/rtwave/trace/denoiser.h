// rtwave's built-in denoiser (SPEC §10, src/trace/denoise.wgsl): edge-avoiding à-trous wavelet
// filtering of the linear image, guided by the albedo and normal AOVs and the distance to the first
// non-specular hit, with weights from the luminance variance (SVGF's spatial filter). Lighting is
// demodulated by the albedo first, so textures stay sharp; where nothing was hit the image is kept.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {

struct DenoiseSettings {
  uint32_t iterations = 5;      // à-trous passes, at steps of 1, 2, 4, ... pixels
  float sigmaLuminance = 4.0f;  // luminance differences allowed, in deviations of the noise estimated spatially
  // The same with the renderer's per-pixel variance (from the spread of each pixel's samples): the
  // mean of stratified samples beats that spread's 1/N, so fewer deviations (best at 16 spp on the
  // atrium, 2CylinderEngine and the fern: rtwave-bench --only convergence).
  float sigmaLuminanceMeasured = 1.5f;
  float sigmaNormal = 128.0f;   // the exponent of the normals' cosine
  float sigmaDepth = 1.0f;      // depth differences allowed, in local depth gradients
};

class Denoiser {
 public:
  // Throws rtwave::Error when an image of `width` x `height` (16 bytes a pixel per buffer) is over
  // the device's maxStorageBufferBindingSize.
  Denoiser(const gpu::Device& device, uint32_t width, uint32_t height, DenoiseSettings settings = {});

  // RGBA floats per pixel, row-major from the top-left: the linear image, the albedo AOV, and the
  // normal AOV with the distance to its hit in the fourth channel (0 where nothing was hit); and one
  // float per pixel, the variance of the image's luminance (Renderer::readLuminanceVariance; < 0 or
  // none: estimated from the image itself). Returns the denoised image (alpha 1). Non-finite input
  // values count as 0.
  std::vector<float> denoise(const std::vector<float>& color, const std::vector<float>& albedo,
                             const std::vector<float>& normalDistance, const std::vector<float>& variance = {});

  // The same without leaving the GPU (view): records the denoising of a renderer's resolved frame
  // in place, its tiles' output words (and luminance variance) read and rewritten, guided by what albedo() and
  // normalDistance() hold (copy the AOVs there first). The renderer's program must output linear
  // radiance (no resolve stage of its own).
  void record(WGPUCommandEncoder encoder, const std::vector<Renderer::FrameTile>& tiles);
  [[nodiscard]] const gpu::Buffer& albedo() const noexcept { return albedo_; }
  [[nodiscard]] const gpu::Buffer& normalDistance() const noexcept { return normal_; }

 private:
  const gpu::Device* device_;
  uint32_t width_, height_;
  DenoiseSettings settings_;
  uint32_t stride_ = 256;      // of the params' ring, one entry per pass
  uint32_t tileStride_ = 256;  // of the tile params' ring, one entry per tile
  gpu::Buffer params_, color_, albedo_, normal_, ping_, pong_;
  gpu::BindGroupLayoutHandle layout_;
  gpu::ShaderModuleHandle module_;
  gpu::ComputePipelineHandle demodulate_, atrous_, remodulate_;
  // record's: gathering the tiles into color_ and scattering the result back, a bind group each way
  // per tile, rebuilt when the tiles change.
  gpu::BindGroupLayoutHandle tileLayout_;
  gpu::ShaderModuleHandle tileModule_;
  gpu::ComputePipelineHandle gather_, scatter_;
  gpu::Buffer tileParams_;
  std::vector<WGPUBuffer> tileFrames_;
  std::vector<gpu::BindGroupHandle> gatherGroups_, scatterGroups_;
  std::vector<std::array<uint32_t, 2>> tileGroups_;  // per tile: its dispatch
  // Records the passes from color_, albedo_ and normal_ to the denoised image; returns its buffer.
  const gpu::Buffer& recordPasses(WGPUCommandEncoder encoder);
  gpu::BindGroupHandle toPing_, toPong_;
};

}  // namespace rtwave
