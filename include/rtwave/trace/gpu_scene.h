// The scene on the GPU: bind group 1 of every rtwave kernel (scene info, TLAS and instances, BLAS
// records, scene data), and the TLAS build that refreshes its TLAS part every frame
// (src/accel/tlas_build.wgsl).
//
// Buffers (all rows are 16 bytes, read as vec4<u32> and bitcast):
//   accel:     TLAS nodes (4 rows each, BvhNode, root first) | the same widened (BvhWideNode) |
//              instance records (7 rows each, InstanceRecord)
//   blas:      SceneAccel::blasRecords, 3 rows each (BlasNode or BvhTriangle)
//   sceneData: u32 words: mesh records | indices | positions | normals | uvs | colours | tangents |
//              triangle materials |
//              materials | punctual lights (16 words each) | emissive triangles (instance, primitive), their power CDF,
//              light tree and trails | the CDFs choosing lights | environment texels
//              (RGB floats) and CDFs | texture records | texels (RGBA8)
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rtwave/accel/scene_accel.h"
#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/gpu/timestamps.h"
#include "rtwave/scene.h"

namespace rtwave {

// Mirrors struct RtSceneInfo in src/trace/rt_scene.wgsl, field for field (16-byte rows).
struct GpuSceneInfo {
  uint32_t instanceCount, tlasPaddedCount, tlasDepth, tlasWideRow;
  uint32_t instanceRow, meshWord, indexWord, normalWord;
  uint32_t uvWord, triangleMaterialWord, materialWord, textureWord;
  uint32_t texelWord, materialCount, textureCount, positionWord;
  uint32_t colorWord, envWidth, envHeight, envTexelWord;        // envWidth 0: a uniform environment
  uint32_t envMarginalWord, envConditionalWord, lightCount, lightWord;
  uint32_t lightCdfWord;
  float lightTotalPower;  // sum of the emissive triangles' powers (luminance x area x pi x sides)
  float sunCosHalfAngle;  // cosine of the sun disc's angular radius (1: a point)
  uint32_t pad0;          // where WGSL aligns the vec3 that follows
  float sunDirection[3];
  uint32_t sunEnabled;
  float sunColor[3], envIntensity;
  float ambient[3];         // Environment::mean()
  uint32_t punctualCount;   // KHR_lights_punctual lights
  float envColor[3];        // the uniform environment (without intensity)
  uint32_t punctualWord;
  uint32_t tangentWord;
  uint32_t albedoTableWord;  // the microfacet albedo tables (src/trace/albedo_tables.h)
  // Motion blur (SPEC §9): the shutter in scene seconds (open == close: none; both the frame's time),
  // the open key of moving instances (3 accel rows each, after the instance records) and of deformed
  // vertices (a copy of the positions section); kNoMotion where the scene has nothing that moves.
  float shutterOpen, shutterClose;
  uint32_t motionInstanceRow, motionPositionWord;
  // Choosing lights (rt_lights.wgsl): the light tree's nodes and each emissive triangle's trail
  // through it (kNoLightTree: none), and the CDF over the kinds of light then over punctual lights.
  uint32_t lightTreeWord, lightTrailWord;
  uint32_t lightSelectWord;
  uint32_t pad[3];
};
static_assert(sizeof(GpuSceneInfo) == 224);
static_assert(offsetof(GpuSceneInfo, sunDirection) % 16 == 0 && offsetof(GpuSceneInfo, sunColor) % 16 == 0 &&
                  offsetof(GpuSceneInfo, ambient) % 16 == 0 && offsetof(GpuSceneInfo, envColor) % 16 == 0,
              "WGSL aligns a vec3f to 16 bytes");

inline constexpr uint32_t kNoMotion = 0xFFFFFFFFu;
inline constexpr uint32_t kNoLightTree = 0xFFFFFFFFu;
// A light-tree node in sceneData (src/accel/light_tree.h): bounds lo, power, bounds hi, the normals'
// cone (cosine), its axis, and a link word: a leaf's light or an interior node's second child, with
// these flags.
inline constexpr uint32_t kLightTreeNodeWords = 12;
inline constexpr uint32_t kLightTreeLeaf = 1u << 31;
inline constexpr uint32_t kLightTreeTwoSided = 1u << 30;
// Instance mask-word bits (beside Instance::mask and kInstanceAlphaTested): its transform moves over
// the shutter (its open key in the accel motion rows), its mesh deforms (open vertices in sceneData).
inline constexpr uint32_t kInstanceMoving = 1u << 9;
inline constexpr uint32_t kInstanceDeforming = 1u << 10;

// Words per record in sceneData (mirrored in rt_scene.wgsl and rt_materials.wgsl).
inline constexpr uint32_t kMeshRecordWords = 12;
// A mesh record's attributes word: the optional vertex attributes the mesh has. A mesh stores only
// those, so one without colours, tangents, normals or UVs takes no bytes for them.
inline constexpr uint32_t kMeshHasColors = 1, kMeshHasTangents = 2, kMeshHasNormals = 4, kMeshHasUvs = 8;
// Words per element of sceneData's geometry sections.
inline constexpr uint32_t kIndexWordsPerTriangle = 3, kPositionWords = 3, kNormalWords = 3, kUvWords = 2, kColorWords = 4,
                          kTangentWords = 4, kTriangleMaterialWords = 1;

// Where a mesh's data sits in sceneData's geometry sections, in elements of each section (a mesh
// record holds these, in this order): its first index word, first vertex (positions), first normal,
// first UV, first triangle (triangle materials), its counts, which attributes it has (kMeshHas*),
// first colour and first tangent. An attribute the mesh lacks has no elements and its first is 0.
struct MeshSections {
  uint32_t firstIndexWord = 0, firstVertex = 0, firstNormal = 0, firstUv = 0, firstTriangle = 0;
  uint32_t triangleCount = 0, vertexCount = 0, attributes = 0, firstColor = 0, firstTangent = 0;
};
// Every mesh's sections, and each section's total elements.
struct SceneSections {
  std::vector<MeshSections> meshes;
  uint64_t indexWords = 0, vertices = 0, normals = 0, uvs = 0, colors = 0, tangents = 0, triangles = 0;
  [[nodiscard]] uint64_t words() const {
    return indexWords + kPositionWords * vertices + kNormalWords * normals + kUvWords * uvs + kColorWords * colors +
           kTangentWords * tangents + kTriangleMaterialWords * triangles;
  }
};
// The sections of `scene`'s meshes, as GpuScene lays them out. Throws rtwave::Error where a section's
// element count passes what a 32-bit index can address.
SceneSections layoutSceneSections(const Scene& scene);
// The bytes an environment map of w x h takes in sceneData: its RGB texels and the CDFs that sample it.
inline uint64_t environmentMapBytes(uint64_t w, uint64_t h) { return (w + 2) * (h + 1) * 16; }
inline constexpr uint32_t kMaterialFactorWords = 48;   // then 8 words per TextureSlot
inline constexpr uint32_t kMaterialRecordWords = kMaterialFactorWords + 8 * uint32_t(kTextureSlotCount);
inline constexpr uint32_t kTextureRecordWords = 20;
inline constexpr uint32_t kPunctualLightWords = 16;  // type, position, direction, intensity, range, cos inner/outer  // width, height, mips, srgb, 16 mip offsets
inline constexpr uint32_t kMaxTextureMips = 16;

// What the GPU TLAS build produced, read back (tests).
struct GpuTlas {
  std::vector<uint32_t> sortedCodes, sortedInstances;  // paddedCount each
  std::vector<Aabb> worldBounds;                        // per instance
  std::vector<BvhNode> nodes;                           // as many as TlasBuild::nodes
  std::vector<BvhWideNode> wideNodes;                   // as many again
};

class GpuDeformer;

class GpuScene {
 public:
  // Uploads everything. Throws rtwave::Error when a buffer would exceed the device's limits
  // (textures are first shrunk by dropping their largest mip levels; see notes()).
  GpuScene(const gpu::Device& device, const Scene& scene, const SceneAccel& accel);
  ~GpuScene();

