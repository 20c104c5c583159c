// A WGSL module assembled from the user's file and rtwave's library parts. The user's code comes
// first, unchanged, so a compiler message in it already carries the line of the user's file; WGSL
// declarations are order-independent, so the parts after it may use and be used by it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rtwave/gpu/shader.h"

namespace rtwave {

struct ModulePart {
  std::string name;  // shown in messages, e.g. "rtwave/rt_scene.wgsl"
  std::string_view text;
};

class ModuleSource {
 public:
  ModuleSource(std::string_view userCode, std::string userFile, std::vector<ModulePart> parts);

  [[nodiscard]] const std::string& text() const noexcept { return text_; }
  // Maps a line of text() to the file (user's or part) and line it came from.
  [[nodiscard]] gpu::SourceMapper mapper() const;

 private:
  struct Segment {
    std::string file;
    uint64_t firstLine;  // line of text() where the segment starts (1-based)
    uint64_t lineCount;
  };
  std::string text_;
  std::vector<Segment> segments_;
};

}  // namespace rtwave
