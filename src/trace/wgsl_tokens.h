// A WGSL tokenizer for the checks rtwave makes on a user's program before the compiler sees it
// (program_checks.h). It is linear in the source and iterative: hostile programs (a 50,000-character
// identifier, 20,000 nested calls or braces) cost time in proportion to their size and no stack.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rtwave {

struct WgslToken {
  enum class Kind { Identifier, Number, Symbol };
  Kind kind;
  std::string_view text;  // into the code the tokens were made from
  size_t pos;             // byte offset of the token in that code
  size_t depth;           // braces open before the token: 0 at module scope
};

// Where a byte of a source lies: 1-based line and column (in bytes, as Tint counts them).
struct SourcePosition {
  size_t line = 1, column = 1;
};
SourcePosition positionOf(std::string_view source, size_t pos);

// `src` with // and /* */ comments (which nest in WGSL) turned into spaces, newlines kept, so every
// byte keeps its line and column.
[[nodiscard]] std::string stripComments(std::string_view src);

// The first byte of `src` that is not valid UTF-8 (WGSL source is UTF-8), or nullopt.
[[nodiscard]] std::optional<size_t> firstInvalidUtf8(std::string_view src);

// The tokens of comment-stripped `code`. "->" is one symbol; every other symbol is one byte. A byte
// from 0x80 up continues an identifier (WGSL identifiers may be Unicode). Brace balance is not checked
// here: see unbalancedBracket.
[[nodiscard]] std::vector<WgslToken> tokenizeWgsl(std::string_view code);

// The first bracket ((, [, {) left open or closed without its opener, with what is wrong, or nullopt.
struct BracketProblem {
  size_t pos;
  std::string text;
  std::optional<size_t> openedAt = std::nullopt;  // the opener a mismatched close meets
};
[[nodiscard]] std::optional<BracketProblem> unbalancedBracket(const std::vector<WgslToken>& tokens);

// Index of the token after the one that closes the bracket at `open` (an "(", "[", "{" or "<" token;
// "<" counts only angle brackets), or tokens.size() when it is never closed.
[[nodiscard]] size_t skipBracketed(const std::vector<WgslToken>& tokens, size_t open);

}  // namespace rtwave
