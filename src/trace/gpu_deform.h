// The GPU side of SPEC §9's deformation, owned by GpuScene: DEFORM (deform.wgsl) skins and morphs
// every deforming mesh into the scene data, and the BLAS refit (blas_refit.wgsl) fits each such
// mesh's BLAS to it and hands the TLAS build the new mesh bounds. Static meshes are in neither list.
//
// Rebuild policy: refit only, never a rebuild. The tree keeps the topology of the pose it was built
// for (the scene's pose at load, time 0), and its cost grows as the mesh moves away from it:
// tests/trace/deform_gpu_test.cpp measures the nodes a ray visits in refitted trees against fresh
// builds of the same poses (1.03-1.04x on a banner folding into a wave; BENCHMARKS.md).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rtwave/accel/scene_accel.h"
#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/trace/gpu_scene.h"

namespace rtwave {

class GpuDeformer {
 public:
  // `sceneData`, `blas` and `work` are GpuScene's buffers; `meshBoundsWord` is where the TLAS build
  // work buffer holds the mesh bounds.
  GpuDeformer(const gpu::Device& device, const Scene& scene, const SceneAccel& accel, const GpuSceneInfo& info,
              const gpu::Buffer& sceneData, const gpu::Buffer& blas, const gpu::Buffer& work, uint32_t meshBoundsWord);

  // Uploads the pose's morph weights and joint matrices (evaluatePose of the scene's animation); with
  // `open`, motion blur: DEFORM also writes the vertices at `open` into the open-key copy of the
  // positions, and the refit bounds both.
  void setPose(const ScenePose& pose, const ScenePose* open);
  [[nodiscard]] bool deforms(uint32_t mesh) const;
  void recordDeform(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* timestamps) const;
  void recordRefit(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* timestamps) const;

 private:
  const gpu::Device* device_;
  struct PoseLayout {
    uint32_t node, targets;
    bool skinned;
  };
  std::vector<PoseLayout> poseLayout_;  // per deformation: what setPose uploads for it
  std::vector<bool> deformedMesh_;
  bool blur_ = false;
  std::vector<uint32_t> packPose(const ScenePose& pose) const;
  void uploadRefitParams();
  std::vector<uint32_t> poseWeightWord_, poseMatrixWord_;
  uint32_t poseWords_ = 0, vertexThreads_ = 0;
  struct Level {
    uint32_t ringEntry, count;
  };
  uint32_t leafCount_ = 0;
  std::vector<Level> levels_;  // deepest first
  std::vector<std::array<uint32_t, 8>> refitParams;  // RefitParams, one per ring entry
  uint32_t paramStride_ = 256;
  uint32_t motionPositionWord_ = 0;
  gpu::Buffer deformParams_, openParams_, deformData_, pose_, openPose_, refitParams_, entries_, boxes_;
  gpu::BindGroupLayoutHandle deformLayout_, refitLayout_;
  gpu::BindGroupHandle deformGroup_, openGroup_, refitGroup_;
  gpu::ShaderModuleHandle deformModule_, refitModule_;
  gpu::ComputePipelineHandle deform_, refitLeaves_, refitNodes_;
};

}  // namespace rtwave
