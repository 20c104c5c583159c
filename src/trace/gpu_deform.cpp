#include "trace/gpu_deform.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "gpu/commands.h"
#include "rtwave/error.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave_wgsl.h"

namespace rtwave {

namespace {

constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr uint32_t kDeformRecordWords = 16;  // DEFORM_RECORD in deform.wgsl
constexpr uint32_t kNodeEntryWords = 8;      // NODE_ENTRY in blas_refit.wgsl
constexpr uint32_t kLeafEntryWords = 4;      // LEAF_ENTRY
constexpr uint32_t kGroupSize = 64;

struct DeformParams {  // deform.wgsl
  uint32_t deformationCount, threads, positionWord, normalWord, tangentWord, pad[3];
};
struct RefitParams {  // blas_refit.wgsl
  uint32_t firstEntry, count, indexWord, positionWord, meshWord, meshBoundsWord, motionPositionWord, pad;
};
static_assert(sizeof(RefitParams) == 32);

template <typename V>
uint32_t appendFloats(std::vector<uint32_t>& words, const std::vector<V>& values) {
  if (values.empty()) return kNone;
  const uint32_t at = uint32_t(words.size());
  const size_t n = sizeof(V) / 4;
  words.resize(words.size() + values.size() * n);
  std::memcpy(&words[at], values.data(), values.size() * sizeof(V));
  return at;
}

void dispatch1D(gpu::ComputePass& pass, const gpu::Device& device, uint32_t threads) {
  const std::array<uint32_t, 2> grid = gpu::groupGrid(device, threads, kGroupSize);
  pass.dispatch(grid[0], grid[1]);
}

}  // namespace

GpuDeformer::GpuDeformer(const gpu::Device& device, const Scene& scene, const SceneAccel& accel, const GpuSceneInfo& info,
                         const gpu::Buffer& sceneData, const gpu::Buffer& blas, const gpu::Buffer& work, uint32_t meshBoundsWord)
    : device_(&device) {
  const std::vector<MeshDeformation>& deformations = scene.animation.deformations;
  using namespace gpu;
  const SceneSections sections = layoutSceneSections(scene);

  // DEFORM's records and data; the pose's layout.
  std::vector<uint32_t> data(deformations.size() * kDeformRecordWords, 0u);
  for (size_t d = 0; d < deformations.size(); ++d) {
    const MeshDeformation& def = deformations[d];
    const Skin* skin = def.skin < scene.animation.skins.size() ? &scene.animation.skins[def.skin] : nullptr;
    const auto field = [&](uint32_t k, uint32_t value) { data[d * kDeformRecordWords + k] = value; };
    field(0, vertexThreads_);
    field(1, uint32_t(def.restPositions.size()));
    const MeshSections& mesh = sections.meshes[def.mesh];
    field(2, mesh.firstVertex);
    field(3, appendFloats(data, def.restPositions));
    field(4, appendFloats(data, def.restNormals));
    field(5, appendFloats(data, def.restTangents));
    field(6, uint32_t(def.targets.size()));
    std::vector<uint32_t> targetWords;
    for (const MeshDeformation::Target& t : def.targets)
      targetWords.insert(targetWords.end(), {appendFloats(data, t.positions), appendFloats(data, t.normals), appendFloats(data, t.tangents)});
    field(7, uint32_t(data.size()));
    data.insert(data.end(), targetWords.begin(), targetWords.end());
    const bool skinned = skin != nullptr && def.influences > 0;
    field(8, skinned ? def.influences : 0u);
    field(9, uint32_t(data.size()));
    if (skinned) data.insert(data.end(), def.joints.begin(), def.joints.end());
    field(10, skinned ? appendFloats(data, def.weights) : kNone);
    poseWeightWord_.push_back(poseWords_);
    field(11, poseWords_);
    poseWords_ += uint32_t(def.targets.size());
    poseMatrixWord_.push_back(poseWords_);
    field(12, poseWords_);
    const uint32_t matrices = skinned ? uint32_t(skin->joints.size()) + 1 : 0;
    field(13, matrices);
    poseWords_ += 12 * matrices;
    field(14, mesh.attributes & kMeshHasNormals ? mesh.firstNormal : kNone);
    field(15, mesh.attributes & kMeshHasTangents ? mesh.firstTangent : kNone);
    vertexThreads_ += uint32_t(def.restPositions.size());
    poseLayout_.push_back({def.node, uint32_t(def.targets.size()), skinned});
  }
  const WGPUBufferUsage storage = WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst;
  if (uint64_t(data.size()) * 4 > device.limits().maxStorageBufferBindingSize)
    throw Error("the scene's deforming meshes need " + std::to_string(uint64_t(data.size()) * 4) +
                " bytes of rest vertices, morph targets and skin weights, over the device's maxStorageBufferBindingSize of " +
                std::to_string(device.limits().maxStorageBufferBindingSize));
  deformData_ = Buffer::create(device, data.size() * 4, storage, "deformation data");
  uploadArray<uint32_t>(device, deformData_, data);
  pose_ = Buffer::create(device, std::max<uint64_t>(poseWords_, 1) * 4, storage, "deformation pose");
  openPose_ = Buffer::create(device, std::max<uint64_t>(poseWords_, 1) * 4, storage, "deformation pose at shutter open");
  const DeformParams deformParams{uint32_t(deformations.size()), vertexThreads_, info.positionWord, info.normalWord, info.tangentWord, {}};
  deformParams_ = Buffer::create(device, sizeof deformParams, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "deform params");
  upload(device, deformParams_, std::as_bytes(std::span(&deformParams, 1)));
  // The open key: positions only, into the copy of the positions section.
  motionPositionWord_ = info.motionPositionWord;
  const DeformParams openParams{uint32_t(deformations.size()), vertexThreads_, info.motionPositionWord, kNone, kNone, {}};
  openParams_ = Buffer::create(device, sizeof openParams, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "deform params at shutter open");
  upload(device, openParams_, std::as_bytes(std::span(&openParams, 1)));
  deformedMesh_.assign(scene.meshes.size(), false);
  for (const MeshDeformation& d : deformations) deformedMesh_[d.mesh] = true;

  // The refit's entries: every leaf of a deforming mesh's BLAS, then its nodes by level, deepest
  // first, each with the box slots of its children (found breadth first from the roots).
  std::vector<uint32_t> leaves;
  std::vector<std::vector<uint32_t>> byDepth;
  uint32_t slots = 0;
  for (const MeshDeformation& def : deformations) {
    const uint32_t root = accel.meshRoot[def.mesh];
    if (root == kEmptyChild) continue;
    struct Pending { uint32_t record, slot, depth; };
    std::vector<Pending> queue{{root, slots++, 0}};
    for (size_t q = 0; q < queue.size(); ++q) {
      const Pending at = queue[q];
      const BlasNode& node = accel.blasRecords[at.record].node;
      uint32_t entry[kNodeEntryWords] = {at.record, at.slot, at.record == root ? def.mesh : kNone, def.mesh, kNone, kNone, kNone, kNone};
      uint32_t record = node.firstChild;
      for (uint32_t c = 0; c < kBlasWidth; ++c) {
        const uint8_t meta = node.meta[c];
        if (meta == kWideEmpty) continue;
        entry[4 + c] = slots;
        if (meta == 0) queue.push_back({record, slots++, at.depth + 1});
        else leaves.insert(leaves.end(), {record, uint32_t(meta), def.mesh, slots++});
        record += blasChildSpan(meta);
      }
      if (byDepth.size() <= at.depth) byDepth.resize(at.depth + 1);
      byDepth[at.depth].insert(byDepth[at.depth].end(), entry, entry + kNodeEntryWords);
    }
  }
  leafCount_ = uint32_t(leaves.size() / kLeafEntryWords);
  std::vector<uint32_t> entries = std::move(leaves);
  entries.resize((entries.size() + kNodeEntryWords - 1) / kNodeEntryWords * kNodeEntryWords, 0u);
  paramStride_ = std::max<uint32_t>(sizeof(RefitParams), device.limits().minUniformBufferOffsetAlignment);
  const RefitParams base{0, leafCount_, info.indexWord, info.positionWord, info.meshWord, meshBoundsWord, kNone, 0};
  std::vector<RefitParams> params{base};
  for (size_t depth = byDepth.size(); depth-- > 0;) {
    RefitParams p = base;
    p.firstEntry = uint32_t(entries.size() / kNodeEntryWords);
    p.count = uint32_t(byDepth[depth].size() / kNodeEntryWords);
    levels_.push_back({uint32_t(params.size()), p.count});
    params.push_back(p);
    entries.insert(entries.end(), byDepth[depth].begin(), byDepth[depth].end());
  }
  if (entries.empty()) entries.push_back(0);
  entries_ = Buffer::create(device, entries.size() * 4, storage, "refit entries");
  uploadArray<uint32_t>(device, entries_, entries);
  boxes_ = Buffer::create(device, std::max<uint64_t>(slots, 1) * 32, WGPUBufferUsage_Storage, "refit boxes");
  for (RefitParams& p : params) p.motionPositionWord = kNone;
  for (const RefitParams& p : params) {
    std::array<uint32_t, 8> words;
    std::memcpy(words.data(), &p, sizeof p);
    refitParams.push_back(words);
  }
  refitParams_ = Buffer::create(device, params.size() * paramStride_, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "refit params");
  uploadRefitParams();

  const BufferSlot deformSlots[] = {{0, WGPUBufferBindingType_Uniform},
                                    {1, WGPUBufferBindingType_Storage},
                                    {2, WGPUBufferBindingType_ReadOnlyStorage},
                                    {3, WGPUBufferBindingType_ReadOnlyStorage}};
  deformLayout_ = createBindGroupLayout(device, deformSlots, "deform");
  const BufferBinding deformBindings[] = {{0, deformParams_.get()}, {1, sceneData.get()}, {2, deformData_.get()}, {3, pose_.get()}};
  deformGroup_ = createBindGroup(device, deformLayout_.get(), deformBindings, "deform");
  const BufferBinding openBindings[] = {{0, openParams_.get()}, {1, sceneData.get()}, {2, deformData_.get()}, {3, openPose_.get()}};
  openGroup_ = createBindGroup(device, deformLayout_.get(), openBindings, "deform at shutter open");
  deformModule_ = createShaderModule(device, wgsl::deform, "deform.wgsl");
  const WGPUBindGroupLayout deformLayouts[] = {deformLayout_.get()};
  deform_ = createComputePipeline(device, deformModule_.get(), "deformVertices", deformLayouts, "DEFORM");

  const BufferSlot refitSlots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(RefitParams)},
                                   {1, WGPUBufferBindingType_Storage},
                                   {2, WGPUBufferBindingType_ReadOnlyStorage},
                                   {3, WGPUBufferBindingType_ReadOnlyStorage},
                                   {4, WGPUBufferBindingType_Storage},
                                   {5, WGPUBufferBindingType_Storage}};
  refitLayout_ = createBindGroupLayout(device, refitSlots, "blas refit");
  const BufferBinding refitBindings[] = {{0, refitParams_.get(), 0, sizeof(RefitParams)}, {1, blas.get()}, {2, sceneData.get()},
                                         {3, entries_.get()}, {4, boxes_.get()}, {5, work.get()}};
  refitGroup_ = createBindGroup(device, refitLayout_.get(), refitBindings, "blas refit");
  refitModule_ = createShaderModule(device, std::string(wgsl::wide_grid) + std::string(wgsl::blas_refit), "blas_refit.wgsl");
  const WGPUBindGroupLayout refitLayouts[] = {refitLayout_.get()};
  refitLeaves_ = createComputePipeline(device, refitModule_.get(), "refitLeaves", refitLayouts, "BLAS refit leaves");
  refitNodes_ = createComputePipeline(device, refitModule_.get(), "refitNodes", refitLayouts, "BLAS refit nodes");
}

