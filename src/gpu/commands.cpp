#include "gpu/commands.h"

#include <algorithm>

#include "gpu/strings.h"
#include "rtwave/error.h"

namespace rtwave::gpu {

CommandEncoder::CommandEncoder(const Device& device, std::string_view label) {
  WGPUCommandEncoderDescriptor desc{};
  desc.label = toView(label);
  handle_ = CommandEncoderHandle(wgpuDeviceCreateCommandEncoder(device.get(), &desc));
}

CommandBufferHandle CommandEncoder::finish() {
  WGPUCommandBufferDescriptor desc{};
  CommandBufferHandle commands(wgpuCommandEncoderFinish(handle_.get(), &desc));
  handle_.reset();
  return commands;
}

ComputePass::ComputePass(WGPUCommandEncoder encoder, std::string_view label,
                         const WGPUPassTimestampWrites* timestamps) {
  WGPUComputePassDescriptor desc{};
  desc.label = toView(label);
  desc.timestampWrites = timestamps;
  handle_ = ComputePassHandle(wgpuCommandEncoderBeginComputePass(encoder, &desc));
}

ComputePass::~ComputePass() { wgpuComputePassEncoderEnd(handle_.get()); }

ComputePass& ComputePass::pipeline(WGPUComputePipeline pipeline) {
  wgpuComputePassEncoderSetPipeline(handle_.get(), pipeline);
  return *this;
}

ComputePass& ComputePass::bindGroup(uint32_t index, WGPUBindGroup group,
                                    std::initializer_list<uint32_t> dynamicOffsets) {
  wgpuComputePassEncoderSetBindGroup(handle_.get(), index, group, dynamicOffsets.size(),
                                     dynamicOffsets.size() ? dynamicOffsets.begin() : nullptr);
  return *this;
}

ComputePass& ComputePass::dispatch(uint32_t x, uint32_t y, uint32_t z) {
  wgpuComputePassEncoderDispatchWorkgroups(handle_.get(), x, y, z);
  return *this;
}

std::array<uint32_t, 2> groupGrid(const Device& device, uint64_t threads, uint32_t groupSize) {
  const uint32_t groups = std::max(1u, groupsFor(threads, groupSize));
  const uint32_t x = std::min(groups, device.limits().maxComputeWorkgroupsPerDimension);
  return {x, groupsFor(groups, x)};
}

ComputePass& ComputePass::dispatchIndirect(WGPUBuffer arguments, uint64_t offset) {
  wgpuComputePassEncoderDispatchWorkgroupsIndirect(handle_.get(), arguments, offset);
  return *this;
}

}  // namespace rtwave::gpu
