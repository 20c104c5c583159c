#include "rtwave/gpu/pipeline.h"

#include <string>
#include <vector>

#include "gpu/strings.h"

namespace rtwave::gpu {

BindGroupLayoutHandle createBindGroupLayout(const Device& device, std::span<const BufferSlot> slots,
                                            std::string_view label) {
  std::vector<WGPUBindGroupLayoutEntry> entries(slots.size());
  for (size_t i = 0; i < slots.size(); ++i) {
    entries[i].binding = slots[i].binding;
    entries[i].visibility = WGPUShaderStage_Compute;
    entries[i].buffer.type = slots[i].type;
    entries[i].buffer.hasDynamicOffset = slots[i].dynamicOffset ? 1 : 0;
    entries[i].buffer.minBindingSize = slots[i].minBindingSize;
  }
  WGPUBindGroupLayoutDescriptor desc{};
  desc.label = toView(label);
  desc.entryCount = entries.size();
  desc.entries = entries.data();
  return device.scoped("creating bind group layout \"" + std::string(label) + "\"", [&] {
    return BindGroupLayoutHandle(wgpuDeviceCreateBindGroupLayout(device.get(), &desc));
  });
}

BindGroupHandle createBindGroup(const Device& device, WGPUBindGroupLayout layout,
                                std::span<const BufferBinding> bindings, std::string_view label) {
  std::vector<WGPUBindGroupEntry> entries(bindings.size());
  for (size_t i = 0; i < bindings.size(); ++i) {
    entries[i].binding = bindings[i].binding;
    entries[i].buffer = bindings[i].buffer;
    entries[i].offset = bindings[i].offset;
    entries[i].size = bindings[i].size;
  }
  WGPUBindGroupDescriptor desc{};
  desc.label = toView(label);
  desc.layout = layout;
  desc.entryCount = entries.size();
  desc.entries = entries.data();
  return device.scoped("creating bind group \"" + std::string(label) + "\"", [&] {
    return BindGroupHandle(wgpuDeviceCreateBindGroup(device.get(), &desc));
  });
}

ComputePipelineHandle createComputePipeline(const Device& device, WGPUShaderModule module,
                                            std::string_view entryPoint,
                                            std::span<const WGPUBindGroupLayout> layouts,
                                            std::string_view label,
                                            std::span<const OverrideConstant> constants) {
  const std::string what = "creating compute pipeline \"" + std::string(label) + "\"";
  WGPUPipelineLayoutDescriptor layoutDesc{};
  layoutDesc.label = toView(label);
  layoutDesc.bindGroupLayoutCount = layouts.size();
  layoutDesc.bindGroupLayouts = layouts.data();
  PipelineLayoutHandle pipelineLayout = device.scoped(what, [&] {
    return PipelineLayoutHandle(wgpuDeviceCreatePipelineLayout(device.get(), &layoutDesc));
  });
  WGPUComputePipelineDescriptor desc{};
  desc.label = toView(label);
  desc.layout = pipelineLayout.get();
  desc.compute.module = module;
  desc.compute.entryPoint = toView(entryPoint);
  std::vector<WGPUConstantEntry> entries(constants.size());
  for (size_t i = 0; i < constants.size(); ++i) {
    entries[i].key = toView(constants[i].name);
    entries[i].value = constants[i].value;
  }
  desc.compute.constantCount = entries.size();
  desc.compute.constants = entries.empty() ? nullptr : entries.data();
  return device.scoped(what, [&] {
    return ComputePipelineHandle(wgpuDeviceCreateComputePipeline(device.get(), &desc));
  });
}

}  // namespace rtwave::gpu
