#include "trace/program_checks.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "rtwave/error.h"
#include "rtwave/gpu/shader.h"
#include "rtwave/trace/gpu_scene.h"

namespace rtwave {

namespace {

bool is(const std::vector<WgslToken>& t, size_t i, std::string_view text) { return i < t.size() && t[i].text == text; }
bool isIdentifier(const std::vector<WgslToken>& t, size_t i) { return i < t.size() && t[i].kind == WgslToken::Kind::Identifier; }

// The token after the attribute (@name or @name(...)) at `i`.
size_t skipAttribute(const std::vector<WgslToken>& t, size_t i) {
  i += 2;
  return is(t, i, "(") ? skipBracketed(t, i) : i;
}

// Skips attributes from `i`; returns the first token after them.
size_t skipAttributes(const std::vector<WgslToken>& t, size_t i) {
  while (is(t, i, "@")) i = skipAttribute(t, i);
  return i;
}

// The module-scope declarations of `tokens`, in order. Tolerant: what it cannot read it skips, and
// the compiler reports.
std::vector<WgslDeclaration> moduleDeclarations(const std::vector<WgslToken>& t) {
  std::vector<WgslDeclaration> out;
  for (size_t i = 0; i < t.size();) {
    if (t[i].depth != 0) {
      ++i;
      continue;
    }
    const size_t first = i;
    i = skipAttributes(t, i);
    if (i >= t.size()) break;
    const std::string_view keyword = t[i].text;
    using K = WgslDeclaration::Kind;
    std::optional<K> kind;
    if (keyword == "fn") kind = K::Function;
    else if (keyword == "struct") kind = K::Struct;
    else if (keyword == "alias") kind = K::Alias;
    else if (keyword == "const") kind = K::Const;
    else if (keyword == "override") kind = K::Override;
    else if (keyword == "var") kind = K::Var;
    if (!kind) {
      i = std::max(i, first) + 1;
      continue;
    }
    size_t n = i + 1;
    if (*kind == K::Var && is(t, n, "<")) n = skipBracketed(t, n);
    if (!isIdentifier(t, n)) {
      i = n;
      continue;
    }
    WgslDeclaration d{*kind, t[n].text, n, first, n + 1};
    size_t end = n + 1;
    if (*kind == K::Function) {
      if (is(t, end, "(")) {
        d.paramsOpen = end;
        end = skipBracketed(t, end);
      }
      while (end < t.size() && !is(t, end, "{") && !is(t, end, ";")) ++end;
      if (is(t, end, "{")) {
        d.bodyOpen = end;
        end = skipBracketed(t, end);
      }
    } else if (*kind == K::Struct) {
      if (is(t, end, "{")) {
        d.bodyOpen = end;
        end = skipBracketed(t, end);
      }
    } else {
      while (end < t.size() && !is(t, end, ";")) end = is(t, end, "{") || is(t, end, "(") ? skipBracketed(t, end) : end + 1;
      end = std::min(end + 1, t.size());
    }
    d.endToken = end;
    out.push_back(d);
    i = end;
  }
  return out;
}

// The tokens of a type, joined, with the shorthand spellings WGSL predeclares: vec3<f32> -> vec3f.
std::string typeText(const std::vector<WgslToken>& t, size_t first, size_t end) {
  std::string s;
  for (size_t i = first; i < end; ++i) s += t[i].text;
  for (const char* scalar : {"f32", "f16", "i32", "u32"})
    for (const char* shape : {"vec2", "vec3", "vec4"}) {
      const std::string longForm = std::string(shape) + "<" + scalar + ">";
      const std::string shortForm = std::string(shape) + scalar[0];
      for (size_t at = s.find(longForm); at != std::string::npos; at = s.find(longForm, at)) s.replace(at, longForm.size(), shortForm);
    }
  return s;
}

// A parameter list's or struct body's entries "name: type" between the brackets at `open` and the
// token before `close`, split at top-level commas.
struct TypedName {
  size_t nameToken;
  std::string type;
  size_t typeToken;
};
std::vector<TypedName> typedNames(const std::vector<WgslToken>& t, size_t open, size_t close) {
  std::vector<TypedName> out;
  size_t i = open + 1;
  while (i < close) {
    i = skipAttributes(t, i);
    if (i >= close) break;
    const size_t name = i;
    size_t typeStart = i + 2 <= close && is(t, i + 1, ":") ? i + 2 : i + 1;
    size_t end = typeStart;
    while (end < close && !is(t, end, ",")) end = is(t, end, "<") || is(t, end, "(") ? std::min(skipBracketed(t, end), close) : end + 1;
    out.push_back({name, typeText(t, typeStart, end), typeStart});
    i = end + 1;
  }
  return out;
}

// The literal of an @group / @binding argument: decimal or hex, with an optional i/u suffix.
std::optional<uint64_t> integerLiteral(std::string_view text) {
  if (!text.empty() && (text.back() == 'u' || text.back() == 'i')) text.remove_suffix(1);
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  if (hex) text.remove_prefix(2);
  if (text.empty() || text.size() > 12) return std::nullopt;
  uint64_t v = 0;
  for (char c : text) {
    const int d = c >= '0' && c <= '9' ? c - '0' : hex && c >= 'a' && c <= 'f' ? c - 'a' + 10 : hex && c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return std::nullopt;
    v = v * (hex ? 16 : 10) + uint64_t(d);
  }
  return v;
}

}  // namespace

ProgramText::ProgramText(std::string source_, std::string file_)
    : file(std::move(file_)), source(std::move(source_)), code(stripComments(source)) {
  if (const std::optional<size_t> bad = firstInvalidUtf8(source))
    failAt(*bad, "this byte is not UTF-8 (WGSL source is UTF-8 text): save the file as UTF-8");
  tokens = tokenizeWgsl(code);
  if (const std::optional<BracketProblem> problem = unbalancedBracket(tokens))
    failAt(problem->pos, problem->text + (problem->openedAt ? " opened on line " + std::to_string(positionOf(source, *problem->openedAt).line) +
                                                                  ", which needs its own close first"
                                                            : ""));
  declarations = moduleDeclarations(tokens);
}

const WgslDeclaration* ProgramText::find(std::string_view name) const {
  for (const WgslDeclaration& d : declarations)
    if (d.name == name) return &d;
  return nullptr;
}

bool ProgramText::declaresFunction(std::string_view name) const {
  const WgslDeclaration* d = find(name);
  return d != nullptr && d->kind == WgslDeclaration::Kind::Function;
}

void ProgramText::failAt(size_t pos, const std::string& text) const {
  gpu::ShaderMessage m;
  m.file = file;
  const SourcePosition p = positionOf(source, pos);
  m.line = p.line;
  m.column = p.column;
  const size_t begin = pos - (p.column - 1);
  m.sourceLine = source.substr(begin, source.find('\n', begin) - begin);
  m.text = text;
  throw gpu::ShaderError(gpu::formatShaderMessage(m), {m});
}

// Storage buffers rtwave's own stages bind: rays, payloads, counters, frame (group 0) and the scene.
constexpr uint32_t kPipelineStorageBuffers = 4 + GpuScene::kStorageBindings;

std::vector<UserBinding> parseUserBindings(const ProgramText& program, const WGPULimits& limits, bool allowed) {
  const std::vector<WgslToken>& t = program.tokens;
  std::vector<UserBinding> out;
  const uint32_t userStorageLimit =
      limits.maxStorageBuffersPerShaderStage > kPipelineStorageBuffers ? limits.maxStorageBuffersPerShaderStage - kPipelineStorageBuffers : 0;
  uint32_t storage = 0;
  for (const WgslDeclaration& d : program.declarations) {
    std::optional<uint64_t> group, binding;
    for (size_t i = d.firstToken; i < d.nameToken && is(t, i, "@"); i = skipAttribute(t, i)) {
      const std::string_view attribute = i + 1 < t.size() ? t[i + 1].text : "";
      if (attribute != "group" && attribute != "binding") continue;
      const std::optional<uint64_t> value = is(t, i + 2, "(") && is(t, i + 4, ")") ? integerLiteral(t[i + 3].text) : std::nullopt;
      if (!value) program.failAt(t[i].pos, "@" + std::string(attribute) + " needs an integer literal here, so that rtwave can bind it");
      (attribute == "group" ? group : binding) = value;
    }
    if (!group && !binding) continue;
    const size_t pos = t[d.firstToken].pos;
    const std::string name(d.name);
    if (!group || !binding) program.failAt(pos, "\"" + name + "\" needs both @group and @binding");
    if (d.kind != WgslDeclaration::Kind::Var) program.failAt(pos, "@group/@binding on \"" + name + "\", which is not a var");
    if (*group <= 2)
      program.failAt(pos, "@group(" + std::to_string(*group) + ") is rtwave's; put your bindings in @group(3) (\"" + name + "\")");
    if (*group != 3)
      program.failAt(pos, "@group(" + std::to_string(*group) + ") of \"" + name + "\": this device has " +
                              std::to_string(limits.maxBindGroups) + " bind groups (maxBindGroups); 0-2 are rtwave's, yours is @group(3)");
    if (!allowed)
      program.failAt(pos, "\"" + name + "\" is a @group(3) binding, which the rtwave tool cannot fill (it binds nothing there); "
                              "bind it from C++ (Renderer::setUserBuffer) or drop it");
    if (*binding >= limits.maxBindingsPerBindGroup)
      program.failAt(pos, "@binding(" + std::to_string(*binding) + ") of \"" + name + "\" is over this device's limit: " +
                              "binding numbers go from 0 to " + std::to_string(limits.maxBindingsPerBindGroup - 1) + " (maxBindingsPerBindGroup)");
    for (const UserBinding& seen : out)
      if (seen.binding == *binding)
        program.failAt(pos, "@group(3) @binding(" + std::to_string(*binding) + ") is declared twice (\"" + seen.name + "\" and \"" + name + "\")");
    UserBinding b;
    b.binding = uint32_t(*binding);
    b.name = name;
    // var<space[, access]>: the tokens between "var" and the name.
    size_t v = d.firstToken;
    while (v < d.nameToken && !is(t, v, "var")) ++v;
    const std::string_view space = is(t, v + 1, "<") ? t[v + 2].text : "";
    const std::string_view access = is(t, v + 3, ",") ? t[v + 4].text : "";
    if (space == "uniform") b.type = WGPUBufferBindingType_Uniform;
    else if (space == "storage") b.type = access == "read_write" ? WGPUBufferBindingType_Storage : WGPUBufferBindingType_ReadOnlyStorage;
    else program.failAt(pos, "@group(3) binding \"" + name + "\": only uniform and storage buffers are supported");
    if (b.type != WGPUBufferBindingType_Uniform && ++storage > userStorageLimit)
      program.failAt(pos, "\"" + name + "\" is storage buffer " + std::to_string(storage) + " of your program; this device allows " +
                              std::to_string(limits.maxStorageBuffersPerShaderStage) +
                              " per shader stage (maxStorageBuffersPerShaderStage), rtwave's stages use " +
                              std::to_string(kPipelineStorageBuffers) + ", which leaves " + std::to_string(userStorageLimit));
    out.push_back(b);
  }
  return out;
}

namespace {

// WGSL's reserved words and keywords: never a name rtwave's code could be made to mean otherwise.
const std::set<std::string_view>& keywords() {
  static const std::set<std::string_view> words = {
      "alias", "break", "case", "const", "const_assert", "continue", "continuing", "default", "diagnostic", "discard",
      "else", "enable", "false", "fn", "for", "if", "let", "loop", "override", "requires", "return", "struct", "switch",
      "true", "var", "while"};
  return words;
}

// What rtwave's parts declare (all of it reserved), and the predeclared WGSL names their code uses: an
// identifier used as a value, function or type that no part declares, locally or at module scope.
struct ReservedNames {
  std::set<std::string> rtwave, builtins;
};

ReservedNames reservedNames(const std::vector<ModulePart>& parts) {
  ReservedNames r;
  std::set<std::string> declaredAnywhere, used;
  for (const ModulePart& part : parts) {
    const std::string code = stripComments(part.text);
    const std::vector<WgslToken> t = tokenizeWgsl(code);
    for (const WgslDeclaration& d : moduleDeclarations(t)) r.rtwave.emplace(d.name);
    for (size_t i = 0; i < t.size(); ++i) {
      if (!isIdentifier(t, i)) continue;
      if (i > 0 && is(t, i - 1, "@")) {  // an attribute: neither its name nor its arguments are names
        if (is(t, i + 1, "(")) i = skipBracketed(t, i + 1) - 1;
        continue;
      }
      if (is(t, i, "var") && is(t, i + 1, "<")) {  // var<space, access> name: the name follows the list
        i = skipBracketed(t, i + 1);
        if (isIdentifier(t, i)) declaredAnywhere.emplace(t[i].text);
        continue;
      }
      const std::string name(t[i].text);
      const bool declaration = is(t, i + 1, ":") || (i > 0 && (is(t, i - 1, "let") || is(t, i - 1, "var") || is(t, i - 1, "const") ||
                                                               is(t, i - 1, "fn") || is(t, i - 1, "struct") || is(t, i - 1, "alias") ||
                                                               is(t, i - 1, "override")));
      if (declaration) declaredAnywhere.insert(name);
      else if (!(i > 0 && is(t, i - 1, "."))) used.insert(name);  // a member access names a field
    }
  }
  // rtwave's code calls the user's stages and reads the user's Payload: those the user must declare.
  static const std::set<std::string> kUsersOwn = {"Payload", "raygen", "closesthit", "miss", "resolve"};
  for (const std::string& name : used)
    if (!declaredAnywhere.count(name) && !r.rtwave.count(name) && !keywords().count(name) && !kUsersOwn.count(name))
      r.builtins.insert(name);
  return r;
}

}  // namespace

void rejectRedeclarations(const ProgramText& program, const std::vector<ModulePart>& parts) {
  const ReservedNames reserved = reservedNames(parts);
  for (const WgslDeclaration& d : program.declarations) {
    const std::string name(d.name);
    const size_t pos = program.tokens[d.nameToken].pos;
    if (reserved.rtwave.count(name))
      program.failAt(pos, "\"" + name + "\" is declared by rtwave (names starting with rt, Rt or RT_ are reserved); rename yours");
    if (reserved.builtins.count(name))
      program.failAt(pos, "\"" + name + "\" shadows the WGSL built-in of that name, which rtwave's own code uses; rename yours");
  }
}

namespace {

struct StageSignature {
  const char* name;
  std::vector<std::string> params;  // types, shorthand spelling
  const char* returns;              // "" for none
  const char* spelled;              // as README gives it
};

const std::vector<StageSignature>& stageSignatures() {
  static const std::vector<StageSignature> s = {
      {"raygen", {}, "", "fn raygen()"},
      {"closesthit", {"Payload", "RtHit"}, "", "fn closesthit(payload: Payload, hit: RtHit)"},
      {"miss", {"Payload", "RtRayDesc"}, "", "fn miss(payload: Payload, ray: RtRayDesc)"},
      {"resolve", {"vec3f", "vec2u"}, "vec4f", "fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f"},
  };
  return s;
}

// Why a value of `type` cannot sit in a storage buffer, or "" when it can (as far as tokens tell).
std::string unstorable(const std::string& type) {
  auto word = [&](std::string_view w) {
    for (size_t at = type.find(w); at != std::string::npos; at = type.find(w, at + 1)) {
      const bool startOk = at == 0 || !(std::isalnum(static_cast<unsigned char>(type[at - 1])) || type[at - 1] == '_');
      const size_t after = at + w.size();
      const bool endOk = after >= type.size() || !(std::isalnum(static_cast<unsigned char>(type[after])) || type[after] == '_');
      if (startOk && endOk) return true;
    }
    return false;
  };
  if (word("atomic")) return "an atomic, which rays cannot carry (they are copied from buffer to buffer)";
  if (word("bool")) return "a bool, which cannot be stored in a buffer (use u32)";
  if (word("ptr")) return "a pointer, which cannot be stored in a buffer";
  if (type.find("texture") != std::string::npos || word("sampler") || word("sampler_comparison"))
    return "a texture or sampler, which cannot be stored in a buffer";
  // array<T> without a count is runtime-sized: only the last member of a buffer's own struct may be.
  for (size_t at = type.find("array<"); at != std::string::npos; at = type.find("array<", at + 1)) {
    size_t depth = 0, i = at + 5;
    bool counted = false;
    for (; i < type.size(); ++i) {
      if (type[i] == '<') ++depth;
      else if (type[i] == '>' && --depth == 0) break;
      else if (type[i] == ',' && depth == 1) counted = true;
    }
    if (!counted) return "a runtime-sized array, which a ray's payload cannot hold (give the array a length)";
  }
  return "";
}

}  // namespace

void checkStageSignatures(const ProgramText& program) {
  const std::vector<WgslToken>& t = program.tokens;
  for (const StageSignature& stage : stageSignatures()) {
    const WgslDeclaration* d = program.find(stage.name);
    if (d == nullptr || d->kind != WgslDeclaration::Kind::Function || d->paramsOpen == 0) continue;
    const size_t close = skipBracketed(t, d->paramsOpen) - 1;
    const std::vector<TypedName> params = typedNames(t, d->paramsOpen, close);
    std::string returns;
    if (is(t, close + 1, "->")) returns = typeText(t, skipAttributes(t, close + 2), d->bodyOpen == 0 ? d->endToken : d->bodyOpen);
    bool ok = params.size() == stage.params.size() && returns == stage.returns;
    for (size_t k = 0; ok && k < params.size(); ++k) ok = params[k].type == stage.params[k];
    if (ok) continue;
    std::string yours = "fn " + std::string(stage.name) + "(";
    for (size_t k = 0; k < params.size(); ++k)
      yours += (k ? ", " : "") + std::string(t[params[k].nameToken].text) + ": " + params[k].type;
    yours += ")" + (returns.empty() ? "" : " -> " + returns);
    program.failAt(t[d->nameToken].pos, "the " + std::string(stage.name) + " stage must be declared as " + stage.spelled + ", not " +
                                            yours + " (see README: user stages)");
  }
  // The Payload and every struct it holds, member by member.
  const WgslDeclaration* payload = program.find("Payload");
  if (payload == nullptr || payload->kind != WgslDeclaration::Kind::Struct || payload->bodyOpen == 0) return;
  std::vector<const WgslDeclaration*> work = {payload};
  std::set<std::string_view> seen = {"Payload"};
  while (!work.empty()) {
    const WgslDeclaration* s = work.back();
    work.pop_back();
    for (const TypedName& member : typedNames(t, s->bodyOpen, s->endToken - 1)) {
      const std::string why = unstorable(member.type);
      const std::string where = s == payload ? "Payload" : "struct " + std::string(s->name) + " (held by Payload)";
      if (!why.empty())
        program.failAt(t[member.nameToken].pos, where + " member \"" + std::string(t[member.nameToken].text) + "\" is " + why);
      for (size_t i = member.typeToken; i < t.size() && i < s->endToken && !is(t, i, ","); ++i)
        if (const WgslDeclaration* inner = isIdentifier(t, i) ? program.find(t[i].text) : nullptr;
            inner != nullptr && inner->kind == WgslDeclaration::Kind::Struct && inner->bodyOpen != 0 && seen.insert(inner->name).second)
          work.push_back(inner);
    }
  }
}

ProgramDirectives readDirectives(const std::string& source, const std::string& file) {
  ProgramDirectives out;
  size_t line = 1, nested = 0;
  bool codeOnLine = false;
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
  };
  for (size_t i = 0; i < source.size(); ++i) {
    const char c = source[i];
    if (c == '\n') {
      ++line;
      codeOnLine = false;
    } else if (source.compare(i, 2, "/*") == 0) {
      ++nested;
      ++i;
    } else if (nested > 0 && source.compare(i, 2, "*/") == 0) {
      --nested;
      ++i;
    } else if (nested == 0 && source.compare(i, 2, "//") == 0) {
      const size_t end = std::min(source.find('\n', i), source.size());
      const std::string_view text = trim(std::string_view(source.data() + i + 2, end - i - 2));
      i = end - 1;
      if (text.substr(0, 7) != "rtwave:") continue;
      const std::string where = file + ":" + std::to_string(line) + ": ";
      if (codeOnLine) throw Error(where + "\"// rtwave:\" lines must stand alone: put it on a line of its own, before the code");
      const std::string_view directive = trim(text.substr(7));
      std::string_view value, keyword;
      std::optional<uint32_t>* slot = nullptr;
      for (auto [name, target] : {std::pair{std::string_view("max-depth"), &out.maxDepth}, std::pair{std::string_view("max_depth"), &out.maxDepth},
                                  std::pair{std::string_view("min-depth"), &out.minDepth}, std::pair{std::string_view("min_depth"), &out.minDepth}})
        if (directive.size() > name.size() && directive.substr(0, name.size()) == name &&
            (directive[name.size()] == ' ' || directive[name.size()] == '\t')) {
          value = trim(directive.substr(name.size()));
          keyword = name;
          slot = target;
        }
      if (slot == nullptr || value.empty())
        throw Error(where + "\"// rtwave: " + std::string(directive.substr(0, 60)) +
                    "\" is not a directive rtwave knows; there are: // rtwave: max-depth N, // rtwave: min-depth N");
      if (*slot) throw Error(where + "a second \"// rtwave: " + std::string(keyword) + "\" line; give it once");
      if (value.size() > 2 || value.find_first_not_of("0123456789") != std::string::npos || std::stoul(std::string(value)) < 1 ||
          std::stoul(std::string(value)) > kMaxProgramDepth)
        throw Error(where + "\"// rtwave: " + std::string(keyword) + " " + std::string(value.substr(0, 20)) +
                    "\": the depth must be a whole number from 1 to " + std::to_string(kMaxProgramDepth) + " (rounds of TRACE + SHADE)");
      *slot = uint32_t(std::stoul(std::string(value)));
      if (out.maxDepth && out.minDepth && *out.minDepth > *out.maxDepth)
        throw Error(where + "min-depth " + std::to_string(*out.minDepth) + " is over the program's max-depth " + std::to_string(*out.maxDepth));
    } else if (nested == 0 && c != ' ' && c != '\t' && c != '\r') {
      codeOnLine = true;
    }
  }
  return out;
}

