// The scene's lights for user stages: the environment (uniform or an importance-sampled
// equirectangular map), the sun (a disc of directions), KHR_lights_punctual lights and emissive
// triangles, and rtSampleLight choosing among them all. Appended with rt_stages.wgsl; the data comes
// from src/trace/gpu_scene.cpp (packEnvironment, packEmissiveTriangles, packLightSelection).


// A direction towards a light, with the radiance arriving along it and the solid-angle density of
// having chosen it (0: no sample). `distance` bounds the shadow ray (RT_FAR for lights at infinity).
// `kind` says which (RT_LIGHT_*): BSDF samples can reach the environment and emissive triangles, whose
// pdfs rtLightPdfEnvironment and rtLightPdfEmissive give for multiple importance sampling, but not the
// sun or punctual lights.
struct RtLightSample {
  direction: vec3f,
  distance: f32,
  radiance: vec3f,
  pdf: f32,
  kind: u32,
}

const RT_LIGHT_NONE: u32 = 0u;
const RT_LIGHT_SUN: u32 = 1u;
const RT_LIGHT_ENVIRONMENT: u32 = 2u;
const RT_LIGHT_PUNCTUAL: u32 = 3u;
const RT_LIGHT_EMISSIVE: u32 = 4u;

fn rtNoLightSample() -> RtLightSample {
  return RtLightSample(vec3f(0.0, 1.0, 0.0), 0.0, vec3f(0.0), 0.0, RT_LIGHT_NONE);
}

// Whether BSDF samples can find this light too (weigh the two by MIS).
fn rtLightReachable(s: RtLightSample) -> bool {
  return s.kind == RT_LIGHT_ENVIRONMENT || s.kind == RT_LIGHT_EMISSIVE;
}

fn rtLuminance(c: vec3f) -> f32 {
  return dot(c, vec3f(0.2126, 0.7152, 0.0722));
}

