// Packs a tile of resolved pixels (RGBA floats at word outputWord of each pixel's frame record) into
// 8-bit rows for a copy into the window's surface texture. Linear radiance goes through the display
// transform first: the GPU twin of src/image/display.cpp (exposure, tone curve, sRGB encoding).
struct PresentParams {
  width: u32,
  tileFirst: u32,
  tilePixels: u32,
  rowWords: u32,     // bytesPerRow / 4 of the copy (rows are 256-byte aligned)
  swapRedBlue: u32,  // 1 for BGRA surfaces
  frameWords: u32,   // kFrameWordsPerPixel
  outputWord: u32,   // kFrameOutputWord
  tonemap: u32,      // Tonemap: 0 none, 1 reinhard, 2 aces, 3 agx
  exposureScale: f32,
  encode: u32,       // 1: linear radiance (apply the display transform); 0: display values already
}

@group(0) @binding(0) var<uniform> params: PresentParams;
@group(0) @binding(1) var<storage, read> frame: array<u32>;
@group(0) @binding(2) var<storage, read_write> rows: array<u32>;

fn aces(x: vec3f) -> vec3f {
  return (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
}

fn agx(c: vec3f) -> vec3f {
  let inset = mat3x3f(vec3f(0.842479062253094, 0.0423282422610123, 0.0423756549057051),
                      vec3f(0.0784335999999992, 0.878468636469772, 0.0784336),
                      vec3f(0.0792237451477643, 0.0791661274605434, 0.879142973793104));
  let outset = mat3x3f(vec3f(1.19687900512017, -0.0528968517574562, -0.0529716355144438),
                       vec3f(-0.0980208811401368, 1.15190312990417, -0.0980434501171241),
                       vec3f(-0.0990297440797205, -0.0989611768448433, 1.15107367264116));
  let minEv = -12.47393;
  let maxEv = 4.026069;
  let e = clamp(log2(max(inset * c, vec3f(1e-10))), vec3f(minEv), vec3f(maxEv));
  let t = (e - minEv) / (maxEv - minEv);
  let t2 = t * t;
  let t4 = t2 * t2;
  let curve = 15.5 * t4 * t2 - 40.14 * t4 * t + 31.96 * t4 - 6.868 * t2 * t + 0.4298 * t2 + 0.1191 * t - 0.00232;
  return pow(clamp(outset * curve, vec3f(0.0), vec3f(1.0)), vec3f(2.2));
}

fn srgbEncode(v: vec3f) -> vec3f {
  let c = clamp(v, vec3f(0.0), vec3f(1.0));
  return select(1.055 * pow(c, vec3f(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3f(0.0031308));
}

fn display(linear: vec3f) -> vec3f {
  var c = max(select(vec3f(0.0), linear, linear == linear), vec3f(0.0)) * params.exposureScale;
  switch (params.tonemap) {
    case 1u: { c = c / (1.0 + c); }
    case 2u: { c = aces(c); }
    case 3u: { c = agx(c); }
    default: {}
  }
  return srgbEncode(c);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = gid.x + gid.y * groups.x * 64u;
  if (i >= params.tilePixels) {
    return;
  }
  let p = params.tileFirst + i;
  let base = i * params.frameWords + params.outputWord;
  var c = bitcast<vec4f>(vec4u(frame[base], frame[base + 1u], frame[base + 2u], frame[base + 3u]));
  if (params.encode != 0u) {
    c = vec4f(display(c.rgb), 1.0);
  }
  c = clamp(c, vec4f(0.0), vec4f(1.0));
  if (params.swapRedBlue != 0u) {
    c = c.bgra;
  }
  rows[(p / params.width) * params.rowWords + p % params.width] = pack4x8unorm(vec4f(c.rgb, 1.0));
}
