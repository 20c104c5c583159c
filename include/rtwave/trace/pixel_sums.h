// The exact sums rtAccumulate keeps (rt_stages.wgsl): per pixel and channel a 96-bit two's-complement
// fixed-point number with 24 fraction bits. Integer sums do not depend on the order in which they are
// added, so the sums of disjoint sample ranges, rendered anywhere, add up to the bits one renderer
// would hold after all of them (SPEC §12): what `rtwave merge` relies on.
#pragma once

#include <cstdint>
#include <vector>

namespace rtwave {

inline constexpr uint32_t kSumWordsPerPixel = 9;  // R, G, B: 3 words each, least significant first

struct PixelSums {
  uint32_t width = 0, height = 0;
  uint32_t firstSample = 0, samples = 0;  // the sample indices summed: firstSample .. firstSample + samples - 1
  std::vector<uint32_t> words;            // kSumWordsPerPixel per pixel, row-major from the top-left pixel
};

// Adds `part` into `total` word by word with carries, modulo 2^96 per channel as the GPU's atomics
// add (`part` has as many words as `total`).
void addSums(std::vector<uint32_t>& total, const std::vector<uint32_t>& part);

// One channel's 96-bit sum as the nearest f32, exactly as rtFixedToF32 rounds it.
float fixedToFloat(const uint32_t words[3]);

// The mean radiance (RGBA, alpha 1) that an identity resolve outputs after `sums.samples` samples:
// each channel's sum as fixedToFloat, divided by the sample count in f32. Computed on the host, so
// that an image rendered whole and one merged from parts have the same bits on every device.
std::vector<float> meanRadiance(const PixelSums& sums);

}  // namespace rtwave
