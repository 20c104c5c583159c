// pathtracer: unidirectional path tracing with next-event estimation and multiple importance sampling
// (power heuristic) between BSDF sampling and light sampling; Russian roulette from the fourth bounce.
// Materials are glTF 2.0 metallic-roughness (include/rtwave/scene.h: Material): a Lambertian diffuse of
// albedo baseColor (1 - metallic) under a GGX specular layer with the height-correlated Smith term and
// Schlick's Fresnel. Lights: the environment (rays that miss see it), the sun, KHR_lights_punctual
// point, spot and directional lights, and emissive triangles.
// Output is linear radiance (no resolve): `.png` gets the display transform, `.pfm`/`.exr` do not.
//
// Each vertex of a path emits at most one shadow ray (one light, chosen uniformly among the kinds the
// scene has) and one continuation: two ray slots per pixel.
// rtwave: max-depth 8
// Direct light needs two rounds: the camera ray, then its shadow ray.
// rtwave: min-depth 2

struct Payload {
  throughput: vec3f,  // camera and bounce rays: the path weight; shadow rays: the light's contribution
  kind: u32,          // 0 camera or bounce ray, 1 shadow ray
  pdf: f32,           // solid-angle density of the BSDF sample that made this ray; 0 for camera rays
}

const KIND_PATH: u32 = 0u;
const KIND_SHADOW: u32 = 1u;
const PI: f32 = 3.14159265358979;
const MIN_ALPHA: f32 = 0.002;   // GGX alpha floor: roughness 0 stays a (very) sharp lobe, not a delta
const ROULETTE_FROM: u32 = 3u;  // bounce index from which paths may be ended by Russian roulette

// ---- random numbers: a hash (rtHash) of (pixel, sample, bounce, dimension): reproducible frames ----

fn pathSeed() -> u32 {
  let id = rtLaunchId();
  return rtHash(rtHash(rtHash(id.x + id.y * rtLaunchSize().x) ^ rtSampleIndex()) ^ (rtBounce() * 0x9E3779B9u));
}

fn random(seed: u32, dimension: u32) -> f32 {
  return f32(rtHash(seed ^ rtHash(dimension + 0x68E31DA4u)) >> 8u) / 16777216.0;
}

fn random2(seed: u32, dimension: u32) -> vec2f {
  return vec2f(random(seed, dimension), random(seed, dimension + 1u));
}

fn raygen() {
  let seed = pathSeed();
  rtEmitPrimaryRay(rtCameraRayLens(random2(seed, 0u), random2(seed, 10u)), Payload(vec3f(1.0), KIND_PATH, 0.0));
}

// ---- the BSDF ----

struct Surface {
  baseColor: vec3f,
  metallic: f32,
  alpha: f32,     // GGX roughness parameter
  specular: f32,
}

fn schlick(f0: vec3f, cosTheta: f32) -> vec3f {
  let m = 1.0 - clamp(cosTheta, 0.0, 1.0);
  let m2 = m * m;
  return f0 + (vec3f(1.0) - f0) * (m2 * m2 * m);
}

// The Fresnel term of the specular layer: dielectric (F0 = 0.04, weighted by `specular`) or metal.
fn fresnel(s: Surface, cosTheta: f32) -> vec3f {
  return mix(s.specular * schlick(vec3f(0.04), cosTheta), schlick(s.baseColor, cosTheta), s.metallic);
}

fn ggxD(alpha: f32, cosH: f32) -> f32 {
  let a2 = alpha * alpha;
  let d = cosH * cosH * (a2 - 1.0) + 1.0;
  return a2 / (PI * d * d);
}

fn smithLambda(alpha: f32, cosTheta: f32) -> f32 {
  let c2 = max(cosTheta * cosTheta, 1e-8);
  return 0.5 * (sqrt(1.0 + alpha * alpha * (1.0 - c2) / c2) - 1.0);
}

fn smithG1(alpha: f32, cosTheta: f32) -> f32 {
  return 1.0 / (1.0 + smithLambda(alpha, cosTheta));
}

// The diffuse lobe's weight: what the specular layer leaves, seen from the viewing direction.
fn diffuseWeight(s: Surface, nv: f32) -> vec3f {
  return s.baseColor * (1.0 - s.metallic) * (1.0 - s.specular * schlick(vec3f(0.04), nv).x);
}

// The probability of sampling the specular lobe, from the lobes' estimated weights.
fn specularProbability(s: Surface, nv: f32) -> f32 {
  let spec = rtLuminance(fresnel(s, nv));
  let diff = rtLuminance(diffuseWeight(s, nv));
  if (spec <= 0.0) {
    return 0.0;
  }
  if (diff <= 0.0) {
    return 1.0;
  }
  return clamp(spec / (spec + diff), 0.1, 0.9);
}

