// One list of WGPULimits' fields, used to initialise a request to "undefined" and to print limits.
#pragma once

#include "rtwave/gpu/webgpu.h"

// X(type, field): every field of WGPULimits after nextInChain, in declaration order.
#define RTWAVE_WGPU_LIMITS(X)                          \
  X(uint32_t, maxTextureDimension1D)                   \
  X(uint32_t, maxTextureDimension2D)                   \
  X(uint32_t, maxTextureDimension3D)                   \
  X(uint32_t, maxTextureArrayLayers)                   \
  X(uint32_t, maxBindGroups)                           \
  X(uint32_t, maxBindGroupsPlusVertexBuffers)          \
  X(uint32_t, maxBindingsPerBindGroup)                 \
  X(uint32_t, maxDynamicUniformBuffersPerPipelineLayout) \
  X(uint32_t, maxDynamicStorageBuffersPerPipelineLayout) \
  X(uint32_t, maxSampledTexturesPerShaderStage)        \
  X(uint32_t, maxSamplersPerShaderStage)               \
  X(uint32_t, maxStorageBuffersPerShaderStage)         \
  X(uint32_t, maxStorageTexturesPerShaderStage)        \
  X(uint32_t, maxUniformBuffersPerShaderStage)         \
  X(uint64_t, maxUniformBufferBindingSize)             \
  X(uint64_t, maxStorageBufferBindingSize)             \
  X(uint32_t, minUniformBufferOffsetAlignment)         \
  X(uint32_t, minStorageBufferOffsetAlignment)         \
  X(uint32_t, maxVertexBuffers)                        \
  X(uint64_t, maxBufferSize)                           \
  X(uint32_t, maxVertexAttributes)                     \
  X(uint32_t, maxVertexBufferArrayStride)              \
  X(uint32_t, maxInterStageShaderVariables)            \
  X(uint32_t, maxColorAttachments)                     \
  X(uint32_t, maxColorAttachmentBytesPerSample)        \
  X(uint32_t, maxComputeWorkgroupStorageSize)          \
  X(uint32_t, maxComputeInvocationsPerWorkgroup)       \
  X(uint32_t, maxComputeWorkgroupSizeX)                \
  X(uint32_t, maxComputeWorkgroupSizeY)                \
  X(uint32_t, maxComputeWorkgroupSizeZ)                \
  X(uint32_t, maxComputeWorkgroupsPerDimension)        \
  X(uint32_t, maxImmediateSize)                        \
  X(uint32_t, maxStorageBuffersInVertexStage)          \
  X(uint32_t, maxStorageTexturesInVertexStage)         \
  X(uint32_t, maxStorageBuffersInFragmentStage)        \
  X(uint32_t, maxStorageTexturesInFragmentStage)

namespace rtwave::gpu {

// Every field "undefined": the device then gets WebGPU's default for it.
inline WGPULimits undefinedLimits() {
  WGPULimits limits{};
#define RTWAVE_UNDEFINE(type, field) limits.field = static_cast<type>(-1);
  RTWAVE_WGPU_LIMITS(RTWAVE_UNDEFINE)
#undef RTWAVE_UNDEFINE
  return limits;
}

}  // namespace rtwave::gpu
