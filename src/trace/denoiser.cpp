#include "rtwave/trace/denoiser.h"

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

struct DenoiseParams {  // denoise.wgsl
  uint32_t width, height, step, pad;
  float sigmaLuminance, sigmaNormal, sigmaDepth, pad2;
};
static_assert(sizeof(DenoiseParams) == 32);

constexpr uint32_t kTile = 8;  // @workgroup_size(8, 8)

}  // namespace

Denoiser::Denoiser(const gpu::Device& device, uint32_t width, uint32_t height, DenoiseSettings settings)
    : device_(&device), width_(width), height_(height), settings_(settings) {
  using namespace gpu;
  const uint64_t bytes = uint64_t(width) * height * 16;
  if (bytes > device.limits().maxStorageBufferBindingSize)
    throw Error("the denoiser needs buffers of " + std::to_string(bytes) + " bytes at " + std::to_string(width) + "x" +
                std::to_string(height) + ", over the device's maxStorageBufferBindingSize of " +
                std::to_string(device.limits().maxStorageBufferBindingSize) + ": denoise a smaller image");
  const WGPUBufferUsage usage = WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst | WGPUBufferUsage_CopySrc;
  color_ = Buffer::create(device, bytes, usage, "denoiser colour");
  albedo_ = Buffer::create(device, bytes, usage, "denoiser albedo");
  normal_ = Buffer::create(device, bytes, usage, "denoiser normal and distance");
  ping_ = Buffer::create(device, bytes, usage, "denoiser ping");
  pong_ = Buffer::create(device, bytes, usage, "denoiser pong");
  const uint32_t stride = std::max<uint32_t>(sizeof(DenoiseParams), device.limits().minUniformBufferOffsetAlignment);
  const uint32_t passes = settings.iterations + 2;
  std::vector<uint8_t> ring(size_t(stride) * passes, 0);
  for (uint32_t p = 0; p < passes; ++p) {
    // Pass p: demodulate (0), the à-trous steps 1, 2, 4, ... (1..iterations), remodulate.
    const uint32_t step = p >= 1 && p <= settings.iterations ? 1u << (p - 1) : 1u;
    const DenoiseParams params{width, height, step, 0, settings.sigmaLuminance, settings.sigmaNormal, settings.sigmaDepth, 0};
    std::memcpy(&ring[size_t(p) * stride], &params, sizeof params);
  }
  params_ = Buffer::create(device, ring.size(), WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "denoiser params");
  upload(device, params_, std::as_bytes(std::span(ring)));
  const BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(DenoiseParams)},
                              {1, WGPUBufferBindingType_ReadOnlyStorage},
                              {2, WGPUBufferBindingType_ReadOnlyStorage},
                              {3, WGPUBufferBindingType_ReadOnlyStorage},
                              {4, WGPUBufferBindingType_ReadOnlyStorage},
                              {5, WGPUBufferBindingType_Storage}};
  layout_ = createBindGroupLayout(device, slots, "denoiser");
  module_ = createShaderModule(device, wgsl::denoise, "denoise.wgsl");
  const WGPUBindGroupLayout layouts[] = {layout_.get()};
  demodulate_ = createComputePipeline(device, module_.get(), "denoiseDemodulate", layouts, "DENOISE demodulate");
  atrous_ = createComputePipeline(device, module_.get(), "denoiseAtrous", layouts, "DENOISE a-trous");
  remodulate_ = createComputePipeline(device, module_.get(), "denoiseRemodulate", layouts, "DENOISE remodulate");
  stride_ = stride;
}

std::vector<float> Denoiser::denoise(const std::vector<float>& color, const std::vector<float>& albedo,
                                     const std::vector<float>& normalDistance) {
  using namespace gpu;
  const size_t floats = size_t(width_) * height_ * 4;
  if (color.size() != floats || albedo.size() != floats || normalDistance.size() != floats)
    throw Error("Denoiser::denoise: the images do not match the denoiser's size");
  uploadArray<float>(*device_, color_, color);
  uploadArray<float>(*device_, albedo_, albedo);
  uploadArray<float>(*device_, normal_, normalDistance);
  // Two bind groups: one reads pong and writes ping, the other the reverse.
  const auto group = [&](const Buffer& from, const Buffer& to) {
    const BufferBinding bindings[] = {{0, params_.get(), 0, sizeof(DenoiseParams)}, {1, color_.get()}, {2, albedo_.get()},
                                      {3, normal_.get()}, {4, from.get()}, {5, to.get()}};
    return createBindGroup(*device_, layout_.get(), bindings, "denoiser");
  };
  const BindGroupHandle toPing = group(pong_, ping_), toPong = group(ping_, pong_);
  CommandEncoder encoder(*device_, "denoise");
  {
    ComputePass pass(encoder.get(), "DENOISE");
    const uint32_t gx = groupsFor(width_, kTile), gy = groupsFor(height_, kTile);
    pass.pipeline(demodulate_.get()).bindGroup(0, toPing.get(), {0u}).dispatch(gx, gy);
    bool inPing = true;
    for (uint32_t i = 0; i < settings_.iterations; ++i, inPing = !inPing)
      pass.pipeline(atrous_.get()).bindGroup(0, inPing ? toPong.get() : toPing.get(), {(i + 1) * stride_}).dispatch(gx, gy);
    pass.pipeline(remodulate_.get())
        .bindGroup(0, inPing ? toPong.get() : toPing.get(), {(settings_.iterations + 1) * stride_})
        .dispatch(gx, gy);
    resultInPing_ = !inPing;
  }
  device_->submit(encoder.finish());
  return readArray<float>(*device_, resultInPing_ ? ping_ : pong_, floats);
}

}  // namespace rtwave