struct BsdfValue {
  f: vec3f,   // BSDF value (without the cosine)
  pdf: f32,   // solid-angle density of sampleBsdf picking l
}

// f(v, l) and the sampling density, in the frame where n is the shading normal.
fn evalBsdf(s: Surface, n: vec3f, v: vec3f, l: vec3f) -> BsdfValue {
  let nv = dot(n, v);
  let nl = dot(n, l);
  if (nv <= 0.0 || nl <= 0.0) {
    return BsdfValue(vec3f(0.0), 0.0);
  }
  let pSpec = specularProbability(s, nv);
  var f = diffuseWeight(s, nv) / PI;
  var pdf = (1.0 - pSpec) * nl / PI;
  if (pSpec > 0.0) {
    let h = normalize(v + l);
    let nh = max(dot(n, h), 0.0);
    let vh = max(dot(v, h), 0.0);
    let d = ggxD(s.alpha, nh);
    let g2 = 1.0 / (1.0 + smithLambda(s.alpha, nv) + smithLambda(s.alpha, nl));
    f += fresnel(s, vh) * (d * g2 / (4.0 * nv * nl));
    // Visible-normal sampling: pdf(l) = G1(v) D(h) / (4 nv).
    pdf += pSpec * smithG1(s.alpha, nv) * d / (4.0 * nv);
  }
  return BsdfValue(f, pdf);
}

// A microfacet normal from the GGX distribution of normals visible from v (Heitz 2018), in the local
// frame where the normal is +z.
fn sampleVisibleNormal(alpha: f32, v: vec3f, u: vec2f) -> vec3f {
  let vh = normalize(vec3f(alpha * v.x, alpha * v.y, v.z));
  let len2 = vh.x * vh.x + vh.y * vh.y;
  let t1 = select(vec3f(1.0, 0.0, 0.0), vec3f(-vh.y, vh.x, 0.0) / sqrt(len2), len2 > 0.0);
  let t2 = cross(vh, t1);
  let r = sqrt(u.x);
  let phi = 2.0 * PI * u.y;
  let p1 = r * cos(phi);
  let s = 0.5 * (1.0 + vh.z);
  let p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * r * sin(phi);
  let nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return normalize(vec3f(alpha * nh.x, alpha * nh.y, max(1e-6, nh.z)));
}

struct BsdfSample {
  l: vec3f,
  weight: vec3f,  // f cos / pdf
  pdf: f32,       // 0: no sample
}

fn sampleBsdf(s: Surface, n: vec3f, v: vec3f, u: vec3f) -> BsdfSample {
  let nv = dot(n, v);
  let frame = rtBasis(n);
  var l: vec3f;
  if (u.x < specularProbability(s, nv)) {
    let local = vec3f(dot(v, frame[0]), dot(v, frame[1]), nv);
    let m = sampleVisibleNormal(s.alpha, local, u.yz);
    let lLocal = reflect(-local, m);
    l = frame * lLocal;
  } else {
    let r = sqrt(u.y);
    let phi = 2.0 * PI * u.z;
    l = frame * vec3f(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u.y)));
  }
  let value = evalBsdf(s, n, v, l);
  if (value.pdf <= 0.0) {
    return BsdfSample(l, vec3f(0.0), 0.0);
  }
  return BsdfSample(l, value.f * dot(n, l) / value.pdf, value.pdf);
}

// ---- lights ----

fn lightKinds() -> u32 {
  return u32(rtHasSun()) + u32(rtHasEnvironment()) + u32(rtHasEmissiveTriangles()) + u32(rtHasPunctualLights());
}

struct LightChoice {
  sample: RtLightSample,
  mis: bool,  // BSDF samples can reach this light too (not the sun, not punctual lights): power heuristic
}

// One light sample: a kind of light chosen uniformly among those present, then a sample of it. The
// pdf includes the choice.
fn sampleLight(p: vec3f, u: vec4f) -> LightChoice {
  let kinds = lightKinds();
  if (kinds == 0u) {
    return LightChoice(rtNoLightSample(), false);
  }
  var pick = min(u32(u.x * f32(kinds)), kinds - 1u);
  var choice = LightChoice(rtNoLightSample(), true);
  if (rtHasSun()) {
    if (pick == 0u) {
      choice = LightChoice(rtSampleSun(u.yz), false);
    }
    pick -= 1u;
  }
  if (rtHasEnvironment()) {
    if (pick == 0u) {
      choice.sample = rtSampleEnvironment(u.yz);
    }
    pick -= 1u;
  }
  if (rtHasPunctualLights()) {
    if (pick == 0u) {
      choice = LightChoice(rtSamplePunctual(p, u.y), false);
    }
    pick -= 1u;
  }
  if (rtHasEmissiveTriangles() && pick == 0u) {
    choice.sample = rtSampleEmissive(p, u.yzw);
  }
  choice.sample.pdf /= f32(kinds);
  return choice;
}

