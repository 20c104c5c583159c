// A small multi-bounce program for comparing the execution modes: Lambertian bounces under the
// environment, one continuation per hit, no shadow rays. Cheap to compile (the built-in path tracer's
// full BSDF takes lavapipe a minute as a megakernel), and every round emits rays.
// rtwave: max-depth 4

struct Payload {
  throughput: vec3f,
}

fn raygen() {
  let id = rtLaunchId();
  let seed = rtHash(rtHash(id.x + id.y * rtLaunchSize().x) ^ rtSampleIndex());
  let jitter = vec2f(f32(rtHash(seed) >> 8u), f32(rtHash(seed ^ 0x51u) >> 8u)) / 16777216.0;
  rtEmitPrimaryRay(rtCameraRay(jitter), Payload(vec3f(1.0)));
}

fn closesthit(payload: Payload, hit: RtHit) {
  if (!rtCanEmit()) {
    return;
  }
  let v = -normalize(hit.rayDirection);
  let ng = select(-hit.geometricNormal, hit.geometricNormal, hit.frontFace);
  var n = rtShadingNormal(hit);
  n = select(-n, n, dot(n, v) > 0.0);
  let seed = rtHash(rtHash(rtLaunchId().x * 7919u + rtLaunchId().y) ^ rtHash(rtSampleIndex() * 31u + rtBounce()));
  let u = vec2f(f32(rtHash(seed) >> 8u), f32(rtHash(seed ^ 0xA5u) >> 8u)) / 16777216.0;
  let r = sqrt(u.x);
  let phi = 6.2831853 * u.y;
  let l = rtBasis(n) * vec3f(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u.x)));
  if (dot(ng, l) > 0.0) {
    rtEmitRay(rtRay(rtOffsetRayOrigin(hit.smoothPosition, ng), l), Payload(payload.throughput * rtBaseColor(hit).rgb));
  }
}

fn miss(payload: Payload, ray: RtRayDesc) {
  rtAccumulate(payload.throughput * rtEnvironmentRadiance(normalize(ray.direction)));
}
