# Writes OUTPUT: a C++ file defining NAMESPACE::SYMBOL as the bytes of INPUT (see EmbedWgsl.cmake).
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
string(REGEX REPLACE "(('\\\\x[0-9a-f][0-9a-f]',){24})" "\\1\n" bytes "${bytes}")
file(WRITE "${OUTPUT}" "// Generated from ${INPUT}; edit that file instead.
#include <string_view>
namespace ${NAMESPACE} {
namespace {
constexpr char kBytes[] = {
${bytes}'\\0'};
}  // namespace
extern const std::string_view ${SYMBOL}(kBytes, ${size});
}  // namespace ${NAMESPACE}
")
