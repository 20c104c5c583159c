// What rtwave checks in a user's program before the compiler sees it: that it is UTF-8 with balanced
// brackets, the stages it declares and their signatures, what a Payload may hold, its @group(3)
// bindings, names it must not redeclare (rtwave's and the WGSL built-ins rtwave's code uses), how
// deep its calls nest, the depth it asks for, and which stage calls which rtwave function. Each
// mistake is a gpu::ShaderError at the user's line and column, like the compiler's own messages (or
// rtwave::Error where there is no line to point at). Every check is linear in the program and uses
// no recursion: hostile programs cost time in proportion to their size, never the stack.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rtwave/trace/wavefront.h"
#include "trace/module_source.h"
#include "trace/wgsl_tokens.h"

namespace rtwave {

// The deepest chain of calls between a program's own functions that rtwave passes to the compiler
// (Tint's recursive passes overflow the stack on chains of a few thousand).
inline constexpr size_t kMaxCallDepth = 64;

// A module-scope declaration of the user's program.
struct WgslDeclaration {
  enum class Kind { Function, Struct, Alias, Const, Override, Var };
  Kind kind;
  std::string_view name;
  size_t nameToken;              // index of the name in ProgramText::tokens
  size_t firstToken, endToken;   // the declaration's tokens, attributes included: [first, end)
  size_t bodyOpen = 0;           // Function, Struct: the "{" token (endToken is one past its "}")
  size_t paramsOpen = 0;         // Function: the "(" token
};

// The user's program as every check reads it. Throws gpu::ShaderError at the first byte that is not
// UTF-8 and at an unbalanced bracket, so that no later check (nor the compiler, which would name an
// rtwave file) sees either.
struct ProgramText {
  std::string file, source;
  std::string code;  // `source` with its comments blanked: same lines, columns and byte offsets
  std::vector<WgslToken> tokens;
  std::vector<WgslDeclaration> declarations;

  ProgramText(std::string source, std::string file);
  [[nodiscard]] const WgslDeclaration* find(std::string_view name) const;
  [[nodiscard]] bool declaresFunction(std::string_view name) const;
  // Throws gpu::ShaderError at byte `pos` of the user's file.
  [[noreturn]] void failAt(size_t pos, const std::string& text) const;
};

// The program's @group(3) buffers, checked against the device's limits and rtwave's own groups.
// `allowed` false (the command-line tool, which binds nothing there): any @group(3) binding is an
// error at its line.
[[nodiscard]] std::vector<UserBinding> parseUserBindings(const ProgramText& program, const WGPULimits& limits, bool allowed = true);

// Rejects a user declaration of a name one of rtwave's `parts` declares, or of a WGSL built-in
// (function, type, enumerant) that their code uses: WGSL lets a module-scope declaration shadow a
// built-in, which would change what rtwave's code means.
void rejectRedeclarations(const ProgramText& program, const std::vector<ModulePart>& parts);

// The stages' signatures as README gives them (raygen(), closesthit(Payload, RtHit),
// miss(Payload, RtRayDesc), resolve(vec3f, vec2u) -> vec4f), and a Payload that can live in a
// buffer: no atomics, runtime-sized arrays, pointers, textures, samplers or bools, in it or in the
// structs it holds.
void checkStageSignatures(const ProgramText& program);

// What a program file's directives say: lines `// rtwave: max-depth N`, the rounds it gets unless
// the caller says otherwise, and `// rtwave: min-depth N`, the rounds it needs to produce its lighting
// (the tool warns below it). Each 1..kMaxProgramDepth, at most once. Any comment starting `rtwave:`
// is a directive: one that does not parse, or that follows code on its line, is an error at its line.
struct ProgramDirectives {
  std::optional<uint32_t> maxDepth, minDepth;
};
[[nodiscard]] ProgramDirectives readDirectives(const std::string& source, const std::string& file);

// Which stage may call what: rtEmitPrimaryRay only in raygen, rtEmitRay only in closesthit and miss,
// rtAccumulate in neither resolve. Follows calls through the user's own functions; a misuse is an
// error at the call. Also refuses recursion and calls nested deeper than kMaxCallDepth.
void checkStageRules(const ProgramText& program);

}  // namespace rtwave
