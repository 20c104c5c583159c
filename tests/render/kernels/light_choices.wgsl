// The light-selection tests' program. Pixel (x, y) stands for sample x seen from receiver y (a point
// and a normal in params.receivers):
//   - choices[y][x]: the emissive triangle the light tree (or the power CDF) chose with rtSample1D(0);
//   - probabilities[y][x] for x < lights: the probability rtEmissiveProbability gives triangle x;
//   - densities[y][x]: rtSampleLight's pdf for a sample of rtSample1D(1), rtSample2D(2), and the pdf
//     rtLightPdfEmissive gives the point the sample's ray then hits (two floats; 0s: no sample, or not
//     of an emissive triangle; -1s: the ray met another triangle first).
// rtwave: max-depth 2
struct Payload {
  pdf: f32,
  index: u32,
  distance: f32,
}

struct Params {
  lights: u32,
  width: u32,
  receiverCount: u32,
  unused: u32,
  receivers: array<vec4f, 16>,  // per receiver: position, then normal
}

// One buffer (a program has few storage bindings): the choices (u32), then the probabilities, then
// the densities (f32 bits).
@group(3) @binding(0) var<uniform> params: Params;
@group(3) @binding(1) var<storage, read_write> results: array<u32>;

fn receiverPoint(y: u32) -> vec3f {
  return params.receivers[2u * y].xyz;
}

fn receiverNormal(y: u32) -> vec3f {
  return params.receivers[2u * y + 1u].xyz;
}

fn probabilityWord(y: u32, light: u32) -> u32 {
  return params.width * params.receiverCount + y * params.lights + light;
}

fn densityWord(at: u32) -> u32 {
  return params.width * params.receiverCount + params.lights * params.receiverCount + 2u * at;
}

fn raygen() {
  let id = rtLaunchId();
  let at = id.y * params.width + id.x;
  let p = receiverPoint(id.y);
  let n = receiverNormal(id.y);
  if (rtUsesLightTree()) {
    results[at] = rtLightTreeWalk(p, n, rtSample1D(0u), 0u, true).light;
  } else {
    results[at] = rtSearchCdf(rtScene.lightCdfWord, rtScene.lightCount, rtSample1D(0u));
  }
  if (id.x < params.lights) {
    results[probabilityWord(id.y, id.x)] = bitcast<u32>(rtEmissiveProbability(id.x, p, n));
  }
  results[densityWord(at)] = 0u;
  results[densityWord(at) + 1u] = 0u;
  let s = rtSampleLight(p, n, vec3f(rtSample1D(1u), rtSample2D(2u)));
  if (s.kind == RT_LIGHT_EMISSIVE && s.pdf > 0.0) {
    rtEmitPrimaryRay(rtRay(p, s.direction), Payload(s.pdf, at, s.distance));
  }
}

fn closesthit(payload: Payload, hit: RtHit) {
  if (abs(hit.t - payload.distance) > 1e-4 * payload.distance) {
    results[densityWord(payload.index)] = bitcast<u32>(-1.0);
    results[densityWord(payload.index) + 1u] = bitcast<u32>(-1.0);
    return;
  }
  results[densityWord(payload.index)] = bitcast<u32>(payload.pdf);
  results[densityWord(payload.index) + 1u] = bitcast<u32>(rtLightPdfEmissive(hit, receiverNormal(payload.index / params.width)));
}

fn miss(payload: Payload, ray: RtRayDesc) {
}
