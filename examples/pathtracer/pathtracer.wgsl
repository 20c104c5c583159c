// pathtracer: unidirectional path tracing with next-event estimation and multiple importance sampling
// (power heuristic) between BSDF sampling and light sampling; Russian roulette from the fourth bounce.
// Materials are glTF 2.0's with the KHR_materials_* extensions (include/rtwave/scene.h: Material; the
// BSDF section below says how they layer), volumes with Beer-Lambert absorption, and dispersion by
// spectral sampling. Lights: the environment (rays that miss see it), the sun, KHR_lights_punctual
// point, spot and directional lights, and emissive triangles.
// Output is linear radiance (no resolve): `.png` gets the display transform, `.pfm`/`.exr` do not.
//
// Each vertex of a path emits at most one shadow ray (one light from rtSampleLight: the kind of light
// mostly by power, an emissive triangle down the light tree) and one continuation: two ray slots per
// pixel. Sixteen rounds: a rough glass sphere traps light for many (at 8 it keeps 95% of a white
// furnace, at 16 99.6%); Russian roulette ends most paths long before.
// rtwave: max-depth 16
// Direct light needs two rounds: the camera ray, then its shadow ray.
// rtwave: min-depth 2

struct Payload {
  throughput: vec3f,  // camera and bounce rays: the path weight; shadow rays: the light's contribution
  kind: u32,          // 0 camera or bounce ray, 1 shadow ray
  pdf: f32,           // solid-angle density of the BSDF sample that made this ray; 0: camera ray or delta
  medium: u32,        // 1 + the material whose volume the ray travels through; 0: none
  outerMedium: u32,   // the volume around that one (volumes nest two deep)
  wavelength: f32,    // nm, once a dispersive surface chose one for the path; 0: all (RGB)
  normal: u32,        // the shading normal where the ray left (rtPackDirection): the light tree's view of it
}

const KIND_PATH: u32 = 0u;
const KIND_SHADOW: u32 = 1u;
const PI: f32 = 3.14159265358979;
const ROULETTE_FROM: u32 = 3u;  // bounce index from which paths may be ended by Russian roulette

// ---- sample values: rtSample1D/2D (Sobol by default, `--sampler`), dimensions allocated per round ----
// Raygen takes dimensions 0-3 (the pixel position, the lens); the vertex SHADE meets in round b takes
// the ten from 4 + 10 b: the light's position (a stratified pair), its pick and one unused, the
// direction (a pair), the lobe pick and a third coordinate, Russian roulette and the wavelength.

fn vertexDimension(k: u32) -> u32 {
  return 4u + 10u * rtBounce() + k;
}

fn raygen() {
  rtEmitPrimaryRay(rtCameraRayLens(rtSample2D(0u), rtSample2D(2u)), Payload(vec3f(1.0), KIND_PATH, 0.0, 0u, 0u, 0.0, 0u));
}

// ---- the BSDF: glTF's, layered as its Appendix B and the KHR_materials_* extensions say ----
//   base   = mix(dielectric, metal, metallic)
//   metal  = GGX with Schlick's Fresnel from the base colour
//   dielectric = (1 - transmission) (specular layer over mix(diffuse, diffuse transmission))
//                + transmission glass (a rough interface: reflection and refraction, exact Fresnel)
//   then sheen over the base, and clearcoat over that. Anisotropy stretches the metal's and the
//   specular layer's GGX; iridescence replaces their Fresnel by a thin film's (in part).
// A layer scales what lies under it by one minus its own albedo seen from v (albedo scaling), and each
// GGX lobe is compensated for multiple scattering (Turquin 2019: x 1 + F0 (1 - E) / E; the glass by
// 1 / its albedo), with the albedos E tabulated (rtGgxAlbedo & co.): layers never add energy and a
// white furnace keeps all of it. Sampling picks one lobe by its estimated albedo; densities and values
// are those of the whole mixture (one-sample MIS).

