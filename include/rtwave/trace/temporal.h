// Temporal accumulation with reprojection (SPEC §10, src/trace/temporal.wgsl): what a view shows while
// its camera moves. Each frame the renderer's mean (the samples since the camera last moved) is blended,
// in place in its frame tiles, with the history reprojected from the previous frame's camera through
// each pixel's first hit, dropped where that point was hidden or not seen (disocclusion).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rtwave/camera.h"
#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {

class TemporalAccumulator {
 public:
  // Throws rtwave::Error when the history (32 bytes a pixel) is over the device's
  // maxStorageBufferBindingSize.
  TemporalAccumulator(const gpu::Device& device, uint32_t width, uint32_t height);

  // Records the blend of `renderer`'s resolved frame, seen by `camera`, with the history. `moved`:
  // the camera or the scene moved since the last call (the renderer was reset since). `guide`: the
  // normal AOV with the distance to its hit, for this camera (GuidedDenoiser renders it).
  // `maxHistory`: the most samples' weight the history keeps, so that what it saw long ago fades (and
  // the blur of repeated resampling stays bounded). The renderer's program must output linear radiance.
  void record(WGPUCommandEncoder encoder, const Renderer& renderer, const Camera& camera, bool moved, const gpu::Buffer& guide,
              float maxHistory);
  // Forgets the history (a new scene, a cut).
  void reset() noexcept { valid_ = false; }

 private:
  const gpu::Device* device_;
  uint32_t width_, height_;
  bool valid_ = false;
  uint32_t reading_ = 0;  // which history buffer holds the last frame's
  Camera previous_;
  gpu::Buffer history_[2], base_, current_, params_;
  uint32_t stride_ = 256;
  gpu::BindGroupLayoutHandle layout_;
  gpu::ShaderModuleHandle module_;
  gpu::ComputePipelineHandle gather_, accumulate_;
  // Per tile and per history buffer read: a bind group, rebuilt when the tiles or the guide change.
  std::vector<WGPUBuffer> tileFrames_;
  WGPUBuffer guideBuffer_ = nullptr;
  std::vector<std::array<gpu::BindGroupHandle, 2>> groups_;
  std::vector<std::array<uint32_t, 2>> dispatch_;
};

}  // namespace rtwave
