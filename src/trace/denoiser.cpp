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
  float sigmaLuminance, sigmaNormal, sigmaDepth, sigmaLuminanceMeasured;
};
static_assert(sizeof(DenoiseParams) == 32);

constexpr uint32_t kTile = 8;  // @workgroup_size(8, 8)

struct TileParams {  // denoise_tiles.wgsl
  uint32_t first, pixels, groupsX, pad;
};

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
    const DenoiseParams params{width, height, step, 0, settings.sigmaLuminance, settings.sigmaNormal, settings.sigmaDepth,
                                 settings.sigmaLuminanceMeasured};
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
  // Two bind groups: one reads pong and writes ping, the other the reverse.
  const auto group = [&](const Buffer& from, const Buffer& to) {
    const BufferBinding bindings[] = {{0, params_.get(), 0, sizeof(DenoiseParams)}, {1, color_.get()}, {2, albedo_.get()},
                                      {3, normal_.get()}, {4, from.get()}, {5, to.get()}};
    return createBindGroup(device, layout_.get(), bindings, "denoiser");
  };
  toPing_ = group(pong_, ping_);
  toPong_ = group(ping_, pong_);
  const BufferSlot tileSlots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(TileParams)},
                                  {1, WGPUBufferBindingType_Storage},
                                  {2, WGPUBufferBindingType_Storage}};
  tileLayout_ = createBindGroupLayout(device, tileSlots, "denoiser tiles");
  tileModule_ = createShaderModule(device, wgsl::denoise_tiles, "denoise_tiles.wgsl");
  const WGPUBindGroupLayout tileLayouts[] = {tileLayout_.get()};
  gather_ = createComputePipeline(device, tileModule_.get(), "denoiseGather", tileLayouts, "DENOISE gather");
  scatter_ = createComputePipeline(device, tileModule_.get(), "denoiseScatter", tileLayouts, "DENOISE scatter");
}

const gpu::Buffer& Denoiser::recordPasses(WGPUCommandEncoder encoder) {
  using namespace gpu;
  ComputePass pass(encoder, "DENOISE");
  const uint32_t gx = groupsFor(width_, kTile), gy = groupsFor(height_, kTile);
  pass.pipeline(demodulate_.get()).bindGroup(0, toPing_.get(), {0u}).dispatch(gx, gy);
  bool inPing = true;
  for (uint32_t i = 0; i < settings_.iterations; ++i, inPing = !inPing)
    pass.pipeline(atrous_.get()).bindGroup(0, inPing ? toPong_.get() : toPing_.get(), {(i + 1) * stride_}).dispatch(gx, gy);
  pass.pipeline(remodulate_.get())
      .bindGroup(0, inPing ? toPong_.get() : toPing_.get(), {(settings_.iterations + 1) * stride_})
      .dispatch(gx, gy);
  return inPing ? pong_ : ping_;
}

void Denoiser::record(WGPUCommandEncoder encoder, const std::vector<Renderer::FrameTile>& tiles) {
  using namespace gpu;
  std::vector<WGPUBuffer> frames;
  for (const Renderer::FrameTile& t : tiles) frames.push_back(t.frame);
  if (frames != tileFrames_) {
    // The result lands in ping or pong (the pass count decides which): scatter reads that one.
    const Buffer& result = settings_.iterations % 2 == 0 ? pong_ : ping_;
    tileFrames_ = frames;
    gatherGroups_.clear();
    scatterGroups_.clear();
    tileGroups_.clear();
    const uint32_t stride = std::max<uint32_t>(sizeof(TileParams), device_->limits().minUniformBufferOffsetAlignment);
    std::vector<uint8_t> ring(size_t(stride) * tiles.size(), 0);
    for (size_t t = 0; t < tiles.size(); ++t) {
      tileGroups_.push_back(groupGrid(*device_, tiles[t].pixels, 64));
      const TileParams p{tiles[t].first, tiles[t].pixels, tileGroups_.back()[0], 0};
      std::memcpy(&ring[t * stride], &p, sizeof p);
    }
    tileParams_ = Buffer::create(*device_, std::max<size_t>(ring.size(), 16), WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst,
                                 "denoiser tile params");
    upload(*device_, tileParams_, std::as_bytes(std::span(ring)));
    tileStride_ = stride;
    for (const Renderer::FrameTile& t : tiles) {
      const BufferBinding in[] = {{0, tileParams_.get(), 0, sizeof(TileParams)}, {1, t.frame}, {2, color_.get()}};
      gatherGroups_.push_back(createBindGroup(*device_, tileLayout_.get(), in, "denoiser gather"));
      const BufferBinding out[] = {{0, tileParams_.get(), 0, sizeof(TileParams)}, {1, t.frame}, {2, result.get()}};
      scatterGroups_.push_back(createBindGroup(*device_, tileLayout_.get(), out, "denoiser scatter"));
    }
  }
  {
    ComputePass pass(encoder, "DENOISE gather");
    pass.pipeline(gather_.get());
    for (size_t t = 0; t < tiles.size(); ++t)
      pass.bindGroup(0, gatherGroups_[t].get(), {uint32_t(t) * tileStride_}).dispatch(tileGroups_[t][0], tileGroups_[t][1]);
  }
  recordPasses(encoder);
  ComputePass pass(encoder, "DENOISE scatter");
  pass.pipeline(scatter_.get());
  for (size_t t = 0; t < tiles.size(); ++t)
    pass.bindGroup(0, scatterGroups_[t].get(), {uint32_t(t) * tileStride_}).dispatch(tileGroups_[t][0], tileGroups_[t][1]);
}

std::vector<float> Denoiser::denoise(const std::vector<float>& color, const std::vector<float>& albedo,
                                     const std::vector<float>& normalDistance, const std::vector<float>& variance) {
  using namespace gpu;
  const size_t pixels = size_t(width_) * height_, floats = pixels * 4;
  if (color.size() != floats || albedo.size() != floats || normalDistance.size() != floats ||
      (!variance.empty() && variance.size() != pixels))
    throw Error("Denoiser::denoise: the images do not match the denoiser's size");
  std::vector<float> withVariance = color;
  for (size_t i = 0; i < pixels; ++i) withVariance[i * 4 + 3] = variance.empty() ? -1.0f : variance[i];
  uploadArray<float>(*device_, color_, withVariance);
  uploadArray<float>(*device_, albedo_, albedo);
  uploadArray<float>(*device_, normal_, normalDistance);
  CommandEncoder encoder(*device_, "denoise");
  const Buffer& result = recordPasses(encoder.get());
  device_->submit(encoder.finish());
  return readArray<float>(*device_, result, floats);
}

}  // namespace rtwave
