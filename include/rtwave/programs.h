// The built-in programs (examples/<name>/<name>.wgsl, embedded in the library): what `rtwave render
// --program NAME` runs, for C++ users too. Their sources are also installed, to read and copy, under
// share/rtwave/programs/.
#pragma once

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

// "triangle", "stress", "sponza", "pathtracer" (the glTF path tracer), each with its WGSL source:
//   WavefrontProgram program(device, {std::string(findBuiltinProgram("pathtracer")->source), "pathtracer.wgsl"});
[[nodiscard]] const std::vector<BuiltinProgram>& builtinPrograms();
[[nodiscard]] std::optional<BuiltinProgram> findBuiltinProgram(std::string_view name);
// The program a scene renders with when none is named: triangle for the triangle, stress for cubes:N,
// the path tracer for everything else.
[[nodiscard]] std::string defaultProgramFor(std::string_view scene);

}  // namespace rtwave