struct Surface {
  baseColor: vec3f,
  metallic: f32,
  roughness: f32,
  alpha: f32,                 // GGX alpha of the glass
  alphas: vec2f,              // of the reflection lobes, along frame's x and y (KHR_materials_anisotropy)
  frame: mat3x3f,             // tangent, bitangent, normal (the shading normal, on the viewer's side)
  lobeRoughness: f32,         // the isotropic roughness the reflection lobes' albedos are looked up at
  f0: vec3f,                  // the dielectric layer's Fresnel at normal incidence (ior, specular colour)
  f90: f32,                   // and at grazing incidence (the specular factor)
  transmission: f32,
  thin: bool,                 // thin-walled: transmitted rays leave the far side unbent
  eta: f32,                   // index beyond the surface over the viewer's side's, for the glass
  diffuseTransmission: f32,
  diffuseTransmissionColor: vec3f,
  sheenColor: vec3f,
  sheenRoughness: f32,
  clearcoat: f32,
  clearcoatRoughness: f32,
  nc: vec3f,                  // the clearcoat's normal, on the viewer's side
  iridescence: f32,           // KHR_materials_iridescence: how much of the reflection a thin film makes
  filmIor: f32,
  filmThickness: f32,         // nm
}

// What v sees of each lobe, computed once per hit.
struct Lobes {
  coatComp: f32,     // the clearcoat's multiple-scattering factor
  underCoat: f32,    // what the clearcoat leaves
  underSheen: f32,   // what the sheen leaves
  metalComp: vec3f,
  specComp: vec3f,
  diffuse: vec3f,    // what the dielectric's specular layer leaves for its diffuse
  glassNorm: f32,    // 1 / the glass interface's albedo
  passThrough: bool, // the glass has the same index on both sides: rays go straight on
  // Selection probabilities, summing to 1 (0 everywhere: nothing scatters).
  pCoat: f32,
  pCosine: f32,      // sheen and diffuse reflection, both sampled by the cosine
  pGgx: f32,         // metal and dielectric specular reflection, both by visible normals
  pDiffuseT: f32,
  pGlass: f32,
}

fn maxOf(c: vec3f) -> f32 {
  return max(c.x, max(c.y, c.z));
}

fn compensation(f0: vec3f, mu: f32, roughness: f32) -> vec3f {
  let e = max(rtGgxAlbedo(mu, roughness), 1e-3);
  return 1.0 + f0 * ((1.0 - e) / e);
}

fn lobes(s: Surface, n: vec3f, v: vec3f) -> Lobes {
  var o: Lobes;
  let nv = max(dot(n, v), 1e-4);
  // The layers a material lacks cost no table lookups.
  var coatAlbedo = 0.0;
  o.coatComp = 1.0;
  if (s.clearcoat > 0.0) {
    let nvc = max(dot(s.nc, v), 1e-4);
    o.coatComp = compensation(vec3f(0.04), nvc, s.clearcoatRoughness).x;
    coatAlbedo = s.clearcoat * rtGgxSchlickAlbedo(vec3f(0.04), vec3f(1.0), nvc, s.clearcoatRoughness).x * o.coatComp;
  }
  o.underCoat = max(1.0 - coatAlbedo, 0.0);
  var sheenAlbedo = vec3f(0.0);
  if (maxOf(s.sheenColor) > 0.0) {
    sheenAlbedo = s.sheenColor * rtSheenAlbedo(nv, s.sheenRoughness);
  }
  o.underSheen = max(1.0 - maxOf(sheenAlbedo), 0.0);
  let base = o.underCoat * o.underSheen;
  o.metalComp = compensation(s.baseColor, nv, s.lobeRoughness);
  o.specComp = compensation(s.f0, nv, s.lobeRoughness);
  var metalAlbedo = rtGgxSchlickAlbedo(s.baseColor, vec3f(1.0), nv, s.lobeRoughness) * o.metalComp;
  var specAlbedo = rtGgxSchlickAlbedo(s.f0, vec3f(s.f90), nv, s.lobeRoughness) * o.specComp;
  if (s.iridescence > 0.0) {
    // The film's albedo estimated from its reflectance at n.v (no table spans its parameters).
    let e = rtGgxAlbedo(nv, s.lobeRoughness);
    metalAlbedo = mix(metalAlbedo, metalFresnel(s, nv) * e * o.metalComp, s.iridescence);
    specAlbedo = mix(specAlbedo, dielectricFresnel(s, nv) * e * o.specComp, s.iridescence);
  }
  o.diffuse = max(vec3f(1.0) - specAlbedo, vec3f(0.0));
  o.passThrough = !s.thin && abs(s.eta - 1.0) < 1e-4;
  o.glassNorm = 1.0;
  if (s.transmission > 0.0) {
    o.glassNorm = 1.0 / max(select(rtGlassAlbedo(nv, s.roughness, s.eta), rtGgxAlbedo(nv, s.roughness), s.thin), 1e-3);
  }
  let opaque = base * (1.0 - s.metallic) * (1.0 - s.transmission);
  let weights = array<f32, 5>(
      coatAlbedo,
      o.underCoat * rtLuminance(sheenAlbedo) + opaque * (1.0 - s.diffuseTransmission) * rtLuminance(o.diffuse * s.baseColor),
      base * s.metallic * rtLuminance(metalAlbedo) + opaque * rtLuminance(specAlbedo),
      opaque * s.diffuseTransmission * rtLuminance(o.diffuse * s.diffuseTransmissionColor),
      base * (1.0 - s.metallic) * s.transmission * max(rtLuminance(s.baseColor), 0.1));
  let total = weights[0] + weights[1] + weights[2] + weights[3] + weights[4];
  if (total > 0.0) {
    o.pCoat = weights[0] / total;
    o.pCosine = weights[1] / total;
    o.pGgx = weights[2] / total;
    o.pDiffuseT = weights[3] / total;
    o.pGlass = weights[4] / total;
  }
  return o;
}

