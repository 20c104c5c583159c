// Command recording: an encoder, compute passes with optional timestamp writes, dispatches.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string_view>

#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"

namespace rtwave::gpu {

class CommandEncoder {
 public:
  CommandEncoder(const Device& device, std::string_view label);
  [[nodiscard]] WGPUCommandEncoder get() const noexcept { return handle_.get(); }
  // Ends recording; the encoder cannot be used afterwards. The returned buffer is owned by the caller
  // of Device::submit, which releases it.
  CommandBufferHandle finish();

 private:
  CommandEncoderHandle handle_;
};

// One compute pass. `timestamps` (may be null) writes the pass's begin/end times into a query set.
class ComputePass {
 public:
  ComputePass(WGPUCommandEncoder encoder, std::string_view label,
              const WGPUPassTimestampWrites* timestamps = nullptr);
  ComputePass(const ComputePass&) = delete;
  ComputePass& operator=(const ComputePass&) = delete;
  ~ComputePass();  // ends the pass

  ComputePass& pipeline(WGPUComputePipeline pipeline);
  ComputePass& bindGroup(uint32_t index, WGPUBindGroup group,
                         std::initializer_list<uint32_t> dynamicOffsets = {});
  ComputePass& dispatch(uint32_t x, uint32_t y = 1, uint32_t z = 1);
  ComputePass& dispatchIndirect(WGPUBuffer arguments, uint64_t offset);

 private:
  ComputePassHandle handle_;
};

// Workgroups needed to cover `threads` with `groupSize` threads each.
constexpr uint32_t groupsFor(uint64_t threads, uint32_t groupSize) {
  return static_cast<uint32_t>((threads + groupSize - 1) / groupSize);
}

// The same as a 2D grid (x, y) of at least one group within the device's
// maxComputeWorkgroupsPerDimension: kernels fold gid.y back in (gid.x + gid.y * x * groupSize).
std::array<uint32_t, 2> groupGrid(const Device& device, uint64_t threads, uint32_t groupSize);

}  // namespace rtwave::gpu
