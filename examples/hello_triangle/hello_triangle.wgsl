// The smallest complete rtwave program: one primary ray per pixel, flat shading, a sky colour.
struct Payload {
  unused: u32,
}

fn raygen() {
  rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u));
}

fn closesthit(payload: Payload, hit: RtHit) {
  let n = select(-hit.normal, hit.normal, hit.frontFace);  // light both sides
  let lambert = max(dot(n, rtSunDirection()), 0.0);
  rtAccumulate(rtBaseColor(hit).rgb * (0.25 + 0.75 * lambert));
}

fn miss(payload: Payload, ray: RtRayDesc) {
  rtAccumulate(vec3f(0.15, 0.2, 0.3));
}