// GGX reflection from v to l in `frame` (tangent, bitangent, normal) with per-axis alphas: D G2 /
// (4 nv nl), the visible-normal density of l, and v.h.
struct Reflection {
  dg: f32,
  pdf: f32,
  vh: f32,
}

fn ggxReflection(alpha: vec2f, frame: mat3x3f, v: vec3f, l: vec3f) -> Reflection {
  let n = frame[2];
  let nv = dot(n, v);
  let nl = dot(n, l);
  if (nv <= 0.0 || nl <= 0.0) {
    return Reflection(0.0, 0.0, 0.0);
  }
  let toLocal = transpose(frame);
  let h = normalize(v + l);
  let d = rtGgxDAnisotropic(alpha, toLocal * h);
  let lv = rtSmithLambdaAnisotropic(alpha, toLocal * v);
  let g2 = 1.0 / (1.0 + lv + rtSmithLambdaAnisotropic(alpha, toLocal * l));
  return Reflection(d * g2 / (4.0 * nv * nl), d / ((1.0 + lv) * 4.0 * nv), max(dot(v, h), 0.0));
}

// The reflection lobes' Fresnel: Schlick's from the metal's base colour or the dielectric's F0, under
// the iridescent film where there is one.
fn metalFresnel(s: Surface, cosVH: f32) -> vec3f {
  let plain = rtSchlick(s.baseColor, vec3f(1.0), cosVH);
  if (s.iridescence <= 0.0) {
    return plain;
  }
  return mix(plain, rtIridescentFresnel(1.0, s.filmIor, cosVH, s.filmThickness, s.baseColor), s.iridescence);
}

fn dielectricFresnel(s: Surface, cosVH: f32) -> vec3f {
  let plain = rtSchlick(s.f0, vec3f(s.f90), cosVH);
  if (s.iridescence <= 0.0) {
    return plain;
  }
  return mix(plain, rtIridescentFresnel(1.0, s.filmIor, cosVH, s.filmThickness, s.f0) * s.f90, s.iridescence);
}

fn glassFresnel(s: Surface, cosVH: f32) -> f32 {
  return s.f90 * rtDielectricFresnel(cosVH, s.eta);
}

struct BsdfValue {
  f: vec3f,   // BSDF value (without the cosine)
  pdf: f32,   // solid-angle density of sampleDirection picking l
}

