// rtwave's built-in denoiser (SPEC §10, src/trace/denoise.wgsl): edge-avoiding à-trous wavelet
// filtering of the linear image, guided by the albedo and normal AOVs and the distance to the first
// non-specular hit, with weights from the luminance variance (SVGF's spatial filter). Lighting is
// demodulated by the albedo first, so textures stay sharp; where nothing was hit the image is kept.
#pragma once

#include <cstdint>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"

namespace rtwave {

struct DenoiseSettings {
  uint32_t iterations = 5;      // à-trous passes, at steps of 1, 2, 4, ... pixels
  float sigmaLuminance = 4.0f;  // luminance differences allowed, in deviations of the noise
  float sigmaNormal = 128.0f;   // the exponent of the normals' cosine
  float sigmaDepth = 1.0f;      // depth differences allowed, in local depth gradients
};

class Denoiser {
 public:
  // Throws rtwave::Error when an image of `width` x `height` (16 bytes a pixel per buffer) is over
  // the device's maxStorageBufferBindingSize.
  Denoiser(const gpu::Device& device, uint32_t width, uint32_t height, DenoiseSettings settings = {});

  // RGBA floats per pixel, row-major from the top-left: the linear image, the albedo AOV, and the
  // normal AOV with the distance to its hit in the fourth channel (0 where nothing was hit). Returns
  // the denoised image (alpha 1). Non-finite input values count as 0.
  std::vector<float> denoise(const std::vector<float>& color, const std::vector<float>& albedo,
                             const std::vector<float>& normalDistance);

 private:
  const gpu::Device* device_;
  uint32_t width_, height_;
  DenoiseSettings settings_;
  uint32_t stride_ = 256;  // of the params' ring, one entry per pass
  bool resultInPing_ = false;
  gpu::Buffer params_, color_, albedo_, normal_, ping_, pong_;
  gpu::BindGroupLayoutHandle layout_;
  gpu::ShaderModuleHandle module_;
  gpu::ComputePipelineHandle demodulate_, atrous_, remodulate_;
};

}  // namespace rtwave
