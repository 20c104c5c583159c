// What rtwave checks in a user's program before the compiler sees it: the stages it declares, its
// @group(3) bindings, names it must not redeclare, the depth it asks for, and which stage calls which
// rtwave function. Each mistake is a gpu::ShaderError at the user's line and column, like the
// compiler's own messages (or rtwave::Error where there is no line to point at).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trace/module_source.h"
#include "rtwave/trace/wavefront.h"

namespace rtwave {

// `src` with // and /* */ comments blanked out (newlines kept, so lines and columns still match).
[[nodiscard]] std::string stripComments(const std::string& src);

// Whether `code` (comments stripped) declares `fn name(`.
[[nodiscard]] bool declaresFunction(const std::string& code, const std::string& name);

// The 1-based line of the first match of `pattern` in `source` (1 when there is none).
[[nodiscard]] size_t lineOf(const std::string& source, const std::string& pattern);

// The program's @group(3) buffers, checked against the device's limits and rtwave's own groups.
[[nodiscard]] std::vector<UserBinding> parseUserBindings(const std::string& code, const std::string& file,
                                                         const WGPULimits& limits);

// Rejects a user declaration of a name one of rtwave's `parts` declares.
void rejectRedeclarations(const std::string& code, const std::string& file, const std::vector<ModulePart>& parts);

// The depth a program file asks for with a line `// rtwave: max-depth N` (1..kMaxProgramDepth), or
// nothing when it has none. A malformed or out-of-range value is an error at its line.
[[nodiscard]] std::optional<uint32_t> declaredMaxDepth(const std::string& source, const std::string& file);

// Which stage may call what: rtEmitPrimaryRay only in raygen, rtEmitRay only in closesthit and miss,
// rtAccumulate in neither resolve. Follows calls through the user's own functions; a misuse is an
// error at the call.
void checkStageRules(const std::string& code, const std::string& file);

}  // namespace rtwave
