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

// ---- thin-film interference (KHR_materials_iridescence; Belcour and Barla 2017) ----

// The spectral sensitivity of the film's phase term, for optical path difference `opd` (nm) with
// phase shifts `shift`: the Fourier transform of the CIE XYZ matching functions (Gaussian fits) at
// the phase frequency, in linear sRGB.
fn rtFilmSensitivity(opd: f32, shift: vec3f) -> vec3f {
  let phase = 2.0 * RT_PI * opd * 1e-9;
  let amplitude = vec3f(5.4856e-13, 4.4201e-13, 5.2481e-13);
  let centre = vec3f(1.6810e+06, 1.7953e+06, 2.2084e+06);
  let spread = vec3f(4.3278e+09, 9.3046e+09, 6.6121e+09);
  var xyz = amplitude * sqrt(2.0 * RT_PI * spread) * cos(centre * phase + shift) * exp(-phase * phase * spread);
  xyz.x += 9.7470e-14 * sqrt(2.0 * RT_PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift.x) * exp(-4.5282e+09 * phase * phase);
  xyz /= 1.0685e-7;
  return mat3x3f(vec3f(3.2404542, -0.9692660, 0.0556434), vec3f(-1.5371385, 1.8760108, -0.2040259),
                 vec3f(-0.4985314, 0.0415560, 1.0572252)) * xyz;
}

fn rtIorToF0(transmitted: vec3f, incident: f32) -> vec3f {
  let r = (transmitted - incident) / (transmitted + incident);
  return r * r;
}

// The Fresnel reflectance of a base of normal-incidence reflectance `baseF0` under a film of index
// `filmIor` and `thickness` nm, seen from a medium of index `outsideIor` at cosine `cosTheta`: the
// Airy sum of the film's reflections, its spectral integration done analytically (Belcour and Barla's
// Gaussian fit of the CIE observer), two orders of the series.
fn rtIridescentFresnel(outsideIor: f32, filmIor: f32, cosTheta: f32, thickness: f32, baseF0: vec3f) -> vec3f {
  // A vanishing film leaves the base as it is.
  let n2 = mix(outsideIor, filmIor, smoothstep(0.0, 0.03, thickness));
  let sin2 = (outsideIor / n2) * (outsideIor / n2) * (1.0 - cosTheta * cosTheta);
  if (sin2 >= 1.0) {
    return vec3f(1.0);  // total internal reflection at the film
  }
  let cos2 = sqrt(1.0 - sin2);
  // The film's top is a real dielectric interface (exact Fresnel: none at all as n2 -> outsideIor);
  // the base's reflectance is glTF's Schlick.
  let r12 = rtDielectricFresnel(cosTheta, n2 / outsideIor);
  let t121 = 1.0 - r12;
  let phi12 = select(0.0, RT_PI, n2 < outsideIor);
  let phi21 = RT_PI - phi12;
  let sqrtF0 = sqrt(clamp(baseF0, vec3f(0.0), vec3f(0.9999)));
  let baseIor = (1.0 + sqrtF0) / (1.0 - sqrtF0);
  let r23 = rtSchlick(rtIorToF0(baseIor, n2), vec3f(1.0), cos2);
  let phi23 = select(vec3f(0.0), vec3f(RT_PI), baseIor < vec3f(n2));
  let opd = 2.0 * n2 * thickness * cos2;
  let phi = vec3f(phi21) + phi23;
  let r123 = min(r12 * r23, vec3f(0.9999));
  let amplitude = sqrt(r123);
  let rs = t121 * t121 * r23 / (vec3f(1.0) - r123);
  var reflectance = r12 + rs;
  var cm = rs - t121;
  for (var m = 1; m <= 2; m++) {
    cm *= amplitude;
    reflectance += cm * 2.0 * rtFilmSensitivity(f32(m) * opd, f32(m) * phi);
  }
  return clamp(reflectance, vec3f(0.0), vec3f(1.0));
}
