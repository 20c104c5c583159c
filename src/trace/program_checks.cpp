#include "trace/program_checks.h"

#include <algorithm>
#include <map>
#include <regex>
#include <set>

#include "rtwave/gpu/shader.h"
#include "rtwave/error.h"
#include "rtwave/trace/gpu_scene.h"

namespace rtwave {

namespace {

// A compile-time error in the user's file at byte `pos` of `code` (comments stripped, newlines kept),
// reported like the compiler's own messages.
[[noreturn]] void failAt(const std::string& file, const std::string& code, size_t pos, const std::string& text) {
  gpu::ShaderMessage m;
  m.file = file;
  m.line = uint64_t(std::count(code.begin(), code.begin() + std::ptrdiff_t(pos), '\n')) + 1;
  const size_t lineStart = code.rfind('\n', pos == 0 ? 0 : pos - 1);
  const size_t begin = lineStart == std::string::npos || pos == 0 ? 0 : lineStart + 1;
  m.column = pos - begin + 1;
  m.sourceLine = code.substr(begin, code.find('\n', begin) - begin);
  m.text = text;
  throw gpu::ShaderError(gpu::formatShaderMessage(m), {m});
}

}  // namespace

std::string stripComments(const std::string& src) {
  std::string out;
  out.reserve(src.size());
  for (size_t i = 0; i < src.size(); ++i) {
    if (src.compare(i, 2, "//") == 0) {
      while (i < src.size() && src[i] != '\n') ++i;
      if (i < src.size()) out.push_back('\n');
    } else if (src.compare(i, 2, "/*") == 0) {
      const size_t end = src.find("*/", i + 2);
      for (size_t k = i; k < (end == std::string::npos ? src.size() : end + 2); ++k)
        if (src[k] == '\n') out.push_back('\n');
      i = end == std::string::npos ? src.size() : end + 1;
    } else {
      out.push_back(src[i]);
    }
  }
  return out;
}

// Storage buffers rtwave's own stages bind: rays, payloads, counters, frame (group 0) and the scene.
constexpr uint32_t kPipelineStorageBuffers = 4 + GpuScene::kStorageBindings;

std::vector<UserBinding> parseUserBindings(const std::string& code, const std::string& file, const WGPULimits& limits) {
  std::vector<UserBinding> out;
  const std::regex decl(
      R"(@(group|binding)\s*\(\s*(\d+)\s*\)\s*@(group|binding)\s*\(\s*(\d+)\s*\)\s*var\s*(<\s*([a-z_]+)\s*(,\s*([a-z_]+)\s*)?>)?\s*([A-Za-z_][A-Za-z0-9_]*))");
  const uint32_t userStorageLimit =
      limits.maxStorageBuffersPerShaderStage > kPipelineStorageBuffers ? limits.maxStorageBuffersPerShaderStage - kPipelineStorageBuffers : 0;
  uint32_t storage = 0;
  for (auto it = std::sregex_iterator(code.begin(), code.end(), decl); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const size_t pos = size_t(m.position(0));
    const std::string name = m[9];
    const uint64_t first = std::stoull(m[2].str().substr(0, 12)), second = std::stoull(m[4].str().substr(0, 12));
    const uint64_t group = m[1] == "group" ? first : second, binding = m[1] == "group" ? second : first;
    if (group <= 2)
      failAt(file, code, pos, "@group(" + std::to_string(group) + ") is rtwave's; put your bindings in @group(3) (\"" + name + "\")");
    if (group != 3)
      failAt(file, code, pos, "@group(" + std::to_string(group) + ") of \"" + name + "\": this device has " +
                                  std::to_string(limits.maxBindGroups) + " bind groups (maxBindGroups); 0-2 are rtwave's, yours is @group(3)");
    if (binding >= limits.maxBindingsPerBindGroup)
      failAt(file, code, pos, "@binding(" + std::to_string(binding) + ") of \"" + name + "\" is over this device's limit: " +
                                  "binding numbers go from 0 to " + std::to_string(limits.maxBindingsPerBindGroup - 1) +
                                  " (maxBindingsPerBindGroup)");
    for (const UserBinding& seen : out)
      if (seen.binding == binding)
        failAt(file, code, pos, "@group(3) @binding(" + std::to_string(binding) + ") is declared twice (\"" + seen.name +
                                    "\" and \"" + name + "\")");
    UserBinding b;
    b.binding = uint32_t(binding);
    b.name = name;
    const std::string space = m[6], access = m[8];
    if (space == "uniform") b.type = WGPUBufferBindingType_Uniform;
    else if (space == "storage") b.type = access == "read_write" ? WGPUBufferBindingType_Storage : WGPUBufferBindingType_ReadOnlyStorage;
    else failAt(file, code, pos, "@group(3) binding \"" + b.name + "\": only uniform and storage buffers are supported");
    if (b.type != WGPUBufferBindingType_Uniform && ++storage > userStorageLimit)
      failAt(file, code, pos, "\"" + name + "\" is storage buffer " + std::to_string(storage) + " of your program; this device allows " +
                                  std::to_string(limits.maxStorageBuffersPerShaderStage) +
                                  " per shader stage (maxStorageBuffersPerShaderStage), rtwave's stages use " +
                                  std::to_string(kPipelineStorageBuffers) + ", which leaves " + std::to_string(userStorageLimit));
    out.push_back(b);
  }
  return out;
}

namespace {

// A module-scope declaration (function, struct, alias, override, or a variable or constant at the start
// of a line); group 1 is the declared name.
const std::regex& declarationPattern() {
  static const std::regex decl(R"((?:\bfn|\bstruct|\balias|\boverride|^const|^var(?:\s*<[^>]*>)?)\s+([A-Za-z_][A-Za-z0-9_]*))",
                               std::regex::multiline);
  return decl;
}

// Module-scope names rtwave's own parts declare, all starting with rt, Rt or RT_ (the stage names in
// its comments are the user's).
std::vector<std::string> declaredNames(std::string_view wgslText) {
  const std::string text = stripComments(std::string(wgslText));
  const std::regex& decl = declarationPattern();
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), decl); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    if (name.rfind("rt", 0) == 0 || name.rfind("Rt", 0) == 0 || name.rfind("RT_", 0) == 0) out.push_back(name);
  }
  return out;
}

}  // namespace

