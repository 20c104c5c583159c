// The example programs (examples/<name>/<name>.wgsl), built into the library by name.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rtwave {

struct BuiltinProgram {
  std::string name;
  std::string_view source;  // declares its depth (`// rtwave: max-depth N`)
  std::string description;
};

// "triangle", "stress", "sponza", "pathtracer".
[[nodiscard]] const std::vector<BuiltinProgram>& builtinPrograms();
[[nodiscard]] std::optional<BuiltinProgram> findBuiltinProgram(std::string_view name);
// The program a scene renders with when none is named: triangle for the triangle, stress for cubes:N,
// the path tracer for everything else.
[[nodiscard]] std::string defaultProgramFor(std::string_view scene);

}  // namespace rtwave

namespace rtwave {

// First-hit quantities `rtwave render --aov` writes (see src/programs/aov.wgsl for miss values).
enum class Aov : uint32_t { Depth = 0, Normal = 1, Instance = 2, Primitive = 3 };
[[nodiscard]] std::optional<Aov> parseAov(std::string_view name);
// The AOV program: group 3 binding 0 a uniform u32 kind, binding 1 RGBA float bits per pixel.
[[nodiscard]] std::string_view aovProgramSource();

}  // namespace rtwave
