// Size arithmetic on numbers read from files. A file can hold any 64-bit value, so a sum or product
// of two of them may wrap around; these report that instead of returning the wrapped value.
#pragma once

#include <cstddef>
#include <optional>

namespace rtwave {

[[nodiscard]] inline std::optional<size_t> checkedAdd(size_t a, size_t b) {
  size_t out = 0;
  if (__builtin_add_overflow(a, b, &out)) return std::nullopt;
  return out;
}

[[nodiscard]] inline std::optional<size_t> checkedMul(size_t a, size_t b) {
  size_t out = 0;
  if (__builtin_mul_overflow(a, b, &out)) return std::nullopt;
  return out;
}

// [offset, offset + length) lies within [0, size), without computing offset + length.
[[nodiscard]] constexpr bool rangeFits(size_t offset, size_t length, size_t size) {
  return offset <= size && length <= size - offset;
}

}  // namespace rtwave
