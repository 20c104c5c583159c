// The layout of the webgpu.h structs and the values of its enums, as the compiler sees them in the
// same include/rtwave/gpu/webgpu.h the native build uses, exported as JSON for webgpu.js: no offset or
// enum value is copied by hand into JavaScript. {"structs": {"WGPUX": {"$size": n, "field": [offset,
// size]}}, "enums": {"WGPUX_Y": value}}.
#include <cstddef>
#include <string>

#include "rtwave/gpu/webgpu.h"

namespace {

std::string layoutJson() {
  std::string out = "{\"structs\":{";
  bool firstStruct = true;
  auto beginStruct = [&](const char* name, size_t size) {
    out += (firstStruct ? "\"" : "}, \"") + std::string(name) + "\":{\"$size\":" + std::to_string(size);
    firstStruct = false;
  };
  auto field = [&](const char* name, size_t offset, size_t size) {
    out += ",\"" + std::string(name) + "\":[" + std::to_string(offset) + "," + std::to_string(size) + "]";
  };
#define S(T) beginStruct(#T, sizeof(T));
#define F(T, f) field(#f, offsetof(T, f), sizeof(T::f));
#define CALLBACK_INFO(T) S(T) F(T, nextInChain) F(T, mode) F(T, callback) F(T, userdata1) F(T, userdata2)
  S(WGPUStringView) F(WGPUStringView, data) F(WGPUStringView, length)
  S(WGPUChainedStruct) F(WGPUChainedStruct, next) F(WGPUChainedStruct, sType)
  S(WGPUFutureWaitInfo) F(WGPUFutureWaitInfo, future) F(WGPUFutureWaitInfo, completed)
  S(WGPURequestAdapterOptions) F(WGPURequestAdapterOptions, featureLevel) F(WGPURequestAdapterOptions, powerPreference)
      F(WGPURequestAdapterOptions, forceFallbackAdapter)
  CALLBACK_INFO(WGPURequestAdapterCallbackInfo)
  CALLBACK_INFO(WGPURequestDeviceCallbackInfo)
  CALLBACK_INFO(WGPUDeviceLostCallbackInfo)
  CALLBACK_INFO(WGPUBufferMapCallbackInfo)
  CALLBACK_INFO(WGPUQueueWorkDoneCallbackInfo)
  CALLBACK_INFO(WGPUPopErrorScopeCallbackInfo)
  CALLBACK_INFO(WGPUCompilationInfoCallbackInfo)
  S(WGPUUncapturedErrorCallbackInfo) F(WGPUUncapturedErrorCallbackInfo, callback) F(WGPUUncapturedErrorCallbackInfo, userdata1)
      F(WGPUUncapturedErrorCallbackInfo, userdata2)
  S(WGPUAdapterInfo) F(WGPUAdapterInfo, vendor) F(WGPUAdapterInfo, architecture) F(WGPUAdapterInfo, device)
      F(WGPUAdapterInfo, description) F(WGPUAdapterInfo, backendType) F(WGPUAdapterInfo, adapterType)
      F(WGPUAdapterInfo, vendorID) F(WGPUAdapterInfo, deviceID) F(WGPUAdapterInfo, subgroupMinSize)
      F(WGPUAdapterInfo, subgroupMaxSize)
  S(WGPULimits)
#define L(f) F(WGPULimits, f)
  L(maxTextureDimension1D) L(maxTextureDimension2D) L(maxTextureDimension3D) L(maxTextureArrayLayers) L(maxBindGroups)
  L(maxBindGroupsPlusVertexBuffers) L(maxBindingsPerBindGroup) L(maxDynamicUniformBuffersPerPipelineLayout)
  L(maxDynamicStorageBuffersPerPipelineLayout) L(maxSampledTexturesPerShaderStage) L(maxSamplersPerShaderStage)
  L(maxStorageBuffersPerShaderStage) L(maxStorageTexturesPerShaderStage) L(maxUniformBuffersPerShaderStage)
  L(maxUniformBufferBindingSize) L(maxStorageBufferBindingSize) L(minUniformBufferOffsetAlignment)
  L(minStorageBufferOffsetAlignment) L(maxVertexBuffers) L(maxBufferSize) L(maxVertexAttributes)
  L(maxVertexBufferArrayStride) L(maxInterStageShaderVariables) L(maxColorAttachments) L(maxColorAttachmentBytesPerSample)
  L(maxComputeWorkgroupStorageSize) L(maxComputeInvocationsPerWorkgroup) L(maxComputeWorkgroupSizeX)
  L(maxComputeWorkgroupSizeY) L(maxComputeWorkgroupSizeZ) L(maxComputeWorkgroupsPerDimension)
#undef L
  S(WGPUSupportedFeatures) F(WGPUSupportedFeatures, featureCount) F(WGPUSupportedFeatures, features)
  S(WGPUDeviceDescriptor) F(WGPUDeviceDescriptor, label) F(WGPUDeviceDescriptor, requiredFeatureCount)
      F(WGPUDeviceDescriptor, requiredFeatures) F(WGPUDeviceDescriptor, requiredLimits) F(WGPUDeviceDescriptor, defaultQueue)
      F(WGPUDeviceDescriptor, deviceLostCallbackInfo) F(WGPUDeviceDescriptor, uncapturedErrorCallbackInfo)
  S(WGPUBufferDescriptor) F(WGPUBufferDescriptor, label) F(WGPUBufferDescriptor, usage) F(WGPUBufferDescriptor, size)
      F(WGPUBufferDescriptor, mappedAtCreation)
  S(WGPUShaderModuleDescriptor) F(WGPUShaderModuleDescriptor, nextInChain) F(WGPUShaderModuleDescriptor, label)
  S(WGPUShaderSourceWGSL) F(WGPUShaderSourceWGSL, chain) F(WGPUShaderSourceWGSL, code)
  S(WGPUCompilationInfo) F(WGPUCompilationInfo, nextInChain) F(WGPUCompilationInfo, messageCount) F(WGPUCompilationInfo, messages)
  S(WGPUCompilationMessage) F(WGPUCompilationMessage, nextInChain) F(WGPUCompilationMessage, message)
      F(WGPUCompilationMessage, type) F(WGPUCompilationMessage, lineNum) F(WGPUCompilationMessage, linePos)
      F(WGPUCompilationMessage, offset) F(WGPUCompilationMessage, length)
  S(WGPUBufferBindingLayout) F(WGPUBufferBindingLayout, type) F(WGPUBufferBindingLayout, hasDynamicOffset)
      F(WGPUBufferBindingLayout, minBindingSize)
  S(WGPUSamplerBindingLayout) F(WGPUSamplerBindingLayout, type)
  S(WGPUTextureBindingLayout) F(WGPUTextureBindingLayout, sampleType) F(WGPUTextureBindingLayout, viewDimension)
      F(WGPUTextureBindingLayout, multisampled)
  S(WGPUStorageTextureBindingLayout) F(WGPUStorageTextureBindingLayout, access) F(WGPUStorageTextureBindingLayout, format)
      F(WGPUStorageTextureBindingLayout, viewDimension)
  S(WGPUBindGroupLayoutEntry) F(WGPUBindGroupLayoutEntry, binding) F(WGPUBindGroupLayoutEntry, visibility)
      F(WGPUBindGroupLayoutEntry, buffer) F(WGPUBindGroupLayoutEntry, sampler) F(WGPUBindGroupLayoutEntry, texture)
      F(WGPUBindGroupLayoutEntry, storageTexture)
  S(WGPUBindGroupLayoutDescriptor) F(WGPUBindGroupLayoutDescriptor, label) F(WGPUBindGroupLayoutDescriptor, entryCount)
      F(WGPUBindGroupLayoutDescriptor, entries)
  S(WGPUBindGroupEntry) F(WGPUBindGroupEntry, binding) F(WGPUBindGroupEntry, buffer) F(WGPUBindGroupEntry, offset)
      F(WGPUBindGroupEntry, size) F(WGPUBindGroupEntry, sampler) F(WGPUBindGroupEntry, textureView)
  S(WGPUBindGroupDescriptor) F(WGPUBindGroupDescriptor, label) F(WGPUBindGroupDescriptor, layout)
      F(WGPUBindGroupDescriptor, entryCount) F(WGPUBindGroupDescriptor, entries)
  S(WGPUPipelineLayoutDescriptor) F(WGPUPipelineLayoutDescriptor, label) F(WGPUPipelineLayoutDescriptor, bindGroupLayoutCount)
      F(WGPUPipelineLayoutDescriptor, bindGroupLayouts)
  S(WGPUConstantEntry) F(WGPUConstantEntry, key) F(WGPUConstantEntry, value)
  S(WGPUComputeState) F(WGPUComputeState, module) F(WGPUComputeState, entryPoint) F(WGPUComputeState, constantCount)
      F(WGPUComputeState, constants)
  S(WGPUComputePipelineDescriptor) F(WGPUComputePipelineDescriptor, label) F(WGPUComputePipelineDescriptor, layout)
      F(WGPUComputePipelineDescriptor, compute)
  S(WGPUCommandEncoderDescriptor) F(WGPUCommandEncoderDescriptor, label)
  S(WGPUPassTimestampWrites) F(WGPUPassTimestampWrites, querySet) F(WGPUPassTimestampWrites, beginningOfPassWriteIndex)
      F(WGPUPassTimestampWrites, endOfPassWriteIndex)
  S(WGPUComputePassDescriptor) F(WGPUComputePassDescriptor, label) F(WGPUComputePassDescriptor, timestampWrites)
  S(WGPUCommandBufferDescriptor) F(WGPUCommandBufferDescriptor, label)
  S(WGPUQuerySetDescriptor) F(WGPUQuerySetDescriptor, label) F(WGPUQuerySetDescriptor, type) F(WGPUQuerySetDescriptor, count)
  S(WGPUExtent3D) F(WGPUExtent3D, width) F(WGPUExtent3D, height) F(WGPUExtent3D, depthOrArrayLayers)
  S(WGPUOrigin3D) F(WGPUOrigin3D, x) F(WGPUOrigin3D, y) F(WGPUOrigin3D, z)
  S(WGPUTexelCopyBufferLayout) F(WGPUTexelCopyBufferLayout, offset) F(WGPUTexelCopyBufferLayout, bytesPerRow)
      F(WGPUTexelCopyBufferLayout, rowsPerImage)
  S(WGPUTexelCopyBufferInfo) F(WGPUTexelCopyBufferInfo, layout) F(WGPUTexelCopyBufferInfo, buffer)
  S(WGPUTexelCopyTextureInfo) F(WGPUTexelCopyTextureInfo, texture) F(WGPUTexelCopyTextureInfo, mipLevel)
      F(WGPUTexelCopyTextureInfo, origin) F(WGPUTexelCopyTextureInfo, aspect)
#undef CALLBACK_INFO
#undef F
#undef S
  out += "}},\"enums\":{";
  bool firstEnum = true;
  auto value = [&](const char* name, unsigned long long v) {
    out += (firstEnum ? "\"" : ",\"") + std::string(name) + "\":" + std::to_string(v);
    firstEnum = false;
  };
#define E(name) value(#name, static_cast<unsigned long long>(name));
  E(WGPUAdapterType_DiscreteGPU) E(WGPUAdapterType_IntegratedGPU) E(WGPUAdapterType_CPU) E(WGPUAdapterType_Unknown)
  E(WGPUBackendType_WebGPU)
  E(WGPUBufferBindingType_BindingNotUsed) E(WGPUBufferBindingType_Undefined) E(WGPUBufferBindingType_Uniform)
  E(WGPUBufferBindingType_Storage) E(WGPUBufferBindingType_ReadOnlyStorage)
  E(WGPUSamplerBindingType_BindingNotUsed) E(WGPUSamplerBindingType_Undefined) E(WGPUSamplerBindingType_Filtering)
  E(WGPUSamplerBindingType_NonFiltering) E(WGPUSamplerBindingType_Comparison)
  E(WGPUTextureSampleType_BindingNotUsed) E(WGPUTextureSampleType_Undefined) E(WGPUTextureSampleType_Float)
  E(WGPUTextureSampleType_UnfilterableFloat) E(WGPUTextureSampleType_Depth) E(WGPUTextureSampleType_Sint)
  E(WGPUTextureSampleType_Uint)
  E(WGPUStorageTextureAccess_BindingNotUsed) E(WGPUStorageTextureAccess_Undefined) E(WGPUStorageTextureAccess_WriteOnly)
  E(WGPUStorageTextureAccess_ReadOnly) E(WGPUStorageTextureAccess_ReadWrite)
  E(WGPUCompilationInfoRequestStatus_Success) E(WGPUCompilationMessageType_Error) E(WGPUCompilationMessageType_Warning)
  E(WGPUCompilationMessageType_Info)
  E(WGPUDeviceLostReason_Unknown) E(WGPUDeviceLostReason_Destroyed)
  E(WGPUErrorFilter_Validation) E(WGPUErrorFilter_OutOfMemory) E(WGPUErrorFilter_Internal)
  E(WGPUErrorType_NoError) E(WGPUErrorType_Validation) E(WGPUErrorType_OutOfMemory) E(WGPUErrorType_Internal)
  E(WGPUErrorType_Unknown)
  E(WGPUFeatureName_TimestampQuery) E(WGPUFeatureName_ShaderF16) E(WGPUFeatureName_Subgroups)
  E(WGPUFeatureName_BGRA8UnormStorage) E(WGPUFeatureName_Float32Filterable) E(WGPUFeatureName_IndirectFirstInstance)
  E(WGPUMapAsyncStatus_Success) E(WGPUMapAsyncStatus_Error) E(WGPUMapAsyncStatus_Aborted)
  E(WGPUPopErrorScopeStatus_Success) E(WGPUPopErrorScopeStatus_Error)
  E(WGPUPowerPreference_Undefined) E(WGPUPowerPreference_LowPower) E(WGPUPowerPreference_HighPerformance)
  E(WGPUQueryType_Occlusion) E(WGPUQueryType_Timestamp)
  E(WGPUQueueWorkDoneStatus_Success) E(WGPUQueueWorkDoneStatus_Error)
  E(WGPURequestAdapterStatus_Success) E(WGPURequestAdapterStatus_Unavailable) E(WGPURequestAdapterStatus_Error)
  E(WGPURequestDeviceStatus_Success) E(WGPURequestDeviceStatus_Error)
  E(WGPUSType_ShaderSourceWGSL)
  E(WGPUStatus_Success) E(WGPUStatus_Error)
  E(WGPUWaitStatus_Success) E(WGPUWaitStatus_TimedOut) E(WGPUWaitStatus_Error)
  E(WGPUTextureAspect_Undefined) E(WGPUTextureAspect_All) E(WGPUTextureAspect_StencilOnly) E(WGPUTextureAspect_DepthOnly)
  E(WGPUTextureViewDimension_Undefined) E(WGPUTextureViewDimension_1D) E(WGPUTextureViewDimension_2D)
  E(WGPUTextureViewDimension_2DArray) E(WGPUTextureViewDimension_Cube) E(WGPUTextureViewDimension_CubeArray)
  E(WGPUTextureViewDimension_3D)
  E(WGPUTextureFormat_Undefined) E(WGPUTextureFormat_R32Float) E(WGPUTextureFormat_RGBA8Unorm) E(WGPUTextureFormat_RGBA8UnormSrgb)
  E(WGPUTextureFormat_BGRA8Unorm) E(WGPUTextureFormat_BGRA8UnormSrgb) E(WGPUTextureFormat_RGBA16Float)
  E(WGPUTextureFormat_RGBA32Float)
  E(WGPUMapMode_Read) E(WGPUMapMode_Write)
#undef E
  value("WGPU_STRLEN", WGPU_STRLEN);
  value("WGPU_WHOLE_SIZE", WGPU_WHOLE_SIZE);
  value("WGPU_WHOLE_MAP_SIZE", WGPU_WHOLE_MAP_SIZE);
  value("WGPU_QUERY_SET_INDEX_UNDEFINED", WGPU_QUERY_SET_INDEX_UNDEFINED);
  value("WGPU_LIMIT_U32_UNDEFINED", WGPU_LIMIT_U32_UNDEFINED);
  out += "}}";
  return out;
}

}  // namespace

extern "C" __attribute__((export_name("rtw_webgpu_layout"))) const char* rtwWebgpuLayout() {
  static const std::string json = layoutJson();
  return json.c_str();
}