namespace {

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

struct Call {
  std::string_view callee;
  size_t pos;
};

}  // namespace

void checkStageRules(const ProgramText& program) {
  const std::vector<WgslToken>& t = program.tokens;
  // Each user function's calls, in order: an identifier followed by "(" in its body.
  std::map<std::string_view, size_t> index;
  std::vector<const WgslDeclaration*> functions;
  for (const WgslDeclaration& d : program.declarations)
    if (d.kind == WgslDeclaration::Kind::Function && d.bodyOpen != 0 && index.emplace(d.name, functions.size()).second)
      functions.push_back(&d);
  std::vector<std::vector<Call>> calls(functions.size());
  for (size_t f = 0; f < functions.size(); ++f)
    for (size_t i = functions[f]->bodyOpen + 1; i + 1 < functions[f]->endToken; ++i)
      if (isIdentifier(t, i) && is(t, i + 1, "(")) calls[f].push_back({t[i].text, t[i].pos});

  // Recursion and depth: the longest chain below each function, by an explicit-stack depth-first walk.
  enum class State : uint8_t { Unvisited, Open, Done };
  std::vector<State> state(functions.size(), State::Unvisited);
  std::vector<size_t> height(functions.size(), 1);
  for (size_t root = 0; root < functions.size(); ++root) {
    if (state[root] != State::Unvisited) continue;
    std::vector<std::pair<size_t, size_t>> stack = {{root, 0}};  // function, next call to follow
    state[root] = State::Open;
    while (!stack.empty()) {
      auto& [f, next] = stack.back();
      if (next == calls[f].size()) {
        state[f] = State::Done;
        const size_t done = f;
        stack.pop_back();
        if (!stack.empty()) height[stack.back().first] = std::max(height[stack.back().first], height[done] + 1);
        continue;
      }
      const Call& call = calls[f][next++];
      const auto callee = index.find(call.callee);
      if (callee == index.end()) continue;  // a built-in or one of rtwave's
      const size_t g = callee->second;
      if (state[g] == State::Open) {
        std::string chain;
        for (auto it = std::find_if(stack.begin(), stack.end(), [&](const auto& e) { return e.first == g; }); it != stack.end(); ++it)
          chain += std::string(functions[it->first]->name) + " -> ";
        program.failAt(call.pos, "recursion: " + chain + std::string(call.callee) + "; WGSL does not allow a function to call itself");
      }
      if (state[g] == State::Done) {
        height[f] = std::max(height[f], height[g] + 1);
      } else {
        state[g] = State::Open;
        stack.push_back({g, 0});
      }
      if (stack.size() > kMaxCallDepth)
        program.failAt(call.pos, "calls nest more than " + std::to_string(kMaxCallDepth) + " deep from fn " +
                                     std::string(functions[stack.front().first]->name) + ", over rtwave's limit of " +
                                     std::to_string(kMaxCallDepth) + " (the compiler's stack): flatten the chain");
    }
  }
  for (size_t f = 0; f < functions.size(); ++f)
    if (height[f] > kMaxCallDepth)
      program.failAt(t[functions[f]->nameToken].pos, "calls nest " + std::to_string(height[f]) + " deep from fn " +
                                                         std::string(functions[f]->name) + ", over rtwave's limit of " +
                                                         std::to_string(kMaxCallDepth) + " (the compiler's stack): flatten the chain");

  // Which rtwave functions each stage reaches: a breadth-first walk that remembers how it got there.
  for (const char* stage : {"raygen", "closesthit", "miss", "resolve"}) {
    const auto s = index.find(stage);
    if (s == index.end()) continue;
    std::vector<size_t> parent(functions.size(), SIZE_MAX), queue = {s->second};
    std::vector<bool> reached(functions.size(), false);
    reached[s->second] = true;
    for (size_t q = 0; q < queue.size(); ++q) {
      const size_t f = queue[q];
      for (const Call& call : calls[f]) {
        for (const StageRule& rule : stageRules()) {
          if (call.callee != rule.function || rule.stages.count(stage) != 0) continue;
          std::vector<std::string_view> path;
          for (size_t g = f; g != s->second; g = parent[g]) path.push_back(functions[g]->name);
          std::string through;
          for (size_t k = path.size(); k-- > 0;) through += (k + 1 == path.size() ? " through " : " -> ") + std::string(path[k]);
          program.failAt(call.pos, std::string(call.callee) + " is called in " + stage + through + ": " + rule.why);
        }
        const auto callee = index.find(call.callee);
        if (callee != index.end() && !reached[callee->second]) {
          reached[callee->second] = true;
          parent[callee->second] = f;
          queue.push_back(callee->second);
        }
      }
    }
  }
}

}  // namespace rtwave
