#include "rtwave/trace/ray_query.h"

#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave_wgsl.h"
#include "trace/module_source.h"

namespace rtwave {

RayQueryProgram::RayQueryProgram(const gpu::Device& device, std::string_view userWgsl, std::string userFile,
                                 WGPUBindGroupLayout userLayout, const RayQueryOptions& options) {
  const ModuleSource source(userWgsl, userFile, {{"rtwave/rt_scene.wgsl", wgsl::rt_scene}, {"rtwave/rt_materials.wgsl", wgsl::rt_materials},
                                                          {"rtwave/rt_microfacet.wgsl", wgsl::rt_microfacet}});
  module_ = gpu::createShaderModule(device, source.text(), userFile, source.mapper());
  sceneLayout_ = GpuScene::createLayout(device);
  const WGPUBindGroupLayout layouts[] = {userLayout, sceneLayout_.get()};
  const gpu::OverrideConstant constants[] = {{"RT_ORDERED", options.orderedTraversal ? 1.0 : 0.0}};
  pipeline_ = gpu::createComputePipeline(device, module_.get(), options.entryPoint, layouts,
                                         userFile + ":" + options.entryPoint, constants);
}

void RayQueryProgram::dispatch(WGPUCommandEncoder encoder, const GpuScene& scene, WGPUBindGroup userGroup,
                               uint32_t x, uint32_t y, uint32_t z, const WGPUPassTimestampWrites* timestamps) const {
  gpu::ComputePass pass(encoder, "ray query", timestamps);
  pass.pipeline(pipeline_.get()).bindGroup(0, userGroup).bindGroup(1, scene.bindGroup()).dispatch(x, y, z);
}

}  // namespace rtwave