// The glass lobe: reflection (nl > 0) or transmission through the interface (Walter et al. 2007,
// with the radiance scaling 1 / eta^2), the refracted part tinted by the base colour.
fn glass(s: Surface, n: vec3f, v: vec3f, l: vec3f) -> BsdfValue {
  let nv = dot(n, v);
  let nl = dot(n, l);
  if (nl > 0.0) {
    let r = ggxReflection(vec2f(s.alpha), s.frame, v, l);
    let f = glassFresnel(s, r.vh);
    return BsdfValue(vec3f(f * r.dg), f * r.pdf);
  }
  if (s.thin) {
    let r = ggxReflection(vec2f(s.alpha), s.frame, v, l - 2.0 * nl * n);
    let f = glassFresnel(s, r.vh);
    return BsdfValue(s.baseColor * ((1.0 - f) * r.dg), (1.0 - f) * r.pdf);
  }
  if (abs(s.eta - 1.0) < 1e-4) {
    return BsdfValue(vec3f(0.0), 0.0);  // a delta: only sampleDirection reaches it
  }
  var h = normalize(v + s.eta * l);
  h = select(h, -h, dot(h, n) < 0.0);
  let vh = dot(v, h);
  let lh = dot(l, h);
  if (vh <= 0.0 || lh >= 0.0) {
    return BsdfValue(vec3f(0.0), 0.0);
  }
  let f = glassFresnel(s, vh);
  let denom = (lh + vh / s.eta) * (lh + vh / s.eta);
  let d = rtGgxD(s.alpha, dot(n, h));
  let lv = rtSmithLambda(s.alpha, nv);
  let g2 = 1.0 / (1.0 + lv + rtSmithLambda(s.alpha, -nl));
  let ft = d * (1.0 - f) * g2 * abs(lh * vh) / (denom * nv * -nl) / (s.eta * s.eta);
  let pdf = (1.0 - f) * d * vh / ((1.0 + lv) * nv) * -lh / denom;
  return BsdfValue(s.baseColor * ft, pdf);
}

// f(v, l) and the sampling density; n is the shading normal, on the viewer's side.
fn evalBsdf(s: Surface, o: Lobes, n: vec3f, v: vec3f, l: vec3f) -> BsdfValue {
  let nv = dot(n, v);
  let nl = dot(n, l);
  if (nv <= 0.0 || nl == 0.0) {
    return BsdfValue(vec3f(0.0), 0.0);
  }
  var f = vec3f(0.0);
  var pdf = 0.0;
  let base = o.underCoat * o.underSheen;
  let dielectric = base * (1.0 - s.metallic);
  if (nl > 0.0) {
    if (s.clearcoat > 0.0) {
      let coat = ggxReflection(vec2f(rtGgxAlpha(s.clearcoatRoughness)), rtBasis(s.nc), v, l);
      f += vec3f(s.clearcoat * rtSchlick(vec3f(0.04), vec3f(1.0), coat.vh).x * coat.dg * o.coatComp);
      pdf += o.pCoat * coat.pdf;
    }
    if (maxOf(s.sheenColor) > 0.0) {
      let h = normalize(v + l);
      let sheenAlpha = rtSheenAlpha(s.sheenRoughness);
      f += o.underCoat * s.sheenColor * rtSheenD(sheenAlpha, max(dot(n, h), 0.0)) * rtSheenVisibility(sheenAlpha, nv, nl);
    }
    f += dielectric * (1.0 - s.transmission) * (1.0 - s.diffuseTransmission) * o.diffuse * s.baseColor / PI;
    pdf += o.pCosine * nl / PI;
    let r = ggxReflection(s.alphas, s.frame, v, l);
    f += base * s.metallic * metalFresnel(s, r.vh) * r.dg * o.metalComp;
    f += dielectric * (1.0 - s.transmission) * dielectricFresnel(s, r.vh) * r.dg * o.specComp;
    pdf += o.pGgx * r.pdf;
  } else {
    f += dielectric * (1.0 - s.transmission) * s.diffuseTransmission * o.diffuse * s.diffuseTransmissionColor / PI;
    pdf += o.pDiffuseT * -nl / PI;
  }
  if (s.transmission > 0.0) {
    let g = glass(s, n, v, l);
    f += dielectric * s.transmission * o.glassNorm * g.f;
    pdf += o.pGlass * g.pdf;
  }
  return BsdfValue(f, pdf);
}

// A direction from one lobe (sampleDirection): evalBsdf gives its value and density, except for a
// delta lobe (glass between equal indices), whose weight comes with it.
struct DirectionSample {
  l: vec3f,
  valid: bool,
  delta: bool,
  deltaWeight: vec3f,  // f cos / pdf of the delta lobe
}

