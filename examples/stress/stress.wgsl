// stress: the many-instance benchmark. Primary rays, one shadow ray towards the sun per hit,
// sun + ambient lighting, cubes coloured by their custom index. Two rounds (primary, shadow).
// rtwave: max-depth 2
// rtwave: min-depth 2
struct Payload {
  radiance: vec3f,  // what a shadow ray adds if it reaches the sun
  shadow: u32,      // 1 for shadow rays
}

fn raygen() {
  // Jittered per sample so that accumulated frames anti-alias.
  let id = rtLaunchId();
  let h = (id.x * 1973u + id.y * 9277u + rtSampleIndex() * 26699u) | 1u;
  let jitter = select(vec2f(0.5), vec2f(f32(h % 1024u), f32((h / 1024u) % 1024u)) / 1024.0, rtSampleIndex() > 0u);
  rtEmitPrimaryRay(rtCameraRay(jitter), Payload(vec3f(0.0), 0u));
}

fn palette(i: u32) -> vec3f {
  var x = i * 0x9E3779B1u;
  x ^= x >> 16u;
  x *= 0x85EBCA77u;
  x ^= x >> 13u;
  let h = f32(x >> 8u) / 16777216.0;
  // In [0, 0.9]: an albedo above 1 would add energy, one below 0 gives negative radiance (whose pow
  // in resolve is NaN).
  return 0.45 + 0.45 * cos(6.2831853 * (h + vec3f(0.0, 0.33, 0.67)));
}

fn closesthit(payload: Payload, hit: RtHit) {
  if (payload.shadow == 1u) {
    return;  // the sun is blocked
  }
  let albedo = palette(hit.customIndex) * rtBaseColor(hit).rgb;
  let n = hit.normal;
  rtAccumulate(albedo * rtAmbient());
  let lambert = max(dot(n, rtSunDirection()), 0.0);
  if (lambert > 0.0) {
    var shadow = rtRay(hit.position + n * 1e-3, rtSunDirection());
    shadow.flags = RT_FLAG_TERMINATE_ON_FIRST_HIT | RT_FLAG_SKIP_CLOSEST_HIT;
    rtEmitRay(shadow, Payload(albedo * lambert * rtSunColor(), 1u));
  }
}

fn miss(payload: Payload, ray: RtRayDesc) {
  if (payload.shadow == 1u) {
    rtAccumulate(payload.radiance);
  } else {
    rtAccumulate(rtAmbient());
  }
}

fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f {
  return vec4f(pow(radiance / (1.0 + radiance), vec3f(1.0 / 2.2)), 1.0);
}