// A user declaration of a name rtwave's module declares too would be reported by the compiler at
// rtwave's line; report it at the user's.
void rejectRedeclarations(const std::string& code, const std::string& file, const std::vector<ModulePart>& parts) {
  std::vector<std::string> reserved;
  for (const ModulePart& part : parts)
    for (std::string& name : declaredNames(part.text)) reserved.push_back(std::move(name));
  const std::regex& decl = declarationPattern();
  for (auto it = std::sregex_iterator(code.begin(), code.end(), decl); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    if (std::find(reserved.begin(), reserved.end(), name) != reserved.end())
      failAt(file, code, size_t(it->position(1)),
             "\"" + name + "\" is declared by rtwave (names starting with rt, Rt or RT_ are reserved); rename yours");
  }
}

size_t lineOf(const std::string& source, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(source, m, std::regex(pattern))) return 1;
  return size_t(std::count(source.begin(), source.begin() + m.position(0), '\n')) + 1;
}

bool declaresFunction(const std::string& code, const std::string& name) {
  return std::regex_search(code, std::regex("\\bfn\\s+" + name + "\\s*\\("));
}


std::optional<uint32_t> declaredMaxDepth(const std::string& source, const std::string& file) {
  static const std::regex directive(R"(^[ \t]*//[ \t]*rtwave:[ \t]*max[-_ ]?depth\b[ \t]*(.*?)[ \t\r]*$)",
                                    std::regex::multiline | std::regex::icase);
  std::optional<uint32_t> depth;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), directive); it != std::sregex_iterator(); ++it) {
    const std::string value = (*it)[1];
    const size_t line = size_t(std::count(source.begin(), source.begin() + it->position(0), '\n')) + 1;
    const std::string where = file + ":" + std::to_string(line) + ": ";
    if (depth) throw Error(where + "a second \"// rtwave: max-depth\" line; give the depth once");
    if (value.empty() || value.size() > 2 || value.find_first_not_of("0123456789") != std::string::npos ||
        std::stoul(value) < 1 || std::stoul(value) > kMaxProgramDepth)
      throw Error(where + "\"// rtwave: max-depth " + value + "\": the depth must be a whole number from 1 to " +
                  std::to_string(kMaxProgramDepth) + " (rounds of TRACE + SHADE)");
    depth = uint32_t(std::stoul(value));
  }
  return depth;
}