fn cosineDirection(frame: mat3x3f, u: vec2f) -> vec3f {
  let r = sqrt(u.x);
  let phi = 2.0 * PI * u.y;
  return frame * vec3f(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u.x)));
}

fn ggxDirection(alpha: vec2f, frame: mat3x3f, v: vec3f, u: vec2f) -> vec3f {
  let local = transpose(frame) * v;
  return frame * reflect(-local, rtSampleGgxVisibleNormalAnisotropic(alpha, local, u));
}

// u: lobe choice, two for the direction, one for reflect-or-refract.
fn sampleDirection(s: Surface, o: Lobes, n: vec3f, v: vec3f, u: vec4f) -> DirectionSample {
  // A direction a lobe's sampler puts on the side the lobe does not scatter to is no sample (the
  // albedo tables count it as lost): evalBsdf's densities are those of the directions kept.
  var l: vec3f;
  var valid = true;
  var pick = u.x;
  if (pick < o.pCoat) {
    l = ggxDirection(vec2f(rtGgxAlpha(s.clearcoatRoughness)), rtBasis(s.nc), v, u.yz);
    valid = dot(s.nc, l) > 0.0 && dot(n, l) > 0.0;
  } else if (pick < o.pCoat + o.pCosine) {
    l = cosineDirection(rtBasis(n), u.yz);
  } else if (pick < o.pCoat + o.pCosine + o.pGgx) {
    l = ggxDirection(s.alphas, s.frame, v, u.yz);
    valid = dot(n, l) > 0.0;
  } else if (pick < o.pCoat + o.pCosine + o.pGgx + o.pDiffuseT) {
    l = cosineDirection(rtBasis(-n), u.yz);
  } else if (o.pGlass > 0.0) {
    if (o.passThrough) {
      let dielectric = o.underCoat * o.underSheen * (1.0 - s.metallic);
      return DirectionSample(-v, true, true, s.baseColor * (dielectric * s.transmission / o.pGlass));
    }
    let local = transpose(s.frame) * v;
    let m = s.frame * rtSampleGgxVisibleNormal(s.alpha, local, u.yz);
    l = reflect(-v, m);
    valid = dot(n, l) > 0.0;
    if (u.w >= glassFresnel(s, dot(v, m))) {
      if (s.thin) {
        l -= 2.0 * dot(n, l) * n;
      } else {
        l = refract(-v, m, 1.0 / s.eta);
        valid = dot(n, l) < 0.0;
      }
    }
  } else {
    valid = false;
  }
  return DirectionSample(l, valid && dot(l, l) > 0.0, false, vec3f(0.0));
}

// ---- media and wavelengths ----

// KHR_materials_dispersion's index at wavelength `nm` (0: the material's ior).
fn iorAt(material: RtMaterial, nm: f32) -> f32 {
  if (nm <= 0.0 || material.dispersion <= 0.0) {
    return material.ior;
  }
  let abbe = 20.0 / material.dispersion;
  return max(material.ior + (material.ior - 1.0) / abbe * (523655.0 / (nm * nm) - 1.5168), 1.0);
}

// The index of the medium `medium` (1 + a material; 0: vacuum).
fn mediumIor(medium: u32, nm: f32) -> f32 {
  return select(1.0, iorAt(rtMaterial(medium - 1u), nm), medium != 0u);
}

// The linear sRGB weight of wavelength `nm` when wavelengths are drawn uniformly over 380-780 nm: the
// CIE 1931 observer (Wyman, Sloan and Shirley's fit) in sRGB, clamped to the gamut, scaled so that
// its mean over the range is white.
fn spectralWeight(nm: f32) -> vec3f {
  let x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) - 0.065 * lobe(nm, 501.1, 20.4, 26.2);
  let y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
  let z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
  let rgb = vec3f(3.2406 * x - 1.5372 * y - 0.4986 * z, -0.9689 * x + 1.8758 * y + 0.0415 * z,
                  0.0557 * x - 0.2040 * y + 1.0570 * z);
  return max(rgb, vec3f(0.0)) * vec3f(2.2703709, 3.4666108, 3.6597811);
}

