// The programs rtwave's own tools use beside the public built-ins (rtwave/programs.h): the AOV program.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rtwave/programs.h"

namespace rtwave {

// First-hit quantities `rtwave render --aov` writes (see src/programs/aov.wgsl for miss values).
enum class Aov : uint32_t { Depth = 0, Normal = 1, Instance = 2, Primitive = 3, Albedo = 4 };
[[nodiscard]] std::optional<Aov> parseAov(std::string_view name);
// The AOV program: group 3 binding 0 a uniform u32 kind, binding 1 RGBA float bits per pixel.
[[nodiscard]] std::string_view aovProgramSource();

}  // namespace rtwave
