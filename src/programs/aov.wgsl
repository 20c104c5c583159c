// The first-hit AOVs of `rtwave render --aov`: exact floats written per pixel, not accumulated.
//   depth      hit distance t along the normalized camera ray; miss: +infinity
//   normal     world-space shading normal (x, y, z); miss: (0, 0, 0)
//   instance   instance index; miss: -1
//   primitive  triangle index in its mesh; miss: -1
// rtwave: max-depth 1
struct Payload {
  unused: u32,
}

struct AovParams {
  kind: u32,  // 0 depth, 1 normal, 2 instance, 3 primitive
}

@group(3) @binding(0) var<uniform> aovParams: AovParams;
// Float bits, RGBA per pixel of the current tile (bound per tile: the image may exceed one binding).
@group(3) @binding(1) var<storage, read_write> aovOut: array<vec4u>;

fn aovPixel() -> u32 {
  return rtTilePixelIndex();
}

fn raygen() {
  rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u));
}

fn closesthit(payload: Payload, hit: RtHit) {
  var v = vec4f(0.0, 0.0, 0.0, 1.0);
  switch aovParams.kind {
    case 0u: { v = vec4f(hit.t, hit.t, hit.t, 1.0); }
    case 1u: { v = vec4f(hit.normal, 1.0); }
    case 2u: { v = vec4f(vec3f(f32(hit.instance)), 1.0); }
    default: { v = vec4f(vec3f(f32(hit.primitive)), 1.0); }
  }
  aovOut[aovPixel()] = bitcast<vec4u>(v);
}

fn miss(payload: Payload, ray: RtRayDesc) {
  let infinity = 0x7F800000u;
  var bits = bitcast<vec4u>(vec4f(-1.0, -1.0, -1.0, 0.0));
  if (aovParams.kind == 0u) {
    bits = vec4u(infinity, infinity, infinity, 0u);
  } else if (aovParams.kind == 1u) {
    bits = vec4u(0u);
  }
  aovOut[aovPixel()] = bits;
}
