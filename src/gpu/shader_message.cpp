// formatShaderMessage, apart from the compiler: the user-program checks (trace/program_checks.cpp)
// report through it too, in builds without WebGPU (the fuzzers).
#include <sstream>

#include "rtwave/gpu/shader.h"

namespace rtwave::gpu {

std::string formatShaderMessage(const ShaderMessage& m) {
  std::ostringstream out;
  const char* kind = m.kind == ShaderMessage::Kind::Error     ? "error"
                     : m.kind == ShaderMessage::Kind::Warning ? "warning"
                                                              : "note";
  out << m.file;
  if (m.line > 0) out << ":" << m.line << ":" << m.column;
  out << ": " << kind << ": " << m.text;
  if (!m.sourceLine.empty()) {
    out << "\n    " << m.sourceLine << "\n    ";
    for (uint64_t i = 1; i < m.column && i <= m.sourceLine.size(); ++i) out << (m.sourceLine[i - 1] == '\t' ? '\t' : ' ');
    out << "^";
  }
  return out.str();
}

}  // namespace rtwave::gpu
