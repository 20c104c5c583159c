// The built-in denoiser (SPEC §10; Denoiser in include/rtwave/trace/denoiser.h): edge-avoiding à-trous
// wavelet filtering guided by albedo, normal and depth, with variance-guided luminance weights, after
// Schied et al., "Spatiotemporal Variance-Guided Filtering" (HPG 2017), spatially: the image is one
// frame's mean over its samples.
//   DEMODULATE  irradiance = radiance / albedo (textures stay out of the blur), non-finite values
//               made 0, and its luminance variance: the renderer's per-pixel estimate from the spread
//               of the samples where it has one (color's alpha >= 0), averaged over an edge-aware
//               7x7 neighbourhood, else the spatial variance of that neighbourhood
//   ATROUS      one 5x5 B3-spline pass at a step of 2^i pixels; weights: the normals' agreement, the
//               depth difference against the local depth gradient, and the luminance difference
//               against the filtered variance's deviation; the variance is filtered with the
//               squared weights
//   REMODULATE  radiance = irradiance x albedo
// Pixels where nothing was hit (normal and distance 0) keep their radiance and take no part.

struct DenoiseParams {
  width: u32,
  height: u32,
  step: u32,           // ATROUS: the pass's pixel step
  pad: u32,
  sigmaLuminance: f32,          // with a spatial variance estimate
  sigmaNormal: f32,             // the exponent of the normals' cosine
  sigmaDepth: f32,
  sigmaLuminanceMeasured: f32,  // with the renderer's per-pixel variance
}

@group(0) @binding(0) var<uniform> params: DenoiseParams;
@group(0) @binding(1) var<storage, read> color: array<vec4f>;         // radiance, and the variance of its luminance (< 0: unknown)
@group(0) @binding(2) var<storage, read> albedo: array<vec4f>;
@group(0) @binding(3) var<storage, read> normalDistance: array<vec4f>; // xyz normal, w distance (0: nothing hit)
@group(0) @binding(4) var<storage, read> filterIn: array<vec4f>;        // irradiance rgb, variance a
@group(0) @binding(5) var<storage, read_write> filterOut: array<vec4f>;

const LUMINANCE = vec3f(0.2126, 0.7152, 0.0722);
const EPSILON: f32 = 1e-6;

fn pixelOf(gid: vec3u) -> i32 {
  if (gid.x >= params.width || gid.y >= params.height) {
    return -1;
  }
  return i32(gid.x + gid.y * params.width);
}

fn indexAt(x: i32, y: i32) -> i32 {
  if (x < 0 || y < 0 || x >= i32(params.width) || y >= i32(params.height)) {
    return -1;
  }
  return x + y * i32(params.width);
}

fn finite3(c: vec3f) -> vec3f {
  // NaN fails every comparison; infinities fail the bound.
  return select(vec3f(0.0), c, abs(c) <= vec3f(3.0e38));
}

// What radiance is divided by, and the filtered irradiance multiplied by: the albedo, kept off 0 so
// that dark texels do not blow up. Continuous: a jump (such as dark albedos left undivided) would put
// pixels either side of it in different units, and the filter would mix them (red on cyan metal).
fn demodulator(a: vec3f) -> vec3f {
  return max(a, vec3f(0.05));
}

fn demodulated(i: i32) -> vec3f {
  return finite3(color[i].rgb) / demodulator(albedo[i].rgb);
}

// The variance of demodulated(i)'s luminance, from the renderer's (< 0: unknown).
fn demodulatedVariance(i: i32) -> f32 {
  let l = dot(demodulator(albedo[i].rgb), LUMINANCE);
  let v = color[i].a;
  return select(-1.0, v / (l * l), v >= 0.0 && v <= 3.0e38);
}

fn hitAt(i: i32) -> bool {
  return normalDistance[i].w > 0.0;
}

// The depth change per pixel at p: the larger of the one-sided differences along each axis.
fn depthGradient(x: i32, y: i32, z: f32) -> vec2f {
  var g = vec2f(0.0);
  let offsets = array<vec2i, 4>(vec2i(1, 0), vec2i(-1, 0), vec2i(0, 1), vec2i(0, -1));
  for (var k = 0; k < 4; k++) {
    let j = indexAt(x + offsets[k].x, y + offsets[k].y);
    if (j >= 0 && hitAt(j)) {
      let d = abs(normalDistance[j].w - z);
      if (k < 2) {
        g.x = max(g.x, d);
      } else {
        g.y = max(g.y, d);
      }
    }
  }
  return g;
}

