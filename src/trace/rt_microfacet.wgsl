// The microfacet functions rtwave's path tracer builds its BSDF from, for user programs too: GGX
// (Trowbridge-Reitz) with the height-correlated Smith term and visible-normal sampling, exact
// dielectric Fresnel, Charlie sheen, and the tabulated directional albedos their energy compensation
// divides by. src/materials/microfacet.cpp holds the same expressions on the CPU, and the tables
// (src/materials/albedo_tables.h) are the expectations of exactly these functions.

const RT_PI: f32 = 3.14159265358979;
const RT_MIN_GGX_ALPHA: f32 = 0.002;     // roughness 0 stays a (very) sharp lobe, not a delta
const RT_MIN_SHEEN_ALPHA: f32 = 0.0025;  // keeps the Charlie exponent 1 / alpha finite

fn rtGgxAlpha(roughness: f32) -> f32 {
  return max(roughness * roughness, RT_MIN_GGX_ALPHA);
}

fn rtGgxD(alpha: f32, cosH: f32) -> f32 {
  let a2 = alpha * alpha;
  let d = cosH * cosH * (a2 - 1.0) + 1.0;
  return a2 / (RT_PI * d * d);
}

fn rtSmithLambda(alpha: f32, cosTheta: f32) -> f32 {
  let c2 = max(cosTheta * cosTheta, 1e-8);
  return 0.5 * (sqrt(1.0 + alpha * alpha * (1.0 - c2) / c2) - 1.0);
}

// G2 / G1(v), height-correlated: the weight of a direction l sampled by visible normals from v.
fn rtGgxMaskingWeight(alpha: f32, nv: f32, nl: f32) -> f32 {
  let lv = rtSmithLambda(alpha, nv);
  return (1.0 + lv) / (1.0 + lv + rtSmithLambda(alpha, abs(nl)));
}

// A microfacet normal from the GGX distribution of normals visible from v (Heitz 2018), in the local
// frame where the normal is +z; u in [0, 1)^2.
fn rtSampleGgxVisibleNormal(alpha: f32, v: vec3f, u: vec2f) -> vec3f {
  return rtSampleGgxVisibleNormalAnisotropic(vec2f(alpha), v, u);
}

// Anisotropic GGX (KHR_materials_anisotropy) in a local frame (x tangent, y bitangent, z normal) with
// alphas (along x, along y): the same functions as above when they are equal.
fn rtGgxDAnisotropic(alpha: vec2f, h: vec3f) -> f32 {
  let s = vec3f(h.x / alpha.x, h.y / alpha.y, h.z);
  let d = dot(s, s);
  return 1.0 / (RT_PI * alpha.x * alpha.y * d * d);
}

fn rtSmithLambdaAnisotropic(alpha: vec2f, w: vec3f) -> f32 {
  let z2 = max(w.z * w.z, 1e-8);
  return 0.5 * (sqrt(1.0 + (alpha.x * alpha.x * w.x * w.x + alpha.y * alpha.y * w.y * w.y) / z2) - 1.0);
}

fn rtSampleGgxVisibleNormalAnisotropic(alpha: vec2f, v: vec3f, u: vec2f) -> vec3f {
  let vh = normalize(vec3f(alpha.x * v.x, alpha.y * v.y, v.z));
  let len2 = vh.x * vh.x + vh.y * vh.y;
  let t1 = select(vec3f(1.0, 0.0, 0.0), vec3f(-vh.y, vh.x, 0.0) / sqrt(len2), len2 > 0.0);
  let t2 = cross(vh, t1);
  let r = sqrt(u.x);
  let phi = 2.0 * RT_PI * u.y;
  let p1 = r * cos(phi);
  let s = 0.5 * (1.0 + vh.z);
  let p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * r * sin(phi);
  let nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return normalize(vec3f(alpha.x * nh.x, alpha.y * nh.y, max(1e-6, nh.z)));
}

// Unpolarized Fresnel reflectance of a smooth interface: cosI on the incident side,
// eta = n_transmitted / n_incident; 1 past the critical angle (total internal reflection).
fn rtDielectricFresnel(cosI: f32, eta: f32) -> f32 {
  let c = clamp(cosI, 0.0, 1.0);
  let sin2T = (1.0 - c * c) / (eta * eta);
  if (sin2T >= 1.0) {
    return 1.0;
  }
  let cosT = sqrt(1.0 - sin2T);
  let rs = (c - eta * cosT) / (c + eta * cosT);
  let rp = (eta * c - cosT) / (eta * c + cosT);
  return 0.5 * (rs * rs + rp * rp);
}

// Schlick's Fresnel between f0 and f90.
fn rtSchlick(f0: vec3f, f90: vec3f, cosTheta: f32) -> vec3f {
  let m = 1.0 - clamp(cosTheta, 0.0, 1.0);
  let m2 = m * m;
  return f0 + (f90 - f0) * (m2 * m2 * m);
}

fn rtSheenAlpha(roughness: f32) -> f32 {
  return max(roughness * roughness, RT_MIN_SHEEN_ALPHA);
}

