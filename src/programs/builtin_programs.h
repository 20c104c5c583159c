// The example programs (examples/<name>/<name>.wgsl), built into the library by name.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rtwave {

struct BuiltinProgram {
  std::string name;
  std::string_view source;
  uint32_t maxDepth;
  std::string description;
};

// "triangle", "stress", "sponza".
[[nodiscard]] const std::vector<BuiltinProgram>& builtinPrograms();
[[nodiscard]] std::optional<BuiltinProgram> findBuiltinProgram(std::string_view name);

}  // namespace rtwave