namespace {

struct FunctionBody {
  size_t begin = 0, end = 0;  // the braces' span in the code
};

// The user's functions by name: each body from its opening brace to the matching closing one.
std::map<std::string, FunctionBody> functionBodies(const std::string& code) {
  std::map<std::string, FunctionBody> out;
  static const std::regex fn(R"(\bfn\s+([A-Za-z_][A-Za-z0-9_]*)\s*\()");
  for (auto it = std::sregex_iterator(code.begin(), code.end(), fn); it != std::sregex_iterator(); ++it) {
    const size_t open = code.find('{', size_t(it->position(0)));
    if (open == std::string::npos) continue;  // the compiler reports it
    size_t depth = 0, end = open;
    for (; end < code.size(); ++end) {
      if (code[end] == '{') ++depth;
      else if (code[end] == '}' && --depth == 0) break;
    }
    out.emplace((*it)[1], FunctionBody{open, end});
  }
  return out;
}

struct StageRule {
  const char* function;
  std::set<std::string> stages;  // where it may be called
  const char* why;
};

const std::vector<StageRule>& stageRules() {
  static const std::vector<StageRule> rules = {
      {"rtEmitPrimaryRay", {"raygen"},
       "rtEmitPrimaryRay starts a pixel's rays in raygen (round 0); closesthit and miss continue a path with rtEmitRay"},
      {"rtEmitRay", {"closesthit", "miss"},
       "rtEmitRay traces a ray in the next round, from closesthit or miss; raygen starts rays with rtEmitPrimaryRay"},
      {"rtAccumulate", {"raygen", "closesthit", "miss"},
       "rtAccumulate adds to the pixel from raygen, closesthit or miss; resolve receives the per-pixel mean and "
       "returns the colour to store"},
  };
  return rules;
}

void checkCalls(const std::string& code, const std::string& file, const std::map<std::string, FunctionBody>& bodies,
                const std::string& stage, const std::string& function, std::vector<std::string>& chain,
                std::set<std::string>& visited) {
  if (!visited.insert(function).second) return;
  const FunctionBody& body = bodies.at(function);
  static const std::regex call(R"(\b([A-Za-z_][A-Za-z0-9_]*)\s*\()");
  const auto first = code.begin() + std::ptrdiff_t(body.begin), last = code.begin() + std::ptrdiff_t(body.end);
  for (auto it = std::sregex_iterator(first, last, call); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    const size_t pos = body.begin + size_t(it->position(1));
    for (const StageRule& rule : stageRules()) {
      if (name != rule.function || rule.stages.count(stage) != 0) continue;
      std::string through;
      for (size_t i = 1; i < chain.size(); ++i) through += (i == 1 ? " through " : " -> ") + chain[i];
      failAt(file, code, pos, name + " is called in " + stage + through + ": " + rule.why);
    }
    if (bodies.count(name) != 0 && name != function) {
      chain.push_back(name);
      checkCalls(code, file, bodies, stage, name, chain, visited);
      chain.pop_back();
    }
  }
}

}  // namespace

void checkStageRules(const std::string& code, const std::string& file) {
  const std::map<std::string, FunctionBody> bodies = functionBodies(code);
  for (const char* stage : {"raygen", "closesthit", "miss", "resolve"}) {
    if (bodies.count(stage) == 0) continue;
    std::vector<std::string> chain = {stage};
    std::set<std::string> visited;
    checkCalls(code, file, bodies, stage, stage, chain, visited);
  }
}

}  // namespace rtwave
