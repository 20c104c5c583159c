// Helpers the loaders and procedural scenes share.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rtwave/scene.h"

namespace rtwave {

// The whole of a scene file. Throws SceneError("<file>: no such file" / "cannot be read").
std::string readSceneFile(const std::filesystem::path& file);

// Area-weighted vertex normals from the mesh's triangles (degenerate triangles contribute nothing;
// a vertex no triangle touches gets +Y).
std::vector<Vec3> computeVertexNormals(const Mesh& mesh);

// Per-vertex tangents from the UV layout (the direction of increasing u, orthogonal to the vertex
// normal; w = +1 or -1, the handedness of v), for normal maps on meshes without glTF TANGENTs. Needs
// normals and UVs; a vertex without a usable UV gradient gets any tangent orthogonal to its normal.
std::vector<Vec4> computeVertexTangents(const Mesh& mesh);

// A view of the whole scene: from the front-right-above of its bounds, looking at the centre.
Camera defaultCameraFor(const Scene& scene);

// The farthest from the origin a coordinate may lie, in a mesh's own space or in the world, for rays to
// be traced in float precision: the triangle test squares coordinates relative to the ray (overflow
// past ~1.8e19) and rays start from cameras a few scene sizes away.
inline constexpr float kMaxSceneCoordinate = 1e18f;

// Throws SceneError("<name>: ...") naming the extent and the limit when a mesh or the placed scene
// reaches past kMaxSceneCoordinate.
void refuseOutOfRangeCoordinates(const Scene& scene, const std::string& name);

// The scene with every instance baked into one world-space mesh and one identity instance: the
// "one big mesh" form of a scene (benchmarks compare it with the two-level form).
Scene flattenInstances(const Scene& scene);

}  // namespace rtwave
