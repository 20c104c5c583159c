// Bind group layouts, bind groups and compute pipelines with explicit layouts.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"

namespace rtwave::gpu {

// One buffer slot of a bind group layout, visible to compute shaders.
struct BufferSlot {
  uint32_t binding = 0;
  WGPUBufferBindingType type = WGPUBufferBindingType_Storage;
  bool dynamicOffset = false;
  uint64_t minBindingSize = 0;
};

// One buffer range bound to a slot; size WGPU_WHOLE_SIZE binds the rest of the buffer.
struct BufferBinding {
  uint32_t binding = 0;
  WGPUBuffer buffer = nullptr;
  uint64_t offset = 0;
  uint64_t size = WGPU_WHOLE_SIZE;
};

BindGroupLayoutHandle createBindGroupLayout(const Device& device, std::span<const BufferSlot> slots,
                                            std::string_view label);
BindGroupHandle createBindGroup(const Device& device, WGPUBindGroupLayout layout,
                                std::span<const BufferBinding> bindings, std::string_view label);

// A value for a WGSL `override` constant.
struct OverrideConstant {
  std::string_view name;
  double value;
};

// A compute pipeline over `layouts` (group i = layouts[i]); throws GpuError naming `label` when Dawn
// rejects it (e.g. a shader binding that does not match the layout).
ComputePipelineHandle createComputePipeline(const Device& device, WGPUShaderModule module,
                                            std::string_view entryPoint,
                                            std::span<const WGPUBindGroupLayout> layouts,
                                            std::string_view label,
                                            std::span<const OverrideConstant> constants = {});

}  // namespace rtwave::gpu
