// sponza: for the atrium or any glTF/OBJ. Base-colour textures, two-sided materials, sun + ambient,
// shadow rays, one diffuse bounce (two rounds), Reinhard tone mapping and gamma in resolve.
// rtwave: max-depth 2
// rtwave: min-depth 2
struct Payload {
  throughput: vec3f,  // what the ray's radiance is multiplied by
  kind: u32,          // 0 camera ray, 1 shadow ray, 2 bounce ray
}

// Sample values from rtSample2D (rtwave's sampler): dimensions 0-1 the pixel position, 2-3 the bounce.
fn raygen() {
  let jitter = select(vec2f(0.5), rtSample2D(0u), rtSampleIndex() > 0u);
  rtEmitPrimaryRay(rtCameraRay(jitter), Payload(vec3f(1.0), 0u));
}

// A cosine-weighted direction around n.
fn cosineSample(n: vec3f, u: vec2f) -> vec3f {
  let r = sqrt(u.x);
  let phi = 6.2831853 * u.y;
  let t = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(n.x) > 0.5);
  let b1 = normalize(cross(n, t));
  let b2 = cross(n, b1);
  return normalize(b1 * (r * cos(phi)) + b2 * (r * sin(phi)) + n * sqrt(max(0.0, 1.0 - u.x)));
}

fn closesthit(payload: Payload, hit: RtHit) {
  if (payload.kind == 1u) {
    return;  // shadow ray: the sun is blocked
  }
  let material = rtMaterial(hit.material);
  var n = hit.normal;
  if (!hit.frontFace) {
    if (!material.twoSided) {
      return;  // the back of a one-sided surface: black
    }
    n = -n;
  }
  let albedo = rtBaseColor(hit).rgb;
  rtAccumulate(payload.throughput * (material.emissive + albedo * rtAmbient() * 0.5));
  let lambert = dot(n, rtSunDirection());
  if (lambert > 0.0 && rtCanEmit()) {
    var shadow = rtRay(hit.position + n * 1e-3, rtSunDirection());
    shadow.flags = RT_FLAG_TERMINATE_ON_FIRST_HIT | RT_FLAG_SKIP_CLOSEST_HIT;
    rtEmitRay(shadow, Payload(payload.throughput * albedo * lambert * rtSunColor(), 1u));
  }
  if (payload.kind == 0u && rtCanEmit()) {
    let d = cosineSample(n, rtSample2D(2u));
    rtEmitRay(rtRay(hit.position + n * 1e-3, d), Payload(payload.throughput * albedo * 0.5, 2u));
  }
}

fn miss(payload: Payload, ray: RtRayDesc) {
  if (payload.kind == 1u) {
    rtAccumulate(payload.throughput);  // the sun is visible
  } else {
    let sky = mix(rtAmbient(), rtAmbient() * 2.0, clamp(ray.direction.y, 0.0, 1.0));
    rtAccumulate(payload.throughput * sky);
  }
}

fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f {
  let mapped = radiance / (1.0 + radiance);  // Reinhard
  return vec4f(pow(mapped, vec3f(1.0 / 2.2)), 1.0);
}
