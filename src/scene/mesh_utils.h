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

// A view of the whole scene: from the front-right-above of its bounds, looking at the centre.
Camera defaultCameraFor(const Scene& scene);

// The scene with every instance baked into one world-space mesh and one identity instance: the
// "one big mesh" form of a scene (benchmarks compare it with the two-level form).
Scene flattenInstances(const Scene& scene);

}  // namespace rtwave
