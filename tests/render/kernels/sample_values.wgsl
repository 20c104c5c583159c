// The sampler tests' program: raygen writes the values rtSample1D gives dimensions 0..7 of the current
// pixel and sample (8 floats per pixel and sample index, from sample 0), and emits no ray.
// rtwave: max-depth 1
struct Payload {
  unused: u32,
}

struct Params {
  samples: u32,  // sample indices the buffer has room for, per pixel
}

@group(3) @binding(0) var<uniform> params: Params;
@group(3) @binding(1) var<storage, read_write> values: array<f32>;

fn raygen() {
  let id = rtLaunchId();
  let at = ((id.x + id.y * rtLaunchSize().x) * params.samples + rtSampleIndex()) * 8u;
  for (var d = 0u; d < 8u; d++) {
    values[at + d] = rtSample1D(d);
  }
}

fn closesthit(payload: Payload, hit: RtHit) {
}

fn miss(payload: Payload, ray: RtRayDesc) {
}
