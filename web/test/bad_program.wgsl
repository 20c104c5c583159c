// A program with a type error on line 14 (a vec3f where a vec4f is asked for): the browser must
// report it at the same line and column as the native build.
// rtwave: max-depth 1
struct Payload {
  unused: u32,
}

fn raygen() {
  rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u));
}

fn closesthit(payload: Payload, hit: RtHit) {
  let shade: vec3f = rtBaseColor(hit).rgb;
  let wrong: vec4f = shade;
  rtAccumulate(wrong.rgb);
}

fn miss(payload: Payload, ray: RtRayDesc) {
  rtAccumulate(vec3f(0.1, 0.12, 0.16));
}