fn lobe(x: f32, mu: f32, below: f32, above: f32) -> f32 {
  let t = (x - mu) / select(above, below, x < mu);
  return exp(-0.5 * t * t);
}

// ---- lights ----

fn powerHeuristic(a: f32, b: f32) -> f32 {
  let a2 = a * a;
  let b2 = b * b;
  return select(a2 / (a2 + b2), 1.0, b2 == 0.0);
}

// ---- stages ----

// Whether the ray arrives from a volume's outside: the side its interpolated normals point to (what
// a modelling tool shows as outside, even where a mesh's winding disagrees).
fn arrivesOutside(hit: RtHit) -> bool {
  return dot(hit.normal, hit.rayDirection) < 0.0;
}

// The material at the hit as the BSDF sees it, its textures applied; for a volume, the index ratio
// across the boundary from the media the path is in.
fn surfaceAt(hit: RtHit, material: RtMaterial, payload: Payload, n: vec3f, v: vec3f) -> Surface {
  let id = hit.material;
  // Every slot but those rtEmission and the normal maps (rtShadingNormal, rtMappedNormal) sample.
  let slots = ~((1u << RT_EMISSIVE_TEXTURE) | (1u << RT_NORMAL_TEXTURE) | (1u << RT_CLEARCOAT_NORMAL_TEXTURE));
  let tex = rtMaterialTextures(id, hit.uv, slots);
  var s: Surface;
  s.baseColor = material.baseColorFactor.rgb * tex[RT_BASE_COLOR_TEXTURE].rgb * hit.color.rgb;  // rtBaseColor's rule
  let mr = tex[RT_METALLIC_ROUGHNESS_TEXTURE];
  s.metallic = clamp(material.metallic * mr.b, 0.0, 1.0);
  s.roughness = clamp(material.roughness * mr.g, 0.0, 1.0);
  s.alpha = rtGgxAlpha(s.roughness);
  // KHR_materials_anisotropy: the lobe stretched along a direction in the tangent plane (the texture's
  // RG, turned by the rotation), alpha along it mix(alpha, 1, strength^2).
  s.frame = rtBasis(n);
  s.alphas = vec2f(s.alpha);
  s.lobeRoughness = s.roughness;
  let aniso = tex[RT_ANISOTROPY_TEXTURE];
  let strength = clamp(material.anisotropyStrength * aniso.b, 0.0, 1.0);
  if (strength > 0.0 && hit.tangent.w != 0.0) {
    let t = normalize(hit.tangent.xyz - n * dot(n, hit.tangent.xyz));
    let b = cross(n, t) * hit.tangent.w;
    var dir = select(vec2f(1.0, 0.0), aniso.rg * 2.0 - 1.0, rtMaterialHasTexture(id, RT_ANISOTROPY_TEXTURE));
    let c = cos(material.anisotropyRotation);
    let si = sin(material.anisotropyRotation);
    dir = vec2f(c * dir.x - si * dir.y, si * dir.x + c * dir.y);
    let ta = t * dir.x + b * dir.y;
    if (dot(ta, ta) > 1e-8) {
      let tn = normalize(ta);
      s.frame = mat3x3f(tn, cross(n, tn), n);
      s.alphas = vec2f(mix(s.alpha, 1.0, strength * strength), s.alpha);
      s.lobeRoughness = sqrt(sqrt(0.5 * dot(s.alphas, s.alphas)));
    }
  }
  let ior = iorAt(material, payload.wavelength);
  let r0 = (ior - 1.0) / (ior + 1.0);
  s.f90 = clamp(material.specular * tex[RT_SPECULAR_TEXTURE].a, 0.0, 1.0);
  let specularColor = material.specularColor * tex[RT_SPECULAR_COLOR_TEXTURE].rgb;
  s.f0 = min(vec3f(r0 * r0) * specularColor, vec3f(1.0)) * s.f90;
  s.transmission = clamp(material.transmission * tex[RT_TRANSMISSION_TEXTURE].r, 0.0, 1.0);
  s.thin = material.thickness * tex[RT_THICKNESS_TEXTURE].g <= 0.0;
  s.eta = ior;
  if (!s.thin) {
    // Volumes: the index on each side from the media the path is in.
    let own = hit.material + 1u;
    if (arrivesOutside(hit)) {
      s.eta = ior / mediumIor(payload.medium, payload.wavelength);
    } else {
      let beyond = select(payload.medium, payload.outerMedium, payload.medium == own);
      s.eta = mediumIor(beyond, payload.wavelength) / ior;
    }
  }
  s.diffuseTransmission = clamp(material.diffuseTransmission * tex[RT_DIFFUSE_TRANSMISSION_TEXTURE].a, 0.0, 1.0);
  s.diffuseTransmissionColor = material.diffuseTransmissionColor * tex[RT_DIFFUSE_TRANSMISSION_COLOR_TEXTURE].rgb;
  // Sheen and clearcoat coat the outside of a volume, both sides of a thin surface.
  let outside = arrivesOutside(hit) || s.thin;
  s.sheenColor = select(vec3f(0.0), material.sheenColor * tex[RT_SHEEN_COLOR_TEXTURE].rgb, outside);
  s.sheenRoughness = clamp(material.sheenRoughness * tex[RT_SHEEN_ROUGHNESS_TEXTURE].a, 0.0, 1.0);
  s.clearcoat = select(0.0, clamp(material.clearcoat * tex[RT_CLEARCOAT_TEXTURE].r, 0.0, 1.0), outside);
  s.clearcoatRoughness = clamp(material.clearcoatRoughness * tex[RT_CLEARCOAT_ROUGHNESS_TEXTURE].g, 0.0, 1.0);
  s.iridescence = clamp(material.iridescence * tex[RT_IRIDESCENCE_TEXTURE].r, 0.0, 1.0);
  s.filmIor = material.iridescenceIor;
  s.filmThickness = material.iridescenceThicknessMax;
  if (rtMaterialHasTexture(id, RT_IRIDESCENCE_THICKNESS_TEXTURE)) {
    s.filmThickness = mix(material.iridescenceThicknessMin, material.iridescenceThicknessMax,
                          tex[RT_IRIDESCENCE_THICKNESS_TEXTURE].g);
  }
  let coatNormal = rtMappedNormal(hit, RT_CLEARCOAT_NORMAL_TEXTURE, material.clearcoatNormalScale);
  s.nc = select(-coatNormal, coatNormal, dot(coatNormal, v) > 0.0);
  if (dot(s.nc, v) <= 1e-4) {
    s.nc = n;
  }
  return s;
}

