// Shows a renderer's frame: a compute pass turns its accumulated radiance into 8-bit pixels (through a
// display transform, or as they are for programs with a resolve stage) and copies them into a
// texture, a window's (the CLI's `view`) or a canvas's (the web viewer).
#pragma once

#include <optional>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/image/display.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {

class FramePresenter {
 public:
  // For width x height textures of `format`, RGBA8Unorm or BGRA8Unorm (else throws rtwave::Error).
  FramePresenter(const gpu::Device& device, uint32_t width, uint32_t height, WGPUTextureFormat format);

  // Submits the copy of the renderer's last resolved frame into `texture` (usage CopyDst): through
  // `display` (tone curve, exposure, sRGB) when given, for linear radiance; as it is otherwise.
  void present(const Renderer& renderer, const std::optional<DisplayTransform>& display, WGPUTexture texture);

 private:
  const gpu::Device& device_;
  uint32_t width_, height_, rowWords_;
  bool bgra_;
  gpu::Buffer rows_, params_;
  gpu::BindGroupLayoutHandle layout_;
  gpu::ShaderModuleHandle module_;
  gpu::ComputePipelineHandle pipeline_;
  std::optional<DisplayTransform> display_;
  // Bind groups and parameters for the frame tiles last presented; rebuilt when the tiles change.
  std::vector<WGPUBuffer> tileFrames_;
  std::vector<gpu::BindGroupHandle> groups_;
  uint32_t paramStride_ = 256;
};

}  // namespace rtwave
