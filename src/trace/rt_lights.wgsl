// The scene's lights for user stages: the environment (uniform or an importance-sampled
// equirectangular map), the sun (a disc of directions) and emissive triangles sampled by power.
// Appended with rt_stages.wgsl; the data comes from src/trace/gpu_scene.cpp (packEnvironment,
// packEmissiveTriangles).


// A direction towards a light, with the radiance arriving along it and the solid-angle density of
// having chosen it (0: no sample). `distance` bounds the shadow ray (RT_FAR for lights at infinity).
struct RtLightSample {
  direction: vec3f,
  distance: f32,
  radiance: vec3f,
  pdf: f32,
}

fn rtNoLightSample() -> RtLightSample {
  return RtLightSample(vec3f(0.0, 1.0, 0.0), 0.0, vec3f(0.0), 0.0);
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
    return RtLightSample(d, RT_FAR, rtScene.envColor * rtScene.envIntensity, 1.0 / (4.0 * RT_PI));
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
  return RtLightSample(d, RT_FAR, rtEnvironmentTexel(x, y) * rtScene.envIntensity, pdf);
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
    return RtLightSample(rtScene.sunDirection, RT_FAR, rtScene.sunColor, 1.0);
  }
  let solidAngle = 2.0 * RT_PI * (1.0 - c);
  let cosT = 1.0 - u.x * (1.0 - c);
  let sinT = sqrt(max(0.0, 1.0 - cosT * cosT));
  let phi = 2.0 * RT_PI * u.y;
  let frame = rtBasis(rtScene.sunDirection);
  let d = normalize(frame[0] * (sinT * cos(phi)) + frame[1] * (sinT * sin(phi)) + rtScene.sunDirection * cosT);
  return RtLightSample(d, RT_FAR, rtScene.sunColor / solidAngle, 1.0 / solidAngle);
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

// One of the punctual lights, chosen uniformly by u, seen from `p`. They are points or directions
// (delta lights): `radiance` is the irradiance arriving (intensity x falloff), `pdf` the probability
// of the choice, and no BSDF sample can reach them.
fn rtSamplePunctual(p: vec3f, u: f32) -> RtLightSample {
  if (!rtHasPunctualLights()) {
    return rtNoLightSample();
  }
  let n = rtScene.punctualCount;
  let w = rtScene.punctualWord + min(u32(u * f32(n)), n - 1u) * 16u;
  let kind = rtSceneData[w];
  let direction = rtWordVec3(w + 4u);
  let intensity = rtWordVec3(w + 7u);
  let pdf = 1.0 / f32(n);
  if (kind == 2u) {  // directional: irradiance from -direction
    return RtLightSample(-direction, RT_FAR, intensity, pdf);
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
  return RtLightSample(d, dist, intensity * falloff, pdf);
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
  let hasUvs = rtSceneData[m + 3u] != 0u;
  let triangleBase = rtSceneData[m + 4u];
  let i = rtTriangleVertices(m, primitive);
  let o2w = rtObjectToWorld(instance);
  var t: RtWorldTriangle;
  t.p0 = rtTransformPoint(o2w, rtWordVec3(rtScene.positionWord + 3u * i.x));
  t.p1 = rtTransformPoint(o2w, rtWordVec3(rtScene.positionWord + 3u * i.y));
  t.p2 = rtTransformPoint(o2w, rtWordVec3(rtScene.positionWord + 3u * i.z));
  if (hasUvs) {
    t.uv0 = rtVertexUv(i.x);
    t.uv1 = rtVertexUv(i.y);
    t.uv2 = rtVertexUv(i.z);
  }
  t.material = rtSceneData[rtScene.triangleMaterialWord + triangleBase + primitive];
  return t;
}

// The emission of material `id` at `uv`: factor x emissive texture.
fn rtEmission(id: u32, uv: vec2f) -> vec3f {
  return rtMaterial(id).emissive * rtMaterialTexture(id, RT_EMISSIVE_TEXTURE, uv).rgb;
}

// The probability that rtSampleEmissive picks this triangle (its power over the total), from the same
// quantities the CPU used: luminance of the emission factor x area x pi x sides.
fn rtEmissiveSelectProbability(material: RtMaterial, area: f32) -> f32 {
  let sides = select(1.0, 2.0, material.twoSided);
  return rtLuminance(material.emissive) * area * RT_PI * sides / rtScene.lightTotalPower;
}

// A point on an emissive triangle seen from `p`, chosen by power, then uniformly by area.
fn rtSampleEmissive(p: vec3f, u: vec3f) -> RtLightSample {
  if (!rtHasEmissiveTriangles()) {
    return rtNoLightSample();
  }
  let k = rtSearchCdf(rtScene.lightCdfWord, rtScene.lightCount, u.x);
  let instance = rtSceneData[rtScene.lightWord + 2u * k];
  let primitive = rtSceneData[rtScene.lightWord + 2u * k + 1u];
  let tri = rtWorldTriangle(instance, primitive);
  let su = sqrt(u.y);
  let b1 = 1.0 - su;
  let b2 = u.z * su;
  let b0 = 1.0 - b1 - b2;
  let q = b0 * tri.p0 + b1 * tri.p1 + b2 * tri.p2;
  let cr = cross(tri.p1 - tri.p0, tri.p2 - tri.p0);
  let area = 0.5 * length(cr);
  let toLight = q - p;
  let dist2 = dot(toLight, toLight);
  if (area <= 0.0 || dist2 <= 0.0) {
    return rtNoLightSample();
  }
  let dist = sqrt(dist2);
  let d = toLight / dist;
  let nl = cr / (2.0 * area);
  let cosLight = dot(nl, -d);  // > 0: p sees the front
  let material = rtMaterial(tri.material);
  if (cosLight == 0.0 || (cosLight < 0.0 && !material.twoSided)) {
    return rtNoLightSample();
  }
  let pdf = rtEmissiveSelectProbability(material, area) / area * dist2 / abs(cosLight);
  let uv = b0 * tri.uv0 + b1 * tri.uv1 + b2 * tri.uv2;
  return RtLightSample(d, dist, rtEmission(tri.material, uv), pdf);
}

// The solid-angle density with which rtSampleEmissive, from the hit ray's origin, picks the point
// `hit` found on an emissive triangle.
fn rtEmissivePdf(hit: RtHit) -> f32 {
  if (!rtHasEmissiveTriangles()) {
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
  return rtEmissiveSelectProbability(rtMaterial(tri.material), area) / area * dist2 / cosLight;
}