// Estevez and Kulla's Charlie distribution and visibility (glTF KHR_materials_sheen).
fn rtSheenD(alpha: f32, cosH: f32) -> f32 {
  let inv = 1.0 / alpha;
  return (2.0 + inv) * pow(max(0.0, 1.0 - cosH * cosH), 0.5 * inv) / (2.0 * RT_PI);
}

fn rtSheenL(x: f32, alpha: f32) -> f32 {
  let t = (1.0 - alpha) * (1.0 - alpha);
  let a = mix(21.5473, 25.3245, t);
  let b = mix(3.82987, 3.32435, t);
  let c = mix(0.19823, 0.16801, t);
  let d = mix(-1.97760, -1.27393, t);
  let e = mix(-4.32054, -4.85967, t);
  return a / (1.0 + b * pow(x, c)) + d * x + e;
}

fn rtSheenLambda(alpha: f32, cosTheta: f32) -> f32 {
  if (cosTheta < 0.5) {
    return exp(rtSheenL(cosTheta, alpha));
  }
  return exp(2.0 * rtSheenL(0.5, alpha) - rtSheenL(1.0 - cosTheta, alpha));
}

fn rtSheenVisibility(alpha: f32, nv: f32, nl: f32) -> f32 {
  return 1.0 / ((1.0 + rtSheenLambda(alpha, nv) + rtSheenLambda(alpha, nl)) * (4.0 * nv * nl));
}

// ---- the albedo tables (albedo_tables.h: layout and nodes) ----

const RT_ALBEDO_2D: u32 = 32u;
const RT_ALBEDO_3D: u32 = 16u;
const RT_ALBEDO_GGX: u32 = 0u;
const RT_ALBEDO_GGX_SCHLICK: u32 = 1024u;
const RT_ALBEDO_SHEEN: u32 = 2048u;
const RT_ALBEDO_GLASS_ENTER: u32 = 3072u;
const RT_ALBEDO_GLASS_EXIT: u32 = 7168u;

fn rtAlbedoEntry(i: u32) -> f32 {
  return rtWordF(rtScene.albedoTableWord + i);
}

// Bilinear in (mu, roughness) over a 2D table at `table`.
fn rtAlbedo2d(table: u32, mu: f32, roughness: f32) -> f32 {
  let n = f32(RT_ALBEDO_2D - 1u);
  let p = clamp(vec2f(mu, roughness), vec2f(0.0), vec2f(1.0)) * n;
  let i = min(vec2u(p), vec2u(RT_ALBEDO_2D - 2u));
  let f = p - vec2f(i);
  let r0 = table + i.y * RT_ALBEDO_2D + i.x;
  let r1 = r0 + RT_ALBEDO_2D;
  return mix(mix(rtAlbedoEntry(r0), rtAlbedoEntry(r0 + 1u), f.x), mix(rtAlbedoEntry(r1), rtAlbedoEntry(r1 + 1u), f.x), f.y);
}

// The directional albedo of white GGX reflection (Fresnel 1) seen at n.v = mu.
fn rtGgxAlbedo(mu: f32, roughness: f32) -> f32 {
  return rtAlbedo2d(RT_ALBEDO_GGX, mu, roughness);
}

// The albedo of GGX reflection with Schlick's Fresnel (f0, f90): f0 E + (f90 - f0) E5.
fn rtGgxSchlickAlbedo(f0: vec3f, f90: vec3f, mu: f32, roughness: f32) -> vec3f {
  return f0 * rtGgxAlbedo(mu, roughness) + (f90 - f0) * rtAlbedo2d(RT_ALBEDO_GGX_SCHLICK, mu, roughness);
}

fn rtSheenAlbedo(mu: f32, roughness: f32) -> f32 {
  return rtAlbedo2d(RT_ALBEDO_SHEEN, mu, roughness);
}

// The albedo (reflected plus refracted energy) of a rough dielectric interface of relative index
// eta = n_transmitted / n_incident, for eta in [1/3, 3].
fn rtGlassAlbedo(mu: f32, roughness: f32, eta: f32) -> f32 {
  let ior = select(1.0 / eta, eta, eta >= 1.0);
  let table = select(RT_ALBEDO_GLASS_EXIT, RT_ALBEDO_GLASS_ENTER, eta >= 1.0);
  let n = f32(RT_ALBEDO_3D - 1u);
  let p = clamp(vec3f(mu, roughness, 2.0 * (ior - 1.0) / (ior + 1.0)), vec3f(0.0), vec3f(1.0)) * n;
  let i = min(vec3u(p), vec3u(RT_ALBEDO_3D - 2u));
  let f = p - vec3f(i);
  var planes: array<f32, 2>;
  for (var k = 0u; k < 2u; k++) {
    let r0 = table + ((i.z + k) * RT_ALBEDO_3D + i.y) * RT_ALBEDO_3D + i.x;
    let r1 = r0 + RT_ALBEDO_3D;
    planes[k] = mix(mix(rtAlbedoEntry(r0), rtAlbedoEntry(r0 + 1u), f.x), mix(rtAlbedoEntry(r1), rtAlbedoEntry(r1 + 1u), f.x), f.y);
  }
  return mix(planes[0], planes[1], f.z);
}
