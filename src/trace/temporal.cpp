#include "rtwave/trace/temporal.h"

#include <algorithm>
#include <cstring>
#include <span>
#include <string>

#include "gpu/commands.h"
#include "rtwave/error.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave_wgsl.h"

namespace rtwave {

namespace {

struct CameraRows {  // four rows of TemporalParams
  float eye[3], tanHalfFov;
  float forward[3], aspect;
  float right[3], extra;
  float up[3], pad;
};

CameraRows rowsOf(const Camera& camera, float aspect, float extra) {
  const CameraBasis b = cameraBasis(camera);
  CameraRows r{};
  std::memcpy(r.eye, &camera.eye, 12);
  std::memcpy(r.forward, &b.forward, 12);
  std::memcpy(r.right, &b.right, 12);
  std::memcpy(r.up, &b.up, 12);
  r.tanHalfFov = b.tanHalfFov;
  r.aspect = aspect;
  r.extra = extra;
  return r;
}

struct TemporalParams {  // temporal.wgsl
  uint32_t width, height, first, pixels;
  uint32_t groupsX, samples, moved, historyValid;
  CameraRows now, before;
};
static_assert(sizeof(TemporalParams) == 160);

}  // namespace

TemporalAccumulator::TemporalAccumulator(const gpu::Device& device, uint32_t width, uint32_t height)
    : device_(&device), width_(width), height_(height) {
  using namespace gpu;
  const uint64_t bytes = uint64_t(width) * height * 32;
  if (bytes > device.limits().maxStorageBufferBindingSize)
    throw Error("temporal accumulation needs a history of " + std::to_string(bytes) + " bytes at " + std::to_string(width) + "x" +
                std::to_string(height) + ", over the device's maxStorageBufferBindingSize of " +
                std::to_string(device.limits().maxStorageBufferBindingSize));
  const WGPUBufferUsage usage = WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst | WGPUBufferUsage_CopySrc;
  history_[0] = Buffer::create(device, bytes, usage, "temporal history A");
  history_[1] = Buffer::create(device, bytes, usage, "temporal history B");
  base_ = Buffer::create(device, bytes / 2, usage, "temporal base");
  current_ = Buffer::create(device, bytes / 2, usage, "temporal current");
  const BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(TemporalParams)},
                              {1, WGPUBufferBindingType_Storage},
                              {2, WGPUBufferBindingType_ReadOnlyStorage},
                              {3, WGPUBufferBindingType_ReadOnlyStorage},
                              {4, WGPUBufferBindingType_Storage},
                              {5, WGPUBufferBindingType_Storage},
                              {6, WGPUBufferBindingType_Storage}};
  layout_ = createBindGroupLayout(device, slots, "temporal");
  module_ = createShaderModule(device, wgsl::temporal, "temporal.wgsl");
  const WGPUBindGroupLayout layouts[] = {layout_.get()};
  gather_ = createComputePipeline(device, module_.get(), "temporalGather", layouts, "TEMPORAL gather");
  accumulate_ = createComputePipeline(device, module_.get(), "temporalAccumulate", layouts, "TEMPORAL");
  stride_ = std::max<uint32_t>(sizeof(TemporalParams), device.limits().minUniformBufferOffsetAlignment);
}

void TemporalAccumulator::record(WGPUCommandEncoder encoder, const Renderer& renderer, const Camera& camera, bool moved,
                                 const gpu::Buffer& guide, float maxHistory) {
  using namespace gpu;
  const std::vector<Renderer::FrameTile>& tiles = renderer.frameTiles();
  std::vector<WGPUBuffer> frames;
  for (const Renderer::FrameTile& t : tiles) frames.push_back(t.frame);
  if (frames != tileFrames_ || guide.get() != guideBuffer_) {
    tileFrames_ = frames;
    guideBuffer_ = guide.get();
    groups_.clear();
    dispatch_.clear();
    params_ = Buffer::create(*device_, uint64_t(stride_) * tiles.size(), WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst,
                             "temporal params");
    for (const Renderer::FrameTile& t : tiles) {
      std::array<BindGroupHandle, 2> pair;
      for (uint32_t from = 0; from < 2; ++from) {
        const BufferBinding bindings[] = {{0, params_.get(), 0, sizeof(TemporalParams)}, {1, t.frame}, {2, guide.get()},
                                          {3, history_[from].get()}, {4, history_[1 - from].get()}, {5, base_.get()},
                                          {6, current_.get()}};
        pair[from] = createBindGroup(*device_, layout_.get(), bindings, "temporal");
      }
      groups_.push_back(std::move(pair));
      dispatch_.push_back(groupGrid(*device_, t.pixels, 64));
    }
  }
  const float aspect = float(width_) / float(height_);
  std::vector<uint8_t> ring(size_t(stride_) * tiles.size(), 0);
  for (size_t t = 0; t < tiles.size(); ++t) {
    const TemporalParams p{width_, height_, tiles[t].first, tiles[t].pixels, dispatch_[t][0], renderer.samples(), moved ? 1u : 0u,
                           valid_ ? 1u : 0u, rowsOf(camera, aspect, maxHistory), rowsOf(valid_ ? previous_ : camera, aspect, 0)};
    std::memcpy(&ring[t * stride_], &p, sizeof p);
  }
  upload(*device_, params_, std::as_bytes(std::span(ring)));
  {
    ComputePass pass(encoder, "TEMPORAL");
    for (const WGPUComputePipeline pipeline : {gather_.get(), accumulate_.get()}) {
      pass.pipeline(pipeline);
      for (size_t t = 0; t < tiles.size(); ++t)
        pass.bindGroup(0, groups_[t][reading_].get(), {uint32_t(t) * stride_}).dispatch(dispatch_[t][0], dispatch_[t][1]);
    }
  }
  reading_ = 1 - reading_;
  previous_ = camera;
  valid_ = true;
}

}  // namespace rtwave