std::vector<uint32_t> GpuDeformer::packPose(const ScenePose& pose) const {
  std::vector<float> words(std::max<uint32_t>(poseWords_, 1), 0.0f);
  for (size_t d = 0; d < poseLayout_.size(); ++d) {
    const PoseLayout& layout = poseLayout_[d];
    if (layout.node < pose.weights.size()) {
      const std::vector<float>& w = pose.weights[layout.node];
      for (size_t k = 0; k < layout.targets && k < w.size(); ++k) words[poseWeightWord_[d] + k] = w[k];
    }
    if (d < pose.jointMatrices.size() && layout.skinned)
      for (size_t j = 0; j < pose.jointMatrices[d].size(); ++j)
        std::memcpy(&words[poseMatrixWord_[d] + 12 * j], pose.jointMatrices[d][j].m, 48);
  }
  std::vector<uint32_t> bits(words.size());
  std::memcpy(bits.data(), words.data(), words.size() * 4);
  return bits;
}

void GpuDeformer::setPose(const ScenePose& pose, const ScenePose* open) {
  gpu::uploadArray<uint32_t>(*device_, pose_, packPose(pose));
  if (open != nullptr) gpu::uploadArray<uint32_t>(*device_, openPose_, packPose(*open));
  if (blur_ != (open != nullptr)) {
    blur_ = open != nullptr;
    for (auto& p : refitParams) p[6] = blur_ ? motionPositionWord_ : kNone;
    uploadRefitParams();
  }
}