fn powerHeuristic(a: f32, b: f32) -> f32 {
  let a2 = a * a;
  let b2 = b * b;
  return select(a2 / (a2 + b2), 1.0, b2 == 0.0);
}

// ---- stages ----

fn closesthit(payload: Payload, hit: RtHit) {
  if (payload.kind == KIND_SHADOW) {
    return;  // the light is blocked
  }
  let material = rtMaterial(hit.material);
  let v = -normalize(hit.rayDirection);
  // Both sides of a surface shade alike (glTF's back-face culling is a rasteriser's): each normal turns
  // to the side the ray arrives from on its own, so meshes whose vertex normals disagree with their
  // winding shade smoothly too. A shading normal seen edge-on falls back to the geometric one.
  let ng = select(-hit.geometricNormal, hit.geometricNormal, hit.frontFace);
  let shading = rtShadingNormal(hit);
  var n = select(-shading, shading, dot(shading, v) > 0.0);
  if (dot(n, v) <= 1e-4) {
    n = ng;
  }

  if ((hit.frontFace || material.twoSided) && any(material.emissive > vec3f(0.0))) {
    let emitted = rtEmission(hit.material, hit.uv);
    var w = 1.0;
    if (payload.pdf > 0.0) {
      w = powerHeuristic(payload.pdf, rtEmissivePdf(hit) / f32(lightKinds()));
    }
    rtAccumulate(payload.throughput * emitted * w);
  }
  if (!rtCanEmit()) {
    return;
  }

  let base = rtBaseColor(hit);
  let mr = rtMaterialTexture(hit.material, RT_METALLIC_ROUGHNESS_TEXTURE, hit.uv);
  let roughness = clamp(material.roughness * mr.g, 0.0, 1.0);
  let surface = Surface(base.rgb, clamp(material.metallic * mr.b, 0.0, 1.0), max(roughness * roughness, MIN_ALPHA),
                        material.specular);
  let seed = pathSeed();
  let origin = hit.smoothPosition;

  // Next-event estimation.
  let choice = sampleLight(origin, vec4f(random2(seed, 2u), random2(seed, 4u)));
  let light = choice.sample;
  // The shading normal decides whether the light is in front: near the terminator of a coarse smooth
  // mesh the facet may already face away. The shadow ray, from the smoothed position, finds out
  // whether the light is really visible (a flat surface seen from behind blocks it itself).
  if (light.pdf > 0.0 && dot(n, light.direction) > 0.0) {
    let value = evalBsdf(surface, n, v, light.direction);
    let w = select(1.0, powerHeuristic(light.pdf, value.pdf), choice.mis);
    let contribution = payload.throughput * value.f * dot(n, light.direction) * light.radiance * (w / light.pdf);
    if (any(contribution > vec3f(0.0))) {
      var shadow = rtRay(rtOffsetRayOrigin(origin, ng), light.direction);
      shadow.tMax = select(light.distance * 0.9999, RT_FAR, light.distance >= RT_FAR);
      shadow.flags = RT_FLAG_TERMINATE_ON_FIRST_HIT | RT_FLAG_SKIP_CLOSEST_HIT;
      rtEmitRay(shadow, Payload(contribution, KIND_SHADOW, 0.0));
    }
  }

  // The path goes on, unless Russian roulette ends it.
  var throughput = payload.throughput;
  if (rtBounce() >= ROULETTE_FROM) {
    let q = min(max(throughput.x, max(throughput.y, throughput.z)), 0.95);
    if (random(seed, 6u) >= q) {
      return;
    }
    throughput /= q;
  }
  let s = sampleBsdf(surface, n, v, vec3f(random(seed, 7u), random2(seed, 8u)));
  if (s.pdf <= 0.0 || dot(ng, s.l) <= 0.0) {
    return;
  }
  throughput *= s.weight;
  if (any(throughput > vec3f(0.0))) {
    rtEmitRay(rtRay(rtOffsetRayOrigin(origin, ng), s.l), Payload(throughput, KIND_PATH, s.pdf));
  }
}

fn miss(payload: Payload, ray: RtRayDesc) {
  if (payload.kind == KIND_SHADOW) {
    rtAccumulate(payload.throughput);  // the light is visible
    return;
  }
  let d = normalize(ray.direction);
  var w = 1.0;
  if (payload.pdf > 0.0 && rtHasEnvironment()) {
    w = powerHeuristic(payload.pdf, rtEnvironmentPdf(d) / f32(lightKinds()));
  }
  rtAccumulate(payload.throughput * rtEnvironmentRadiance(d) * w);
}