// How much neighbour j (at offset o) resembles pixel i, by geometry alone.
fn geometryWeight(i: i32, j: i32, o: vec2i, gradient: vec2f) -> f32 {
  if (!hitAt(j)) {
    return 0.0;
  }
  let wn = pow(max(0.0, dot(normalDistance[i].xyz, normalDistance[j].xyz)), params.sigmaNormal);
  let dz = abs(normalDistance[i].w - normalDistance[j].w);
  let wz = exp(-dz / (params.sigmaDepth * dot(gradient, abs(vec2f(o))) + EPSILON));
  return wn * wz;
}

@compute @workgroup_size(8, 8)
fn denoiseDemodulate(@builtin(global_invocation_id) gid: vec3u) {
  let i = pixelOf(gid);
  if (i < 0) {
    return;
  }
  let c = demodulated(i);
  if (!hitAt(i)) {
    filterOut[i] = vec4f(c, 0.0);
    return;
  }
  let x = i32(gid.x);
  let y = i32(gid.y);
  let gradient = depthGradient(x, y, normalDistance[i].w);
  var sum = 0.0;
  var sum2 = 0.0;
  var weight = 0.0;
  var known = 0.0;
  var knownWeight = 0.0;
  for (var dy = -3; dy <= 3; dy++) {
    for (var dx = -3; dx <= 3; dx++) {
      let j = indexAt(x + dx, y + dy);
      if (j < 0) {
        continue;
      }
      let w = geometryWeight(i, j, vec2i(dx, dy), gradient);
      let l = dot(demodulated(j), LUMINANCE);
      sum += w * l;
      sum2 += w * l * l;
      weight += w;
      let v = demodulatedVariance(j);
      if (v >= 0.0) {
        known += w * v;
        knownWeight += w;
      }
    }
  }
  let mean = sum / max(weight, EPSILON);
  let spatial = max(0.0, sum2 / max(weight, EPSILON) - mean * mean);
  filterOut[i] = vec4f(c, select(spatial, known / max(knownWeight, EPSILON), demodulatedVariance(i) >= 0.0 && knownWeight > 0.0));
}

@compute @workgroup_size(8, 8)
fn denoiseAtrous(@builtin(global_invocation_id) gid: vec3u) {
  let i = pixelOf(gid);
  if (i < 0) {
    return;
  }
  let centre = filterIn[i];
  if (!hitAt(i)) {
    filterOut[i] = centre;
    return;
  }
  let x = i32(gid.x);
  let y = i32(gid.y);
  let step = i32(params.step);
  let gradient = depthGradient(x, y, normalDistance[i].w);
  // The variance's deviation, blurred 3x3 (Gaussian) for a steadier luminance weight.
  var blurred = 0.0;
  var blurWeight = 0.0;
  for (var dy = -1; dy <= 1; dy++) {
    for (var dx = -1; dx <= 1; dx++) {
      let j = indexAt(x + dx, y + dy);
      if (j >= 0 && hitAt(j)) {
        let g = select(0.5, 1.0, dx == 0) * select(0.5, 1.0, dy == 0);
        blurred += g * filterIn[j].a;
        blurWeight += g;
      }
    }
  }
  let deviation = sqrt(max(blurred / max(blurWeight, EPSILON), 0.0));
  let l = dot(centre.rgb, LUMINANCE);
  let sigma = select(params.sigmaLuminance, params.sigmaLuminanceMeasured, demodulatedVariance(i) >= 0.0);
  let kernel = array<f32, 3>(0.375, 0.25, 0.0625);
  var sum = vec3f(0.0);
  var variance = 0.0;
  var weight = 0.0;
  for (var dy = -2; dy <= 2; dy++) {
    for (var dx = -2; dx <= 2; dx++) {
      let j = indexAt(x + dx * step, y + dy * step);
      if (j < 0) {
        continue;
      }
      let q = filterIn[j];
      let h = kernel[abs(dx)] * kernel[abs(dy)];
      let wl = exp(-abs(l - dot(q.rgb, LUMINANCE)) / (sigma * deviation + EPSILON));
      let w = h * geometryWeight(i, j, vec2i(dx * step, dy * step), gradient) * wl;
      sum += w * q.rgb;
      variance += w * w * q.a;
      weight += w;
    }
  }
  // The centre always counts (its weights are 1), so weight > 0.
  filterOut[i] = vec4f(sum / weight, variance / (weight * weight));
}

@compute @workgroup_size(8, 8)
fn denoiseRemodulate(@builtin(global_invocation_id) gid: vec3u) {
  let i = pixelOf(gid);
  if (i < 0) {
    return;
  }
  if (!hitAt(i)) {
    filterOut[i] = vec4f(finite3(color[i].rgb), 1.0);
    return;
  }
  filterOut[i] = vec4f(filterIn[i].rgb * demodulator(albedo[i].rgb), 1.0);
}
