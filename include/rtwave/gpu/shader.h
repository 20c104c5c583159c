// WGSL shader modules whose compilation messages come back with line and column.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/error.h"

namespace rtwave::gpu {

// One compiler message, located in the file the user wrote (see SourceMapper).
struct ShaderMessage {
  enum class Kind { Error, Warning, Info };
  Kind kind = Kind::Error;
  std::string file;    // the label passed to createShaderModule, or the mapped file
  uint64_t line = 0;   // 1-based; 0 when the compiler gave no location
  uint64_t column = 0; // 1-based
  std::string text;
  std::string sourceLine;  // the offending line, when known
};

// A module that failed to compile. what() is "file:line:column: error: text" for each message,
// followed by the source line and a caret.
class ShaderError : public Error {
 public:
  ShaderError(std::string what, std::vector<ShaderMessage> messages)
      : Error(std::move(what)), messages_(std::move(messages)) {}
  [[nodiscard]] const std::vector<ShaderMessage>& messages() const noexcept { return messages_; }

 private:
  std::vector<ShaderMessage> messages_;
};

// Maps a line of the compiled module back to (file, line, line text) in a file the user wrote. For
// generated modules; the default is the identity on the module itself.
struct SourceLocation {
  std::string file;
  uint64_t line = 0;
  std::string lineText;
};
using SourceMapper = std::function<SourceLocation(uint64_t moduleLine)>;

// Compiles `wgsl`. Throws ShaderError on any error message; warnings are kept in `warnings` if given.
ShaderModuleHandle createShaderModule(const Device& device, std::string_view wgsl, std::string_view label,
                                      const SourceMapper& mapper = {},
                                      std::vector<ShaderMessage>* warnings = nullptr);

// "file:line:column: error: text\n    <source line>\n    ^" for one message.
std::string formatShaderMessage(const ShaderMessage& message);

}  // namespace rtwave::gpu
