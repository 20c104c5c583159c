#include "rtwave/accel/scene_accel.h"

#include <chrono>
#include <cstring>
#include <string>

#include "rtwave/error.h"

namespace rtwave {

namespace {

void rebuildTlas(SceneAccel& accel, const std::vector<Instance>& instances, TlasBuilder builder) {
  std::vector<Mat3x4> transforms;
  std::vector<Aabb> bounds;
  transforms.reserve(instances.size());
  bounds.reserve(instances.size());
  for (const Instance& i : instances) {
    transforms.push_back(i.objectToWorld);
    bounds.push_back(accel.blas[i.mesh].bounds);
  }
  accel.tlas = buildTlas(transforms, bounds, builder);
}

}  // namespace

InstanceRecord makeInstanceRecord(const Instance& instance, uint32_t blasRoot, bool alphaTested) {
  InstanceRecord r;
  const Mat3x4 inverse = instance.objectToWorld.inverse();
  std::memcpy(r.objectToWorld, instance.objectToWorld.m, sizeof r.objectToWorld);
  std::memcpy(r.worldToObject, inverse.m, sizeof r.worldToObject);
  r.blasRoot = blasRoot;
  r.mesh = instance.mesh;
  r.customIndex = instance.customIndex;
  r.mask = (instance.mask & 0xFFu) | (alphaTested ? kInstanceAlphaTested : 0u);
  return r;
}

SceneAccel buildSceneAccel(const Scene& scene, const BlasBuildSettings& settings, TlasBuilder tlasBuilder) {
  if (scene.instances.empty()) throw Error("scene \"" + scene.name + "\" has no instances to trace");
  SceneAccel accel;
  accel.tlas.builder = tlasBuilder;
  std::vector<bool> used(scene.meshes.size(), false);
  for (const Instance& i : scene.instances) {
    if (i.mesh >= scene.meshes.size())
      throw Error("scene \"" + scene.name + "\": an instance uses mesh " + std::to_string(i.mesh) + " of " +
                  std::to_string(scene.meshes.size()));
    if (std::abs(i.objectToWorld.determinant()) < 1e-30)
      throw Error("scene \"" + scene.name + "\": an instance of mesh " + std::to_string(i.mesh) + " has a singular transform");
    used[i.mesh] = true;
  }
  if (settings.maxLeafSize > kMaxLeafTriangles)
    throw Error("BlasBuildSettings::maxLeafSize " + std::to_string(settings.maxLeafSize) + " is over the traversal's limit of " +
                std::to_string(kMaxLeafTriangles));
  const auto start = std::chrono::steady_clock::now();
  constexpr uint64_t kBlasRecordBytes = sizeof(BlasRecord);
  // Spatial splits are dropped where the records reach recordLimit: kMaxBlasRecords, or more than
  // maxRecordBytes holds.
  const uint64_t recordLimit = settings.maxRecordBytes ? std::min<uint64_t>(settings.maxRecordBytes / kBlasRecordBytes + 1, kMaxBlasRecords)
                                                       : kMaxBlasRecords;
  // False, part way, where spatial splits took the records to recordLimit.
  auto buildEvery = [&](const BlasBuildSettings& s) {
    accel.blas.assign(scene.meshes.size(), {});
    accel.meshRoot.assign(scene.meshes.size(), kEmptyChild);
    accel.blasRecords.clear();
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
      if (!used[m]) continue;
      Blas& blas = accel.blas[m] = buildBlas(scene.meshes[m], s);
      if (blas.maxDepth + 1 > kMaxBlasDepth)
        throw Error("mesh \"" + scene.meshes[m].name + "\": its BVH is " + std::to_string(blas.maxDepth + 1) +
                    " levels deep, over the traversal stack's " + std::to_string(kMaxBlasDepth));
      accel.meshRoot[m] = appendBlasRecords(blas, accel.blasRecords);
      if (accel.blasRecords.size() >= recordLimit && s.spatialSplits) return false;
      if (accel.blasRecords.size() >= kMaxBlasRecords)
        throw Error("scene \"" + scene.name + "\": its BLAS nodes and triangles come to over " +
                    std::to_string(kMaxBlasRecords) + " records, the traversal's limit (2^28)");
    }
    return true;
  };
  if (!buildEvery(settings)) {
    BlasBuildSettings objectSplitsOnly = settings;
    objectSplitsOnly.spatialSplits = false;
    buildEvery(objectSplitsOnly);
    accel.notes.push_back("the BVHs were built without spatial splits, which would have taken their records over the limit of " +
                          std::to_string((recordLimit - 1) * kBlasRecordBytes) + " bytes");
  }
  accel.blasBuildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  accel.alpha = AlphaCoverage(scene);
  updateInstances(accel, scene.instances);
  return accel;
}

void updateInstances(SceneAccel& accel, const std::vector<Instance>& instances) {
  accel.instances.resize(instances.size());
  for (size_t i = 0; i < instances.size(); ++i)
    accel.instances[i] = makeInstanceRecord(instances[i], accel.meshRoot[instances[i].mesh],
                                            accel.alpha.meshTested(instances[i].mesh));
  rebuildTlas(accel, instances, accel.tlas.builder);
}

}  // namespace rtwave
