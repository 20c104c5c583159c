// Scene sources: glTF 2.0 and Wavefront OBJ files, and the built-in procedural scenes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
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
// Throws SceneError naming the file and the problem. Safe for untrusted input: it never crashes, reads
// out of bounds or builds more than kMaxInstances instances; a non-finite node transform skips the
// node and its children with a warning.
Scene loadGltf(const std::filesystem::path& file, LoadWarnings* warnings = nullptr);

// The same from bytes in memory (.gltf JSON or .glb, told apart by the GLB magic): a fetched file, a
// fuzzer's input. `name` stands for the file in messages. Buffers and images must be embedded (data
// URIs or the GLB chunk): there is no directory to resolve external files in, so they are refused.
Scene loadGltfFromMemory(std::span<const uint8_t> bytes, const std::string& name, LoadWarnings* warnings = nullptr);

// Wavefront OBJ with its MTL: one mesh, one instance; faces triangulated; Kd / map_Kd / Ke / d.
// Non-finite or out-of-range numbers are errors naming the file and line. Safe for untrusted input.
Scene loadObj(const std::filesystem::path& file, LoadWarnings* warnings = nullptr);

// The same from text in memory: `mtl` is the material library (used for any mtllib line), `name`
// stands for the file in messages. Texture maps cannot be loaded (no directory): a warning names each.
Scene loadObjFromMemory(std::string_view obj, std::string_view mtl, const std::string& name,
                        LoadWarnings* warnings = nullptr);

// Built-in scenes, deterministic: "triangle", "cubes:N" (N^3 cube instances, 1 <= N <= 64), "atrium",
// "atrium:N" (N copies) and "materials" (a sphere per kind of material).
[[nodiscard]] bool isProceduralScene(std::string_view name);
Scene makeProceduralScene(std::string_view name);

// A built-in name or a .gltf / .glb / .obj path.
Scene loadScene(std::string_view nameOrPath, LoadWarnings* warnings = nullptr);

}  // namespace rtwave
