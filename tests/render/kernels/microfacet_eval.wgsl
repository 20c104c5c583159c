// Evaluates rtwave's microfacet functions (src/trace/rt_microfacet.wgsl) at given inputs, for the
// comparison with their CPU twins (src/materials/microfacet.cpp) and the albedo tables' quadrature.
struct Input {
  alpha: f32,
  cosine: f32,   // cos of the half vector, of a direction, or of the incidence
  eta: f32,
  roughness: f32,
  u: vec2f,      // the visible-normal sample's numbers
  nl: f32,
  pad: f32,
}

struct Output {
  ggxD: f32,
  lambda: f32,
  fresnel: f32,
  sheenD: f32,
  sheenV: f32,
  ggxAlbedo: f32,
  ggxSchlick: f32,  // f0 0.04, f90 1
  sheenAlbedo: f32,
  glassAlbedo: f32,
  anisotropicD: f32,  // rtGgxDAnisotropic at equal alphas: the isotropic value
  pad: vec2f,
  normal: vec3f,      // the visible normal sampled from v = (sqrt(1 - cosine^2), 0, cosine)
  pad2: f32,
}

@group(0) @binding(0) var<storage, read> inputs: array<Input>;
@group(0) @binding(1) var<storage, read_write> outputs: array<Output>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3u) {
  let i = gid.x;
  if (i >= arrayLength(&inputs)) {
    return;
  }
  let x = inputs[i];
  var o: Output;
  o.ggxD = rtGgxD(x.alpha, x.cosine);
  o.lambda = rtSmithLambda(x.alpha, x.cosine);
  o.fresnel = rtDielectricFresnel(x.cosine, x.eta);
  let sheenAlpha = rtSheenAlpha(x.roughness);
  o.sheenD = rtSheenD(sheenAlpha, x.cosine);
  o.sheenV = rtSheenVisibility(sheenAlpha, x.cosine, x.nl);
  o.ggxAlbedo = rtGgxAlbedo(x.cosine, x.roughness);
  o.ggxSchlick = rtGgxSchlickAlbedo(vec3f(0.04), vec3f(1.0), x.cosine, x.roughness).x;
  o.sheenAlbedo = rtSheenAlbedo(x.cosine, x.roughness);
  o.glassAlbedo = rtGlassAlbedo(x.cosine, x.roughness, x.eta);
  let h = vec3f(sqrt(max(0.0, 1.0 - x.cosine * x.cosine)), 0.0, x.cosine);
  o.anisotropicD = rtGgxDAnisotropic(vec2f(x.alpha), h);
  o.normal = rtSampleGgxVisibleNormal(x.alpha, vec3f(sqrt(max(0.0, 1.0 - x.cosine * x.cosine)), 0.0, x.cosine), x.u);
  outputs[i] = o;
}
