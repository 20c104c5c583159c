// Between the renderer's frame tiles and the denoiser's whole-image buffers (Denoiser::record): GATHER
// copies a tile's resolved output (RT_FRAME_OUTPUT_WORD of each pixel's RT_FRAME_WORDS) into the
// image, with the luminance variance as its alpha, SCATTER writes the denoised image back in its
// place, for presenting and reading as usual.

struct TileParams {
  first: u32,   // the tile's first pixel in the image
  pixels: u32,
  groupsX: u32, // threads run as a 2D grid of 64-thread groups (over 65535 groups in one dimension)
  pad: u32,
}

const FRAME_WORDS: u32 = 16u;   // RT_FRAME_WORDS
const OUTPUT_WORD: u32 = 9u;    // RT_FRAME_OUTPUT_WORD
const VARIANCE_WORD: u32 = 15u; // RT_FRAME_MOMENT_WORD + 2

@group(0) @binding(0) var<uniform> tile: TileParams;
@group(0) @binding(1) var<storage, read_write> frame: array<u32>;
@group(0) @binding(2) var<storage, read_write> image: array<vec4f>;

fn tilePixel(gid: vec3u) -> u32 {
  return gid.x + gid.y * tile.groupsX * 64u;
}

@compute @workgroup_size(64)
fn denoiseGather(@builtin(global_invocation_id) gid: vec3u) {
  let i = tilePixel(gid);
  if (i >= tile.pixels) {
    return;
  }
  let w = i * FRAME_WORDS + OUTPUT_WORD;
  image[tile.first + i] = bitcast<vec4f>(vec4u(frame[w], frame[w + 1u], frame[w + 2u], frame[i * FRAME_WORDS + VARIANCE_WORD]));
}

@compute @workgroup_size(64)
fn denoiseScatter(@builtin(global_invocation_id) gid: vec3u) {
  let i = tilePixel(gid);
  if (i >= tile.pixels) {
    return;
  }
  let w = i * FRAME_WORDS + OUTPUT_WORD;
  let v = bitcast<vec4u>(image[tile.first + i]);
  frame[w] = v.x;
  frame[w + 1u] = v.y;
  frame[w + 2u] = v.z;
  frame[w + 3u] = v.w;
}
