// Packs a tile of resolved pixels (RGBA floats at word 6 of each pixel's frame record) into 8-bit
// rows for a copy into the window's surface texture.
struct PresentParams {
  width: u32,
  tileFirst: u32,
  tilePixels: u32,
  rowWords: u32,     // bytesPerRow / 4 of the copy (rows are 256-byte aligned)
  swapRedBlue: u32,  // 1 for BGRA surfaces
}

@group(0) @binding(0) var<uniform> params: PresentParams;
@group(0) @binding(1) var<storage, read> frame: array<u32>;
@group(0) @binding(2) var<storage, read_write> rows: array<u32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = gid.x + gid.y * groups.x * 64u;
  if (i >= params.tilePixels) {
    return;
  }
  let p = params.tileFirst + i;
  let base = i * 10u + 6u;
  var c = clamp(bitcast<vec4f>(vec4u(frame[base], frame[base + 1u], frame[base + 2u], frame[base + 3u])), vec4f(0.0), vec4f(1.0));
  if (params.swapRedBlue != 0u) {
    c = c.bgra;
  }
  rows[(p / params.width) * params.rowWords + p % params.width] = pack4x8unorm(vec4f(c.rgb, 1.0));
}
