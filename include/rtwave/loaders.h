// Scene sources: glTF 2.0 and Wavefront OBJ files, and the built-in procedural scenes.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rtwave/scene.h"

namespace rtwave {

// Non-fatal problems met while loading (a skipped primitive mode, an ignored extension).
struct LoadWarnings {
  std::vector<std::string> messages;
};

// glTF 2.0 (.gltf with external or embedded buffers and images, or .glb). The node hierarchy becomes
// instances (a mesh used by several nodes is one Mesh, several Instances, customIndex = node index);
// triangle primitives only (others are skipped with a warning); missing normals are computed.
// Throws SceneError naming the file and the problem. Safe for untrusted input: it never crashes.
Scene loadGltf(const std::filesystem::path& file, LoadWarnings* warnings = nullptr);

// Wavefront OBJ with its MTL: one mesh, one instance; faces triangulated; Kd / map_Kd / Ke / d.
Scene loadObj(const std::filesystem::path& file, LoadWarnings* warnings = nullptr);

// Built-in scenes, deterministic: "triangle", "cubes:N" (N^3 cube instances, 1 <= N <= 64), "atrium".
[[nodiscard]] bool isProceduralScene(std::string_view name);
Scene makeProceduralScene(std::string_view name);

// A built-in name or a .gltf / .glb / .obj path.
Scene loadScene(std::string_view nameOrPath, LoadWarnings* warnings = nullptr);

}  // namespace rtwave
