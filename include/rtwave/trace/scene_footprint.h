// What a scene takes on the GPU, binding by binding (GpuScene's group 1), predicted from the scene
// alone, before any BVH is built (SPEC §11): a scene too large for the device is refused at once, with
// what it needs and what would make it fit, and `rtwave info` shows how a scene maps onto the limits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rtwave/gpu/webgpu.h"
#include "rtwave/scene.h"

namespace rtwave {

struct SceneFootprint {
  uint64_t uniqueTriangles = 0;  // of the meshes instances use: each has BLAS records
  uint64_t uniqueVertices = 0;
  uint64_t instances = 0;

  // Binding "blas": a 48-byte record per triangle and per wide node. Spatial splits add up to one
  // record per triangle, and are dropped where they would not fit (buildSceneAccel), so the least is
  // without them, with the fewest nodes a tree of leaves of at most 4 triangles can have.
  uint64_t blasLeastBytes = 0;
  // What a build without spatial splits typically takes: 0.23-0.26 wide nodes a triangle in the
  // atrium, 2CylinderEngine and terrain:1000000 (leaves of 2 triangles on average), so 1.27 records.
  uint64_t blasExpectedBytes = 0;
  // Binding "accel": TLAS nodes (both forms) over the padded instance count, instance records, motion keys.
  uint64_t accelBytes = 0;
  // Binding "scene data", exact: the geometry sections (mesh records, indices, positions, normals,
  // UVs, colours, tangents, triangle materials; a mesh stores only the attributes it has) ...
  uint64_t meshRecordBytes = 0, indexBytes = 0, positionBytes = 0, normalBytes = 0, uvBytes = 0, colorBytes = 0,
           tangentBytes = 0, triangleMaterialBytes = 0;
  uint64_t motionPositionBytes = 0;  // deforming scenes: the open key's copy of the positions
  // ... materials, albedo tables, punctual lights and the light choice; emissive triangles with their
  // light tree (the tree is left out where it would not fit) ...
  uint64_t materialBytes = 0, emissiveBytes = 0, emissiveLeastBytes = 0;
  // ... and the environment map and textures at full size, and the least GpuScene shrinks them to
  // (the map halved, textures down to their last mip level).
  uint64_t environmentBytes = 0, environmentLeastBytes = 0, textureBytes = 0, textureLeastBytes = 0;

  [[nodiscard]] uint64_t geometryBytes() const;  // the scene-data geometry sections
  [[nodiscard]] uint64_t sceneDataBytes() const;
  [[nodiscard]] uint64_t sceneDataLeastBytes() const;
};

// The footprint of `scene` as GpuScene would upload it.
SceneFootprint measureSceneFootprint(const Scene& scene);

// Throws rtwave::Error, before any BVH is built, where a binding cannot fit `limits` even at its least
// size: the message names the scene, the binding, the limit, the bytes it needs and what would make it fit.
void requireSceneFits(const Scene& scene, const SceneFootprint& footprint, const WGPULimits& limits,
                      const std::string& adapterName);

// The limits the footprint reads, at WebGPU's defaults (maxStorageBufferBindingSize 128 MiB,
// maxBufferSize 256 MiB, 8 storage buffers a stage; other fields 0): the baseline a scene is
// described against without a device.
WGPULimits webgpuDefaultLimits();

// `rtwave info`'s lines for the footprint: each binding's bytes against `limits`, and the scene-data
// geometry per unique triangle.
std::vector<std::string> describeSceneFootprint(const SceneFootprint& footprint, const WGPULimits& limits,
                                                const std::string& limitsName);

}  // namespace rtwave
