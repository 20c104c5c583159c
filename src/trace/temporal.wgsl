// Temporal accumulation with reprojection (TemporalAccumulator in include/rtwave/trace/temporal.h), in
// place in a renderer's frame tile: each pixel's resolved mean over the N samples taken since the
// camera last moved is blended with what earlier frames saw at the same point of the scene.
//   GATHER copies every tile's means into one image first, so that ACCUMULATE can read any pixel's
//   while it writes its own.
//   When the camera has moved, the pixel's first hit (the normal guide's distance along the centre
//   ray: through a mirror, the point's virtual image) is projected into the previous camera and the
//   history read there bilinearly, each tap kept only where the previous frame saw a surface at that
//   distance facing the same way (disocclusion: the tap is dropped), or, for a pixel that sees the sky,
//   sky there too. That history is then clipped to the current frame's 3x3 neighbourhood (its mean
//   +- GAMMA deviations per channel; Salvi 2016): what no pixel around shows now, such as the trail
//   an edge's antialiased mix leaves where the edge moved on, goes, while one noisy sample a pixel
//   keeps the bounds wide. The result, capped at `cap` samples' weight, is the pixel's base.
//   Every frame: display = (base x its weight + mean x N) / (its weight + N), written over the frame's
//   output (the variance of the mean's luminance scaled to match), and kept as the next history.
// Object motion is not followed (camera reprojection only): a moving object's old place is dropped
// by the depth test where the background shows through it, and may smear where it does not.

struct TemporalParams {
  width: u32,
  height: u32,
  first: u32,         // the tile's first pixel in the image
  pixels: u32,
  groupsX: u32,       // threads run as a 2D grid of 64-thread groups
  samples: u32,       // N: the renderer's samples since its last reset
  moved: u32,         // the camera moved since the last frame: reproject
  historyValid: u32,  // 0: no history yet
  eye: vec3f,
  tanHalfFov: f32,
  forward: vec3f,
  aspect: f32,
  right: vec3f,
  cap: f32,           // most samples' weight a history keeps (older light fades)
  up: vec3f,
  pad0: f32,
  prevEye: vec3f,
  prevTanHalfFov: f32,
  prevForward: vec3f,
  prevAspect: f32,
  prevRight: vec3f,
  pad1: f32,
  prevUp: vec3f,
  pad2: f32,
}

const FRAME_WORDS: u32 = 16u;   // RT_FRAME_WORDS
const OUTPUT_WORD: u32 = 9u;    // RT_FRAME_OUTPUT_WORD
const VARIANCE_WORD: u32 = 15u; // RT_FRAME_MOMENT_WORD + 2
const DEPTH_TOLERANCE: f32 = 0.03;  // of the distance: a tap farther off saw another surface
const NORMAL_AGREEMENT: f32 = 0.8;  // the least cosine between the tap's normal and the pixel's
const GAMMA: f32 = 1.5;             // the clipping box's half-width, in deviations

@group(0) @binding(0) var<uniform> params: TemporalParams;
@group(0) @binding(1) var<storage, read_write> frame: array<u32>;            // the tile's frame words
@group(0) @binding(2) var<storage, read> guide: array<vec4f>;                // normal, distance (0: nothing hit)
@group(0) @binding(3) var<storage, read> historyIn: array<vec4f>;            // per pixel: rgb, weight; normal, distance
@group(0) @binding(4) var<storage, read_write> historyOut: array<vec4f>;
@group(0) @binding(5) var<storage, read_write> base: array<vec4f>;           // rgb, weight, from the last move
@group(0) @binding(6) var<storage, read_write> current: array<vec4f>;        // every pixel's mean (GATHER)

// The centre ray's direction of pixel (x, y) for a camera (include/rtwave/camera.h's convention).
fn rayDirection(x: f32, y: f32, forward: vec3f, right: vec3f, up: vec3f, t: f32, aspect: f32) -> vec3f {
  let sx = 2.0 * (x + 0.5) / f32(params.width) - 1.0;
  let sy = 1.0 - 2.0 * (y + 0.5) / f32(params.height);
  return normalize(forward + right * (sx * t * aspect) + up * (sy * t));
}

// Where direction d from the previous eye lands in the previous image, in pixels (x + 0.5 at the
// centre of column x); z <= 0: behind that camera.
fn previousPixel(d: vec3f) -> vec3f {
  let z = dot(d, params.prevForward);
  let sx = dot(d, params.prevRight) / (z * params.prevTanHalfFov * params.prevAspect);
  let sy = dot(d, params.prevUp) / (z * params.prevTanHalfFov);
  return vec3f((sx + 1.0) * 0.5 * f32(params.width), (1.0 - sy) * 0.5 * f32(params.height), z);
}