bool GpuDeformer::deforms(uint32_t mesh) const { return mesh < deformedMesh_.size() && deformedMesh_[mesh]; }

void GpuDeformer::uploadRefitParams() {
  std::vector<std::byte> ring(refitParams.size() * paramStride_);
  for (size_t i = 0; i < refitParams.size(); ++i) std::memcpy(ring.data() + i * paramStride_, refitParams[i].data(), 32);
  gpu::upload(*device_, refitParams_, ring);
}

void GpuDeformer::recordDeform(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* timestamps) const {
  gpu::ComputePass pass(encoder, "DEFORM", timestamps);
  if (blur_) {
    pass.pipeline(deform_.get()).bindGroup(0, openGroup_.get());
    dispatch1D(pass, *device_, vertexThreads_);
  }
  pass.pipeline(deform_.get()).bindGroup(0, deformGroup_.get());
  dispatch1D(pass, *device_, vertexThreads_);
}

void GpuDeformer::recordRefit(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* timestamps) const {
  gpu::ComputePass pass(encoder, "BLAS refit", timestamps);
  pass.pipeline(refitLeaves_.get()).bindGroup(0, refitGroup_.get(), {0u});
  dispatch1D(pass, *device_, leafCount_);
  pass.pipeline(refitNodes_.get());
  for (const Level& level : levels_) {
    pass.bindGroup(0, refitGroup_.get(), {level.ringEntry * paramStride_});
    dispatch1D(pass, *device_, level.count);
  }
}

}  // namespace rtwave
