// Ray queries from a plain compute shader: the user's WGSL calls rtTraceClosest(ray) / rtTraceAny(ray)
// (src/trace/rt_scene.wgsl) against the same TLAS and BLAS the wavefront pipeline traces.
//
// Bindings: @group(1) is rtwave's scene (GpuScene); the user's own bindings live in @group(0), laid out
// by the bind group layout the user passes in.
#pragma once

#include <string>
#include <string_view>

#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/trace/gpu_scene.h"

namespace rtwave {

struct RayQueryOptions {
  std::string entryPoint = "main";
  bool orderedTraversal = true;  // false: unordered (left child first), for comparisons
};

class RayQueryProgram {
 public:
  // Compiles `userWgsl` (named `userFile` in messages) with rtwave's traversal. Throws gpu::ShaderError
  // with lines and columns in the user's file.
  RayQueryProgram(const gpu::Device& device, std::string_view userWgsl, std::string userFile,
                  WGPUBindGroupLayout userLayout, const RayQueryOptions& options = {});

  // Records one dispatch in its own compute pass.
  void dispatch(WGPUCommandEncoder encoder, const GpuScene& scene, WGPUBindGroup userGroup, uint32_t x,
                uint32_t y = 1, uint32_t z = 1, const WGPUPassTimestampWrites* timestamps = nullptr) const;

 private:
  gpu::BindGroupLayoutHandle sceneLayout_;
  gpu::ShaderModuleHandle module_;
  gpu::ComputePipelineHandle pipeline_;
};

}  // namespace rtwave
