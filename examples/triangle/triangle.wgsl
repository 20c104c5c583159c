// triangle: flat shading, one primary ray per pixel through its centre (no jitter: --spp adds the same
// sample again), one round.
// Every value is a deterministic function of the pixel, so the image is bit-identical run to run.
// rtwave: max-depth 1
struct Payload {
  unused: u32,
}

fn raygen() {
  rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u));
}

fn closesthit(payload: Payload, hit: RtHit) {
  rtAccumulate(rtBaseColor(hit).rgb);
}

fn miss(payload: Payload, ray: RtRayDesc) {
  rtAccumulate(vec3f(0.1, 0.12, 0.16));
}