// The history at point p (or, for `sky`, in direction p) with normal n, as rgb and weight.
fn reprojected(p: vec3f, n: vec3f, sky: bool) -> vec4f {
  let d = select(p - params.prevEye, p, sky);
  let at = previousPixel(d);
  if (!(at.z > 0.0)) {
    return vec4f(0.0);
  }
  let expected = length(d);
  let f = at.xy - 0.5;
  let x0 = floor(f);
  let t = f - x0;
  var sum = vec4f(0.0);
  var weight = 0.0;
  for (var k = 0; k < 4; k++) {
    let o = vec2f(f32(k & 1), f32(k >> 1));
    let q = x0 + o;
    if (q.x < 0.0 || q.y < 0.0 || q.x >= f32(params.width) || q.y >= f32(params.height)) {
      continue;
    }
    let j = 2u * (u32(q.x) + u32(q.y) * params.width);
    let seen = historyIn[j + 1u];
    var same: bool;
    if (sky) {
      same = seen.w <= 0.0;
    } else {
      same = seen.w > 0.0 && abs(seen.w - expected) <= DEPTH_TOLERANCE * expected && dot(seen.xyz, n) >= NORMAL_AGREEMENT;
    }
    if (same) {
      let w = select(1.0 - t.x, t.x, o.x > 0.0) * select(1.0 - t.y, t.y, o.y > 0.0);
      sum += w * historyIn[j];
      weight += w;
    }
  }
  if (weight < 0.01) {
    return vec4f(0.0);  // disoccluded: start afresh
  }
  let h = sum / weight;
  return vec4f(h.rgb, min(h.w, params.cap));
}

// The history clipped to the box of the current means around pixel (x, y).
fn clipped(history: vec3f, x: i32, y: i32) -> vec3f {
  var m1 = vec3f(0.0);
  var m2 = vec3f(0.0);
  var count = 0.0;
  for (var dy = -1; dy <= 1; dy++) {
    for (var dx = -1; dx <= 1; dx++) {
      let xx = x + dx;
      let yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= i32(params.width) || yy >= i32(params.height)) {
        continue;
      }
      let c = current[u32(xx) + u32(yy) * params.width].rgb;
      if (all(abs(c) <= vec3f(3.0e38))) {
        m1 += c;
        m2 += c * c;
        count += 1.0;
      }
    }
  }
  if (count == 0.0) {
    return history;
  }
  let mu = m1 / count;
  let sigma = sqrt(max(m2 / count - mu * mu, vec3f(0.0)));
  return clamp(history, mu - GAMMA * sigma, mu + GAMMA * sigma);
}

fn meanAt(local: u32) -> vec3f {
  let w = local * FRAME_WORDS + OUTPUT_WORD;
  return bitcast<vec3f>(vec3u(frame[w], frame[w + 1u], frame[w + 2u]));
}

@compute @workgroup_size(64)
fn temporalGather(@builtin(global_invocation_id) gid: vec3u) {
  let local = gid.x + gid.y * params.groupsX * 64u;
  if (local < params.pixels) {
    current[params.first + local] = vec4f(meanAt(local), 1.0);
  }
}

@compute @workgroup_size(64)
fn temporalAccumulate(@builtin(global_invocation_id) gid: vec3u) {
  let local = gid.x + gid.y * params.groupsX * 64u;
  if (local >= params.pixels) {
    return;
  }
  let i = params.first + local;
  let x = f32(i % params.width);
  let y = f32(i / params.width);
  let g = guide[i];
  var b = base[i];
  if (params.historyValid == 0u) {
    b = vec4f(0.0);
  } else if (params.moved != 0u) {
    let d = rayDirection(x, y, params.forward, params.right, params.up, params.tanHalfFov, params.aspect);
    let sky = !(g.w > 0.0);
    b = reprojected(select(params.eye + d * g.w, d, sky), g.xyz, sky);
    b = vec4f(clipped(b.rgb, i32(x), i32(y)), b.w);
  }
  base[i] = b;
  let w = local * FRAME_WORDS;
  let mean = current[i].rgb;
  let n = f32(max(params.samples, 1u));
  let total = b.w + n;
  let shown = select(mean, (b.rgb * b.w + mean * n) / total, all(abs(mean) <= vec3f(3.0e38)));
  historyOut[2u * i] = vec4f(shown, total);
  historyOut[2u * i + 1u] = g;
  let out = bitcast<vec3u>(shown);
  frame[w + OUTPUT_WORD] = out.x;
  frame[w + OUTPUT_WORD + 1u] = out.y;
  frame[w + OUTPUT_WORD + 2u] = out.z;
  // The blend's variance: the mean's, scaled by (N / total)^2 (the history's own is not known).
  let variance = bitcast<f32>(frame[w + VARIANCE_WORD]);
  if (variance >= 0.0) {
    frame[w + VARIANCE_WORD] = bitcast<u32>(variance * (n / total) * (n / total));
  }
}
