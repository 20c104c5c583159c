// Sample values for user stages (SPEC §10): rtSample1D(dimension) and rtSample2D(dimension) give the
// current pixel's sample rtSampleIndex() in [0, 1), a function of (pixel, sample index, dimension)
// only: never of tiling, sharding or the number of machines. The sampler the renderer was given
// (Renderer::setSampler, `--sampler`) makes them:
//
// - sobol (the default): Owen-scrambled Sobol points, shuffled and scrambled as B. Burley, "Practical
//   Hash-based Owen Scrambling" (JCGT 2020) does, padded in pairs: dimensions 2k and 2k+1 are the
//   first two Sobol dimensions, with the pair's own shuffle of the sample index and its own
//   scrambles. Every dimension is stratified, and every pair (2k, 2k+1), which rtSample2D at an
//   even dimension returns, is a (0, m, 2)-net in the first 2^m samples: every 2^a x 2^b cell of
//   area 2^-m holds exactly one point. Give each 2D decision (a pixel position, a light sample, a
//   direction) such a pair. Pairs are decorrelated by their shuffles; each pixel scrambles with its
//   own seed, so errors are independent between pixels.
// - independent: a hash of (pixel, sample index, dimension), the white noise that rtHash gives.

const RT_SAMPLER_SOBOL: u32 = 0u;
const RT_SAMPLER_INDEPENDENT: u32 = 1u;

// Sobol dimension 0 or 1 of point `index`, as 32 fraction bits: the van der Corput sequence, and the
// dimension whose direction numbers follow x + 1 (each the one before xor itself shifted once).
fn rtSobol(index: u32, dimension: u32) -> u32 {
  if (dimension == 0u) {
    return reverseBits(index);
  }
  var v = 0x80000000u;
  var x = 0u;
  for (var i = index; i != 0u; i >>= 1u) {
    if ((i & 1u) != 0u) {
      x ^= v;
    }
    v ^= v >> 1u;
  }
  return x;
}

// A random permutation of [0, 2^32) that keeps every dyadic interval's points within one (N.
// Vegdahl's improvement of Burley's Laine-Karras hash), on the reversed bits: a nested uniform scramble.
fn rtOwenScramble(x: u32, seed: u32) -> u32 {
  var v = reverseBits(x);
  v ^= v * 0x3D20ADEAu;
  v += seed;
  v *= (seed >> 16u) | 1u;
  v ^= v * 0x05526C56u;
  v ^= v * 0x53A22864u;
  return reverseBits(v);
}

fn rtSampleBits(dimension: u32) -> u32 {
  let pixel = rtHash(rtPixel ^ 0x5BD1E995u);
  if (rtParams.sampler == RT_SAMPLER_INDEPENDENT) {
    return rtHash(rtHash(pixel ^ rtParams.sampleIndex) ^ rtHash(dimension + 0x68E31DA4u));
  }
  let seed = rtHash(pixel ^ rtHash((dimension >> 1u) + 0x9E3779B9u));
  let index = rtOwenScramble(rtParams.sampleIndex, seed);
  return rtOwenScramble(rtSobol(index, dimension & 1u), rtHash(seed + (dimension & 1u) + 1u));
}

// The current pixel's sample in `dimension`, in [0, 1) (24 bits: the values f32 holds below 1).
fn rtSample1D(dimension: u32) -> f32 {
  return f32(rtSampleBits(dimension) >> 8u) / 16777216.0;
}

// Dimensions `dimension` and `dimension` + 1: a stratified pair when `dimension` is even.
fn rtSample2D(dimension: u32) -> vec2f {
  return vec2f(rtSample1D(dimension), rtSample1D(dimension + 1u));
}
