#include "trace/module_source.h"

#include <algorithm>
#include <memory>

namespace rtwave {

namespace {

uint64_t countLines(std::string_view s) {
  return uint64_t(std::count(s.begin(), s.end(), '\n')) + (s.empty() || s.back() == '\n' ? 0 : 1);
}

std::string lineOf(const std::string& text, uint64_t line) {
  size_t start = 0;
  for (uint64_t l = 1; l < line; ++l) {
    start = text.find('\n', start);
    if (start == std::string::npos) return {};
    ++start;
  }
  const size_t end = text.find('\n', start);
  return text.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

}  // namespace

ModuleSource::ModuleSource(std::string_view userCode, std::string userFile, std::vector<ModulePart> parts) {
  uint64_t line = 1;
  auto add = [&](std::string file, std::string_view code) {
    const uint64_t lines = countLines(code);
    segments_.push_back({std::move(file), line, lines});
    text_.append(code);
    if (!code.empty() && code.back() != '\n') text_.push_back('\n');
    line += lines;
  };
  add(std::move(userFile), userCode);
  for (ModulePart& part : parts) add(std::move(part.name), part.text);
}

gpu::SourceMapper ModuleSource::mapper() const {
  auto self = std::make_shared<ModuleSource>(*this);
  return [self](uint64_t moduleLine) {
    for (const Segment& s : self->segments_) {
      if (moduleLine >= s.firstLine && moduleLine < s.firstLine + s.lineCount)
        return gpu::SourceLocation{s.file, moduleLine - s.firstLine + 1, lineOf(self->text_, moduleLine)};
    }
    return gpu::SourceLocation{"<generated>", moduleLine, lineOf(self->text_, moduleLine)};
  };
}

}  // namespace rtwave