// The media after a ray leaves the hit towards the far side of a volume's boundary.
fn crossBoundary(payload: Payload, hit: RtHit) -> vec2u {
  let own = hit.material + 1u;
  if (arrivesOutside(hit)) {
    return vec2u(own, payload.medium);
  }
  if (payload.medium == own) {
    return vec2u(payload.outerMedium, 0u);
  }
  return vec2u(payload.medium, select(payload.outerMedium, 0u, payload.outerMedium == own));
}

fn closesthit(payload: Payload, hit: RtHit) {
  if (payload.kind == KIND_SHADOW) {
    return;  // the light is blocked
  }
  var throughput = payload.throughput;
  if (payload.medium != 0u) {
    // Beer-Lambert over the distance travelled inside the volume.
    throughput *= exp(-rtMaterial(payload.medium - 1u).attenuation * (hit.t * length(hit.rayDirection)));
  }
  let material = rtMaterial(hit.material);
  if (material.unlit) {
    rtAccumulate(throughput * rtBaseColor(hit).rgb);  // KHR_materials_unlit: the colour is what is seen
    return;
  }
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
      w = powerHeuristic(payload.pdf, rtLightPdfEmissive(hit, rtUnpackDirection(payload.normal)));
    }
    rtAccumulate(throughput * emitted * w);
  }
  if (!rtCanEmit()) {
    return;
  }
  var path = payload;
  if (material.dispersion > 0.0 && material.transmission > 0.0 && path.wavelength == 0.0) {
    // Dispersion: from here on the path carries one wavelength, drawn uniformly.
    path.wavelength = 380.0 + 400.0 * rtSample1D(vertexDimension(9u));
    throughput *= spectralWeight(path.wavelength);
  }
  let surface = surfaceAt(hit, material, path, n, v);
  let o = lobes(surface, n, v);
  // Reflected rays leave from the smoothed position (no blocky shadow terminator); rays through the
  // surface from the traced one, which the smoothed one may lie outside of.
  let origin = hit.smoothPosition;

  // Next-event estimation's light, and the direction the path goes on in.
  let light = rtSampleLight(origin, n, vec3f(rtSample1D(vertexDimension(2u)), rtSample2D(vertexDimension(0u))));
  let directionU = vec4f(rtSample1D(vertexDimension(6u)), rtSample2D(vertexDimension(4u)), rtSample1D(vertexDimension(7u)));
  let sampled = sampleDirection(surface, o, n, v, directionU);
  // One loop evaluates the BSDF in both directions: its code is inlined once, and lavapipe compiles
  // the shader in a fraction of the time two copies take.
  var values: array<BsdfValue, 2>;
  for (var k = 0u; k < 2u; k++) {
    values[k] = evalBsdf(surface, o, n, v, select(light.direction, sampled.l, k == 1u));
  }
  // The shading normal decides which side the light is on: near the terminator of a coarse smooth mesh
  // the facet may already face away. The shadow ray, from the smoothed position on that side, finds
  // out whether the light is really visible (a flat surface seen from behind blocks it itself).
  let lightThrough = dot(n, light.direction) < 0.0;
  if (light.pdf > 0.0) {
    let value = values[0];
    let w = select(1.0, powerHeuristic(light.pdf, value.pdf), rtLightReachable(light));
    let contribution = throughput * value.f * abs(dot(n, light.direction)) * light.radiance * (w / light.pdf);
    if (any(contribution > vec3f(0.0))) {
      var shadow = rtRay(rtOffsetRayOrigin(select(origin, hit.position, lightThrough), select(ng, -ng, lightThrough)),
                         light.direction);
      shadow.tMax = select(light.distance * 0.9999, RT_FAR, light.distance >= RT_FAR);
      shadow.flags = RT_FLAG_TERMINATE_ON_FIRST_HIT | RT_FLAG_SKIP_CLOSEST_HIT;
      rtEmitRay(shadow, Payload(contribution, KIND_SHADOW, 0.0, 0u, 0u, 0.0, 0u));
    }
  }

  // The path goes on, unless Russian roulette ends it.
  if (rtBounce() >= ROULETTE_FROM) {
    let q = min(max(throughput.x, max(throughput.y, throughput.z)), 0.95);
    if (rtSample1D(vertexDimension(8u)) >= q) {
      return;
    }
    throughput /= q;
  }
  let value = values[1];
  let through = dot(n, sampled.l) < 0.0;
  if (!sampled.valid || (!sampled.delta && value.pdf <= 0.0) || (dot(ng, sampled.l) < 0.0) != through) {
    return;
  }
  let pdf = select(value.pdf, 0.0, sampled.delta);  // a delta sample has no density to weigh by MIS
  throughput *= select(value.f * abs(dot(n, sampled.l)) / value.pdf, sampled.deltaWeight, sampled.delta);
  if (through && !surface.thin) {
    let media = crossBoundary(path, hit);
    path.medium = media.x;
    path.outerMedium = media.y;
  }
  if (any(throughput > vec3f(0.0))) {
    rtEmitRay(rtRay(rtOffsetRayOrigin(select(origin, hit.position, through), select(ng, -ng, through)), sampled.l),
              Payload(throughput, KIND_PATH, pdf, path.medium, path.outerMedium, path.wavelength, rtPackDirection(n)));
  }
}

fn miss(payload: Payload, ray: RtRayDesc) {
  if (payload.kind == KIND_SHADOW) {
    rtAccumulate(payload.throughput);  // the light is visible
    return;
  }
  var throughput = payload.throughput;
  if (payload.medium != 0u) {
    // Inside an open volume: an infinite path through it keeps only what it does not absorb at all.
    throughput *= select(vec3f(1.0), vec3f(0.0), rtMaterial(payload.medium - 1u).attenuation > vec3f(0.0));
  }
  let d = normalize(ray.direction);
  var w = 1.0;
  if (payload.pdf > 0.0) {
    w = powerHeuristic(payload.pdf, rtLightPdfEnvironment(d));
  }
  rtAccumulate(throughput * rtEnvironmentRadiance(d) * w);
}
