// Everything a ray needs from a scene, in the layouts the GPU reads: every mesh's BLAS concatenated
// into one array of records (nodes and triangles), one record per instance, and the TLAS.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rtwave/accel/alpha_coverage.h"
#include "rtwave/accel/blas.h"
#include "rtwave/accel/tlas.h"
#include "rtwave/scene.h"

namespace rtwave {

// The GPU stack packs a BLAS child as its record << 4 | triangle count.
inline constexpr uint32_t kMaxLeafTriangles = 15;
inline constexpr uint32_t kMaxBlasRecords = 1u << 28;  // nodes and triangles, over all meshes

// Per-instance record as the GPU reads it (7 rows of 16 bytes).
struct InstanceRecord {
  float objectToWorld[3][4];
  float worldToObject[3][4];
  uint32_t blasRoot;       // the record of the mesh's root in SceneAccel::blasRecords
  uint32_t mesh;
  uint32_t customIndex;
  uint32_t mask;           // Instance::mask in bits 0..7, kInstanceAlphaTested
};
static_assert(sizeof(InstanceRecord) == 112);

// The record of `instance` whose mesh's BLAS root is record `blasRoot`; `alphaTested`: its mesh has
// triangles with MASK or BLEND materials.
InstanceRecord makeInstanceRecord(const Instance& instance, uint32_t blasRoot, bool alphaTested);

struct SceneAccel {
  std::vector<Blas> blas;                // per mesh, as built
  std::vector<BlasRecord> blasRecords;   // every BLAS as traversed (appendBlasRecords)
  std::vector<uint32_t> meshRoot;        // the record of each mesh's root; kEmptyChild for unused meshes
  std::vector<InstanceRecord> instances;
  TlasBuild tlas;
  AlphaCoverage alpha;                 // what traversal needs to alpha-test hits
  double blasBuildSeconds = 0;
  // What the build changed for the scene to fit, for the user (as GpuScene::notes): where spatial
  // splits took the records over BlasBuildSettings::maxRecordBytes, every BLAS was built without them.
  std::vector<std::string> notes;
};

// Builds a BLAS per mesh (meshes no instance uses are skipped) and the CPU TLAS; the GPU scene made from
// it rebuilds the TLAS with the same builder. Throws rtwave::Error for a scene without instances, over
// kMaxInstances, or with a BLAS deeper than kMaxBlasDepth.
SceneAccel buildSceneAccel(const Scene& scene, const BlasBuildSettings& settings = {},
                           TlasBuilder tlasBuilder = TlasBuilder::Ploc);

// Re-runs the TLAS build (same builder) for moved instances (same meshes): updates the instance records and tlas.
void updateInstances(SceneAccel& accel, const std::vector<Instance>& instances);

}  // namespace rtwave
