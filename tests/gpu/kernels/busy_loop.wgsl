// A kernel whose run time grows with `iterations`: something for timestamp queries to measure.
struct Params {
  iterations: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> data: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3u) {
  if (gid.x >= arrayLength(&data)) {
    return;
  }
  var x = data[gid.x];
  for (var i = 0u; i < params.iterations; i++) {
    x = x * 1.0000001 + 0.5;
  }
  data[gid.x] = x;
}
