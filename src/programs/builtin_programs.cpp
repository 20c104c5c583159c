#include "programs/builtin_programs.h"

#include "rtwave_wgsl.h"

namespace rtwave {

const std::vector<BuiltinProgram>& builtinPrograms() {
  static const std::vector<BuiltinProgram> programs = {
      {"triangle", wgsl::triangle, "flat base colour, one ray per pixel through its centre (one round)"},
      {"stress", wgsl::stress, "primary + shadow rays, sun + ambient, colour per instance"},
      {"sponza", wgsl::sponza, "textures, two-sided, sun + ambient, shadows, one bounce, Reinhard + gamma"},
      {"pathtracer", wgsl::pathtracer,
       "path tracing: glTF PBR materials, sun, environment and emissive triangles, NEE + MIS (linear output)"},
  };
  return programs;
}

std::optional<BuiltinProgram> findBuiltinProgram(std::string_view name) {
  for (const BuiltinProgram& p : builtinPrograms())
    if (p.name == name) return p;
  return std::nullopt;
}

}  // namespace rtwave

namespace rtwave {

std::optional<Aov> parseAov(std::string_view name) {
  if (name == "depth") return Aov::Depth;
  if (name == "normal") return Aov::Normal;
  if (name == "instance") return Aov::Instance;
  if (name == "primitive") return Aov::Primitive;
  if (name == "albedo") return Aov::Albedo;
  return std::nullopt;
}

std::string defaultProgramFor(std::string_view scene) {
  if (scene == "triangle") return "triangle";
  if (scene.rfind("cubes:", 0) == 0) return "stress";
  return "pathtracer";
}

std::string_view aovProgramSource() { return wgsl::aov; }

}  // namespace rtwave