// The largest i with cdf[i] <= u, among `count` intervals of the CDF at `word` (count + 1 words).
fn rtSearchCdf(word: u32, count: u32, u: f32) -> u32 {
  var lo = 0u;
  var hi = count;
  while (lo + 1u < hi) {
    let mid = (lo + hi) / 2u;
    if (rtWordF(word + mid) <= u) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

fn rtCdfInterval(word: u32, i: u32) -> f32 {
  return rtWordF(word + i + 1u) - rtWordF(word + i);
}

// A unit vector in one word (octahedral, 16 bits a coordinate) and back: a payload's normal for
// rtLightPdfEmissive.
fn rtPackDirection(v: vec3f) -> u32 {
  let a = v / max(abs(v.x) + abs(v.y) + abs(v.z), 1e-30);
  var e = a.xy;
  if (a.z < 0.0) {
    e = (1.0 - abs(a.yx)) * select(vec2f(-1.0), vec2f(1.0), a.xy >= vec2f(0.0));
  }
  return pack2x16snorm(e);
}

fn rtUnpackDirection(word: u32) -> vec3f {
  let e = unpack2x16snorm(word);
  var v = vec3f(e, 1.0 - abs(e.x) - abs(e.y));
  let t = max(-v.z, 0.0);
  v.x += select(t, -t, v.x >= 0.0);
  v.y += select(t, -t, v.y >= 0.0);
  return normalize(v);
}

// ---- the environment ----

fn rtHasEnvironment() -> bool {
  return rtScene.envIntensity > 0.0 && (rtScene.envWidth > 0u || rtLuminance(rtScene.envColor) > 0.0);
}

// (u, v) in [0, 1)^2 of a unit direction (include/rtwave/scene.h: EnvironmentMap).
fn rtEnvironmentUv(d: vec3f) -> vec2f {
  return vec2f(0.5 + atan2(d.z, d.x) / (2.0 * RT_PI), acos(clamp(d.y, -1.0, 1.0)) / RT_PI);
}

fn rtEnvironmentTexel(x: u32, y: u32) -> vec3f {
  return rtWordVec3(rtScene.envTexelWord + 3u * (y * rtScene.envWidth + x));
}

// Radiance arriving from direction `d` (unit) out of the environment.
fn rtEnvironmentRadiance(d: vec3f) -> vec3f {
  if (rtScene.envWidth == 0u) {
    return rtScene.envColor * rtScene.envIntensity;
  }
  let uv = rtEnvironmentUv(d);
  let x = min(u32(uv.x * f32(rtScene.envWidth)), rtScene.envWidth - 1u);
  let y = min(u32(uv.y * f32(rtScene.envHeight)), rtScene.envHeight - 1u);
  return rtEnvironmentTexel(x, y) * rtScene.envIntensity;
}

// The solid-angle density with which rtSampleEnvironment picks `d`.
fn rtEnvironmentPdf(d: vec3f) -> f32 {
  if (rtScene.envWidth == 0u) {
    return 1.0 / (4.0 * RT_PI);
  }
  let w = rtScene.envWidth;
  let h = rtScene.envHeight;
  let uv = rtEnvironmentUv(d);
  let x = min(u32(uv.x * f32(w)), w - 1u);
  let y = min(u32(uv.y * f32(h)), h - 1u);
  let sinTheta = sqrt(max(0.0, 1.0 - d.y * d.y));
  if (sinTheta <= 0.0) {
    return 0.0;
  }
  let p = rtCdfInterval(rtScene.envMarginalWord, y) * rtCdfInterval(rtScene.envConditionalWord + y * (w + 1u), x) * f32(w * h);
  return p / (2.0 * RT_PI * RT_PI * sinTheta);
}

// A direction drawn from the environment: by luminance x sin(theta) for a map, uniform over the
// sphere for a constant.
fn rtSampleEnvironment(u: vec2f) -> RtLightSample {
  if (!rtHasEnvironment()) {
    return rtNoLightSample();
  }
  if (rtScene.envWidth == 0u) {
    let z = 1.0 - 2.0 * u.x;
    let r = sqrt(max(0.0, 1.0 - z * z));
    let phi = 2.0 * RT_PI * u.y;
    let d = vec3f(r * cos(phi), z, r * sin(phi));
    return RtLightSample(d, RT_FAR, rtScene.envColor * rtScene.envIntensity, 1.0 / (4.0 * RT_PI), RT_LIGHT_ENVIRONMENT);
  }
  let w = rtScene.envWidth;
  let h = rtScene.envHeight;
  let y = rtSearchCdf(rtScene.envMarginalWord, h, u.y);
  let py = rtCdfInterval(rtScene.envMarginalWord, y);
  let row = rtScene.envConditionalWord + y * (w + 1u);
  let x = rtSearchCdf(row, w, u.x);
  let px = rtCdfInterval(row, x);
  if (py <= 0.0 || px <= 0.0) {
    return rtNoLightSample();
  }
  // Uniform within the chosen texel: reuse the remainder of u.
  let fx = clamp((u.x - rtWordF(row + x)) / px, 0.0, 0.99999);
  let fy = clamp((u.y - rtWordF(rtScene.envMarginalWord + y)) / py, 0.0, 0.99999);
  let theta = RT_PI * (f32(y) + fy) / f32(h);
  let phi = 2.0 * RT_PI * ((f32(x) + fx) / f32(w) - 0.5);
  let sinTheta = sin(theta);
  if (sinTheta <= 0.0) {
    return rtNoLightSample();
  }
  let d = vec3f(sinTheta * cos(phi), cos(theta), sinTheta * sin(phi));
  let pdf = py * px * f32(w * h) / (2.0 * RT_PI * RT_PI * sinTheta);
  return RtLightSample(d, RT_FAR, rtEnvironmentTexel(x, y) * rtScene.envIntensity, pdf, RT_LIGHT_ENVIRONMENT);
}

// ---- the sun ----

fn rtHasSun() -> bool {
  return rtScene.sunEnabled != 0u && rtLuminance(rtScene.sunColor) > 0.0;
}

// A direction within the sun's disc, uniform over its solid angle. The sun is reached only this way
// (rays that miss see the environment, not the sun), so `radiance / pdf` is its irradiance sunColor.
fn rtSampleSun(u: vec2f) -> RtLightSample {
  if (!rtHasSun()) {
    return rtNoLightSample();
  }
  let c = rtScene.sunCosHalfAngle;
  if (c >= 1.0) {
    return RtLightSample(rtScene.sunDirection, RT_FAR, rtScene.sunColor, 1.0, RT_LIGHT_SUN);
  }
  let solidAngle = 2.0 * RT_PI * (1.0 - c);
  let cosT = 1.0 - u.x * (1.0 - c);
  let sinT = sqrt(max(0.0, 1.0 - cosT * cosT));
  let phi = 2.0 * RT_PI * u.y;
  let frame = rtBasis(rtScene.sunDirection);
  let d = normalize(frame[0] * (sinT * cos(phi)) + frame[1] * (sinT * sin(phi)) + rtScene.sunDirection * cosT);
  return RtLightSample(d, RT_FAR, rtScene.sunColor / solidAngle, 1.0 / solidAngle, RT_LIGHT_SUN);
}

// An orthonormal basis (t, b, n) around unit n (Duff et al. 2017).
fn rtBasis(n: vec3f) -> mat3x3f {
  let s = select(-1.0, 1.0, n.z >= 0.0);
  let a = -1.0 / (s + n.z);
  let b = n.x * n.y * a;
  return mat3x3f(vec3f(1.0 + s * n.x * n.x * a, s * b, -s * n.x), vec3f(b, s + n.y * n.y * a, -n.y), n);
}

// ---- punctual lights (KHR_lights_punctual) ----

fn rtHasPunctualLights() -> bool {
  return rtScene.punctualCount > 0u;
}

// One of the punctual lights, chosen by power with u, seen from `p`. They are points or directions
// (delta lights): `radiance` is the irradiance arriving (intensity x falloff), `pdf` the probability
// of the choice, and no BSDF sample can reach them.
fn rtSamplePunctual(p: vec3f, u: f32) -> RtLightSample {
  if (!rtHasPunctualLights()) {
    return rtNoLightSample();
  }
  let cdf = rtScene.lightSelectWord + 5u;
  let k = rtSearchCdf(cdf, rtScene.punctualCount, u);
  let pdf = rtCdfInterval(cdf, k);
  let w = rtScene.punctualWord + k * 16u;
  let kind = rtSceneData[w];
  let direction = rtWordVec3(w + 4u);
  let intensity = rtWordVec3(w + 7u);
  if (pdf <= 0.0) {
    return rtNoLightSample();
  }
  if (kind == 2u) {  // directional: irradiance from -direction
    return RtLightSample(-direction, RT_FAR, intensity, pdf, RT_LIGHT_PUNCTUAL);
  }
  let toLight = rtWordVec3(w + 1u) - p;
  let dist2 = dot(toLight, toLight);
  if (dist2 <= 0.0) {
    return rtNoLightSample();
  }
  let dist = sqrt(dist2);
  let d = toLight / dist;
  var falloff = 1.0 / dist2;
  let range = rtWordF(w + 10u);
  if (range > 0.0) {  // glTF's recommended window: reaches zero at `range`
    let r = dist / range;
    falloff *= clamp(1.0 - r * r * r * r, 0.0, 1.0);
  }
  if (kind == 1u) {  // spot: smooth between the outer and inner cones, squared
    let cosInner = rtWordF(w + 11u);
    let cosOuter = rtWordF(w + 12u);
    let t = clamp((dot(-d, direction) - cosOuter) / max(cosInner - cosOuter, 1e-4), 0.0, 1.0);
    falloff *= t * t;
  }
  return RtLightSample(d, dist, intensity * falloff, pdf, RT_LIGHT_PUNCTUAL);
}

// ---- emissive triangles ----

fn rtHasEmissiveTriangles() -> bool {
  return rtScene.lightCount > 0u && rtScene.lightTotalPower > 0.0;
}

// A triangle of a mesh as world-space corners and its UVs.
struct RtWorldTriangle {
  p0: vec3f,
  p1: vec3f,
  p2: vec3f,
  uv0: vec2f,
  uv1: vec2f,
  uv2: vec2f,
  material: u32,
}

fn rtWorldTriangle(instance: u32, primitive: u32) -> RtWorldTriangle {
  let info = rtInstanceInfo(instance);
  let m = rtScene.meshWord + info.y * RT_MESH_WORDS;
  let hasUvs = rtMeshHas(m, RT_MESH_HAS_UVS);
  let triangleBase = rtSceneData[m + 4u];
  let i = rtTriangleVertices(m, primitive);
  let o2w = rtObjectToWorld(instance);
  var t: RtWorldTriangle;
  t.p0 = rtTransformPoint(o2w, rtWordVec3(rtScene.positionWord + 3u * i.x));
  t.p1 = rtTransformPoint(o2w, rtWordVec3(rtScene.positionWord + 3u * i.y));
  t.p2 = rtTransformPoint(o2w, rtWordVec3(rtScene.positionWord + 3u * i.z));
  if (hasUvs) {
    t.uv0 = rtVertexUv(m, i.x);
    t.uv1 = rtVertexUv(m, i.y);
    t.uv2 = rtVertexUv(m, i.z);
  }
  t.material = rtSceneData[rtScene.triangleMaterialWord + triangleBase + primitive];
  return t;
}

// The emission of material `id` at `uv`: factor x emissive texture.
fn rtEmission(id: u32, uv: vec2f) -> vec3f {
  return rtMaterial(id).emissive * rtMaterialTexture(id, RT_EMISSIVE_TEXTURE, uv).rgb;
}

// ---- choosing among emissive triangles: the light tree, or by power alone ----

const RT_LIGHT_SAMPLER_TREE: u32 = 0u;          // LightSampler::Tree
const RT_LIGHT_SAMPLER_POWER: u32 = 1u;
const RT_NO_LIGHT_TREE: u32 = 0xFFFFFFFFu;      // kNoLightTree
const RT_LIGHT_TREE_WORDS: u32 = 12u;           // kLightTreeNodeWords
const RT_LIGHT_TREE_LEAF: u32 = 0x80000000u;    // kLightTreeLeaf
const RT_LIGHT_TREE_TWO_SIDED: u32 = 0x40000000u;
const RT_LIGHT_TREE_INDEX: u32 = 0x3FFFFFFFu;
// Every node keeps at least this share of its angular importance, so that an emitter the tree's
// cones rule out (or one that moved since the tree was built) is still chosen, rarely: never a bias.
const RT_LIGHT_TREE_FLOOR: f32 = 1e-3;

fn rtUsesLightTree() -> bool {
  return rtParams.lightSampler == RT_LIGHT_SAMPLER_TREE && rtScene.lightTreeWord != RT_NO_LIGHT_TREE;
}

// cos(a - b) and sin(a - b) for angles given as (sin, cos), 0 where a < b (pbrt-v4's
// cosSubClamped and sinSubClamped).
fn rtCosSubClamped(sinA: f32, cosA: f32, sinB: f32, cosB: f32) -> f32 {
  return select(cosA * cosB + sinA * sinB, 1.0, cosA > cosB);
}

fn rtSinSubClamped(sinA: f32, cosA: f32, sinB: f32, cosB: f32) -> f32 {
  return select(sinA * cosB - cosA * sinB, 0.0, cosA > cosB);
}

// How much the emitters under a light-tree node can send to `p` with normal `n` (zero: no cosine at
// the receiver): pbrt-v4's LightBounds::Importance for diffuse emitters, with a floor.
fn rtLightNodeImportance(node: u32, p: vec3f, n: vec3f) -> f32 {
  let w = rtScene.lightTreeWord + RT_LIGHT_TREE_WORDS * node;
  let lo = rtWordVec3(w);
  let phi = rtWordF(w + 3u);
  let hi = rtWordVec3(w + 4u);
  let cosO = rtWordF(w + 7u);
  let axis = rtWordVec3(w + 8u);
  let twoSided = (rtSceneData[w + 11u] & RT_LIGHT_TREE_TWO_SIDED) != 0u;
  let toP = p - 0.5 * (lo + hi);
  let dist2 = dot(toP, toP);
  let radius2 = 0.25 * dot(hi - lo, hi - lo);
  let wi = toP * inverseSqrt(max(dist2, 1e-30));
  var cosW = dot(axis, wi);
  if (twoSided) {
    cosW = abs(cosW);
  }
  let sinW = sqrt(max(0.0, 1.0 - cosW * cosW));
  // The half-angle the node's bounding sphere subtends at p (everything, from inside it).
  let cosB = select(-1.0, sqrt(max(0.0, 1.0 - radius2 / dist2)), dist2 > radius2);
  let sinB = sqrt(max(0.0, 1.0 - cosB * cosB));
  let sinO = sqrt(max(0.0, 1.0 - cosO * cosO));
  let cosX = rtCosSubClamped(sinW, cosW, sinO, cosO);
  let sinX = rtSinSubClamped(sinW, cosW, sinO, cosO);
  var angular = max(rtCosSubClamped(sinX, cosX, sinB, cosB), 0.0);
  if (any(n != vec3f(0.0))) {
    let cosI = abs(dot(wi, n));
    angular *= max(rtCosSubClamped(sqrt(max(0.0, 1.0 - cosI * cosI)), cosI, sinB, cosB), 0.0);
  }
  return phi * max(angular, RT_LIGHT_TREE_FLOOR) / max(dist2, max(radius2, 1e-30));
}

// The emissive triangle (its index among them) and the probability of choosing it from `p` with
// normal `n`: down the tree by the children's importance, drawn with `u` (sampling), or along
// `trail` (the density of a given triangle).
struct RtEmissivePick {
  light: u32,
  probability: f32,
}

fn rtLightTreeWalk(p: vec3f, n: vec3f, uIn: f32, trailIn: u32, sampling: bool) -> RtEmissivePick {
  var node = 0u;
  var probability = 1.0;
  var u = uIn;
  var trail = trailIn;
  for (var depth = 0u; depth <= 32u; depth++) {
    let link = rtSceneData[rtScene.lightTreeWord + RT_LIGHT_TREE_WORDS * node + 11u];
    if ((link & RT_LIGHT_TREE_LEAF) != 0u) {
      return RtEmissivePick(link & RT_LIGHT_TREE_INDEX, probability);
    }
    // One call in a loop: the importance's code is inlined once (shorter compiles on lavapipe).
    var importance: array<f32, 2>;
    for (var k = 0u; k < 2u; k++) {
      importance[k] = rtLightNodeImportance(select(node + 1u, link & RT_LIGHT_TREE_INDEX, k == 1u), p, n);
    }
    let sum = importance[0] + importance[1];
    let first = select(0.5, importance[0] / sum, sum > 0.0 && sum < RT_FAR);
    var second: bool;
    if (sampling) {
      second = u >= first;
      u = min(select(u / first, (u - first) / (1.0 - first), second), 0.99999994);
    } else {
      second = (trail & 1u) != 0u;
      trail = trail >> 1u;
    }
    probability *= select(first, 1.0 - first, second);
    node = select(node + 1u, link & RT_LIGHT_TREE_INDEX, second);
  }
  return RtEmissivePick(0u, 0.0);
}

// The index among the emissive triangles of (instance, primitive), RT_NO_HIT for none (a binary
// search: they are stored in that order).
fn rtEmissiveIndex(instance: u32, primitive: u32) -> u32 {
  var lo = 0u;
  var hi = rtScene.lightCount;
  while (lo < hi) {
    let mid = (lo + hi) / 2u;
    let i = rtSceneData[rtScene.lightWord + 2u * mid];
    let t = rtSceneData[rtScene.lightWord + 2u * mid + 1u];
    if (i == instance && t == primitive) {
      return mid;
    }
    if (i < instance || (i == instance && t < primitive)) {
      lo = mid + 1u;
    } else {
      hi = mid;
    }
  }
  return RT_NO_HIT;
}

// The probability that rtSampleEmissive, from `p` with normal `n`, chooses emissive triangle `light`.
fn rtEmissiveProbability(light: u32, p: vec3f, n: vec3f) -> f32 {
  if (rtUsesLightTree()) {
    return rtLightTreeWalk(p, n, 0.0, rtSceneData[rtScene.lightTrailWord + light], false).probability;
  }
  return rtCdfInterval(rtScene.lightCdfWord, light);
}

// A point on an emissive triangle seen from `p` with normal `n` (zero: no cosine at the receiver):
// the triangle chosen with `pick` (by the light tree, or by power with `--light-sampler power`), the
// point uniformly by area with `u`.
fn rtSampleEmissive(p: vec3f, n: vec3f, pick: f32, u: vec2f) -> RtLightSample {
  if (!rtHasEmissiveTriangles()) {
    return rtNoLightSample();
  }
  var chosen: RtEmissivePick;
  if (rtUsesLightTree()) {
    chosen = rtLightTreeWalk(p, n, pick, 0u, true);
  } else {
    chosen.light = rtSearchCdf(rtScene.lightCdfWord, rtScene.lightCount, pick);
    chosen.probability = rtCdfInterval(rtScene.lightCdfWord, chosen.light);
  }
  let instance = rtSceneData[rtScene.lightWord + 2u * chosen.light];
  let primitive = rtSceneData[rtScene.lightWord + 2u * chosen.light + 1u];
  let tri = rtWorldTriangle(instance, primitive);
  let su = sqrt(u.x);
  let b1 = 1.0 - su;
  let b2 = u.y * su;
  let b0 = 1.0 - b1 - b2;
  let q = b0 * tri.p0 + b1 * tri.p1 + b2 * tri.p2;
  let cr = cross(tri.p1 - tri.p0, tri.p2 - tri.p0);
  let area = 0.5 * length(cr);
  let toLight = q - p;
  let dist2 = dot(toLight, toLight);
  if (area <= 0.0 || dist2 <= 0.0 || chosen.probability <= 0.0) {
    return rtNoLightSample();
  }
  let dist = sqrt(dist2);
  let d = toLight / dist;
  let nl = cr / (2.0 * area);
  let cosLight = dot(nl, -d);  // > 0: p sees the front
  if (cosLight == 0.0 || (cosLight < 0.0 && !rtMaterial(tri.material).twoSided)) {
    return rtNoLightSample();
  }
  let pdf = chosen.probability / area * dist2 / abs(cosLight);
  let uv = b0 * tri.uv0 + b1 * tri.uv1 + b2 * tri.uv2;
  return RtLightSample(d, dist, rtEmission(tri.material, uv), pdf, RT_LIGHT_EMISSIVE);
}

// The solid-angle density with which rtSampleEmissive, from the hit ray's origin with normal `n` (as
// given to it there), picks the point `hit` found on an emissive triangle.
fn rtEmissivePdf(hit: RtHit, n: vec3f) -> f32 {
  if (!rtHasEmissiveTriangles()) {
    return 0.0;
  }
  let light = rtEmissiveIndex(hit.instance, hit.primitive);
  if (light == RT_NO_HIT) {
    return 0.0;
  }
  let tri = rtWorldTriangle(hit.instance, hit.primitive);
  let area = 0.5 * length(cross(tri.p1 - tri.p0, tri.p2 - tri.p0));
  let d = hit.rayDirection;
  let dist2 = hit.t * hit.t * dot(d, d);
  let cosLight = abs(dot(hit.geometricNormal, normalize(d)));
  if (area <= 0.0 || cosLight <= 0.0) {
    return 0.0;
  }
  return rtEmissiveProbability(light, hit.rayOrigin, n) / area * dist2 / cosLight;
}

// ---- every light ----

// The probability that rtSampleLight chooses a kind (RT_LIGHT_*) of light.
fn rtLightKindProbability(kind: u32) -> f32 {
  return rtCdfInterval(rtScene.lightSelectWord, kind - 1u);
}

// One light sample from `p` with normal `n` (zero: none; only the light tree uses it): the kind of
// light chosen with u.x, by half its estimated power and half equally among the kinds there are
// (gpu_scene.cpp: packLightSelection), the rest of u.x choosing within the kind, u.yz the point or
// direction. The pdf includes every choice.
fn rtSampleLight(p: vec3f, n: vec3f, u: vec3f) -> RtLightSample {
  let slot = rtSearchCdf(rtScene.lightSelectWord, 4u, u.x);
  let chance = rtCdfInterval(rtScene.lightSelectWord, slot);
  if (chance <= 0.0) {
    return rtNoLightSample();
  }
  let pick = clamp((u.x - rtWordF(rtScene.lightSelectWord + slot)) / chance, 0.0, 0.99999994);
  var s: RtLightSample;
  switch (slot + 1u) {
    case RT_LIGHT_SUN: {
      s = rtSampleSun(u.yz);
    }
    case RT_LIGHT_ENVIRONMENT: {
      s = rtSampleEnvironment(u.yz);
    }
    case RT_LIGHT_PUNCTUAL: {
      s = rtSamplePunctual(p, pick);
    }
    default: {
      s = rtSampleEmissive(p, n, pick, u.yz);
    }
  }
  s.pdf *= chance;
  return s;
}

// rtSampleLight's density for a direction `d` that reaches the environment.
fn rtLightPdfEnvironment(d: vec3f) -> f32 {
  if (!rtHasEnvironment()) {
    return 0.0;
  }
  return rtLightKindProbability(RT_LIGHT_ENVIRONMENT) * rtEnvironmentPdf(d);
}

// rtSampleLight's density, from the hit ray's origin with normal `n`, for the point `hit` on an
// emissive triangle.
fn rtLightPdfEmissive(hit: RtHit, n: vec3f) -> f32 {
  return rtLightKindProbability(RT_LIGHT_EMISSIVE) * rtEmissivePdf(hit, n);
}
