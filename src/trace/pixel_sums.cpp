#include "rtwave/trace/pixel_sums.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "rtwave/error.h"

namespace rtwave {

void addSums(std::vector<uint32_t>& total, const std::vector<uint32_t>& part) {
  if (part.size() != total.size()) throw Error("addSums: the sums have different sizes");
  for (size_t i = 0; i + 3 <= total.size(); i += 3) {
    uint64_t carry = 0;
    for (size_t w = 0; w < 3; ++w) {
      const uint64_t s = uint64_t(total[i + w]) + part[i + w] + carry;
      total[i + w] = uint32_t(s);
      carry = s >> 32;
    }
  }
}

// Mirrors rtFixedToF32: the magnitude's top 32 significant bits, with a sticky bit for the rest, made
// a float (one rounding, to nearest even) and scaled by a power of two (exact).
float fixedToFloat(const uint32_t words[3]) {
  uint32_t a[3] = {words[0], words[1], words[2]};
  const bool negative = (a[2] >> 31) != 0;
  if (negative) {
    for (uint32_t& w : a) w = ~w;
    if (++a[0] == 0 && ++a[1] == 0) ++a[2];
  }
  const auto funnel = [](uint32_t hi, uint32_t lo, int s) { return s == 0 ? hi : (hi << s) | (lo >> (32 - s)); };
  uint32_t m = a[0];
  int e = -24;
  if (a[2] != 0) {
    const int s = std::countl_zero(a[2]);
    const uint32_t rest = (s == 32 ? 0u : a[1] << s) | a[0];
    m = funnel(a[2], a[1], s) | (rest != 0 ? 1u : 0u);
    e = 40 - s;
  } else if (a[1] != 0) {
    const int s = std::countl_zero(a[1]);
    m = funnel(a[1], a[0], s) | ((a[0] << s) != 0 ? 1u : 0u);
    e = 8 - s;
  }
  const float f = std::ldexp(float(m), e);
  return negative ? -f : f;
}

std::vector<float> meanRadiance(const PixelSums& sums) {
  const size_t pixels = size_t(sums.width) * sums.height;
  if (sums.words.size() != pixels * kSumWordsPerPixel) throw Error("meanRadiance: the sums do not match their size");
  const float n = float(std::max(sums.samples, 1u));
  std::vector<float> rgba(pixels * 4);
  for (size_t p = 0; p < pixels; ++p) {
    for (size_t c = 0; c < 3; ++c) rgba[p * 4 + c] = fixedToFloat(&sums.words[p * kSumWordsPerPixel + 3 * c]) / n;
    rgba[p * 4 + 3] = 1.0f;
  }
  return rgba;
}

}  // namespace rtwave