  // New transforms for the same instances (same meshes); the next recordTlasBuild uses them.
  void setInstances(const std::vector<Instance>& instances);
  // Whether meshes deform (skins, morph targets): recordDeformation then has work.
  [[nodiscard]] bool deforms() const noexcept { return deformer_ != nullptr; }
  // The scene at `pose` (evaluatePose(scene.animation, t)): its moved instances now (setInstances),
  // its deforming meshes at the next recordDeformation. `scene` is the one uploaded.
  void setPose(const Scene& scene, const ScenePose& pose);
  // Motion blur over a shutter from `openTime` to `closeTime` (scene seconds): the scene at `close`
  // as setPose gives it, and each moving instance's transform and deforming mesh's vertices at
  // `open` too, for TRACE to interpolate at each ray's time. setPose ends it.
  void setMotion(const Scene& scene, const ScenePose& open, const ScenePose& close, double openTime, double closeTime);
  // Records DEFORM and the BLAS refit (SPEC §9) as two compute passes; nothing without deforming meshes.
  void recordDeformation(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* deformTimestamps = nullptr,
                         const WGPUPassTimestampWrites* refitTimestamps = nullptr) const;
  // Records the TLAS build (SPEC §3) into `encoder`, as compute passes labelled "TLAS build".
  void recordTlasBuild(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* timestamps = nullptr) const;

  [[nodiscard]] WGPUBindGroupLayout layout() const noexcept { return layout_.get(); }
  [[nodiscard]] WGPUBindGroup bindGroup() const noexcept { return group_.get(); }
  [[nodiscard]] const GpuSceneInfo& info() const noexcept { return info_; }
  [[nodiscard]] const std::vector<std::string>& notes() const noexcept { return notes_; }
  // The bytes of group 1's storage bindings, as SceneFootprint predicts them.
  struct BindingBytes {
    uint64_t accel, blas, sceneData;
  };
  [[nodiscard]] BindingBytes bindingBytes() const noexcept { return {accel_.size(), blas_.size(), sceneData_.size()}; }
  [[nodiscard]] uint32_t buildDispatchCount() const noexcept { return uint32_t(steps_.size()); }

  // Blocks: the TLAS as the last recorded build left it.
  GpuTlas readTlas() const;
  // Blocks: mesh `mesh`'s vertex positions and every BLAS record, as the GPU holds them (tests: what
  // DEFORM and the refit wrote).
  std::vector<Vec3> readPositions(uint32_t mesh) const;
  std::vector<BlasRecord> readBlasRecords() const;

  // The bind group layout of group 1 (same for every scene).
  static gpu::BindGroupLayoutHandle createLayout(const gpu::Device& device);
  // Storage buffers that layout binds (counted against maxStorageBuffersPerShaderStage).
  static constexpr uint32_t kStorageBindings = 3;

 private:
  struct Step {
    WGPUComputePipeline pipeline;
    uint32_t threads;
    uint32_t groupSize;
    uint32_t ringIndex;  // entry of the build-parameter ring
  };
  const gpu::Device* device_;
  GpuSceneInfo info_{};
  uint32_t meshCount_ = 0;
  uint32_t tlasNodeCount_ = 0;  // TLAS nodes at the start of the accel buffer
  gpu::Buffer infoBuffer_, accel_, blas_, sceneData_;
  gpu::Buffer work_, centroidBounds_, buildParams_;
  gpu::BindGroupLayoutHandle layout_, buildLayout_;
  gpu::BindGroupHandle group_, buildGroup_;
  gpu::ShaderModuleHandle buildModule_;
  gpu::ComputePipelineHandle reset_, bounds_, morton_, sort_, sortLocal_, refit_, ploc_, plocInit_, plocNearest_,
      plocCount_, plocScan_, plocWrite_, widen_;
  std::vector<Step> steps_;
  std::vector<uint32_t> meshRoots_;  // BLAS root record per mesh
  std::vector<uint32_t> firstVertex_;  // per mesh, and the total at the end
  std::vector<bool> meshAlphaTested_;
  uint32_t paramStride_ = 256;
  std::vector<std::string> notes_;
  std::unique_ptr<GpuDeformer> deformer_;
  bool blurred_ = false;  // the instance records carry setMotion's motion bits
  void setShutter(double openTime, double closeTime);  // uploads the info when it changes
};

}  // namespace rtwave
