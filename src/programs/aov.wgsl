// The AOVs of `rtwave render --aov`: exact floats written per pixel (one ray through its centre), not
// accumulated; for the denoiser's guide, the albedo can be averaged over the image's own pixel
// positions instead (AovParams.samples).
//   depth      hit distance t along the normalized camera ray; miss: +infinity
//   instance   instance index; miss: -1
//   primitive  triangle index in its mesh; miss: -1
//   normal     world-space shading normal (x, y, z; normal-mapped, a raw unit vector) at the first
//              non-specular hit, and in the fourth channel the distance along the path to it (what
//              the denoiser's depth weights use); miss: (0, 0, 0, 0)
//   albedo     linear RGB in [0, 1] at the first non-specular hit: the base colour (factor x texture
//              x vertex colour; a metal's specular colour), times the tint of the mirrors and clear
//              glass on the way there; miss: (0, 0, 0)
// Depth, instance and primitive are the first hit's. Normal and albedo follow perfect specular
// paths (mirrors: metallic, smooth; clear glass: transmissive, smooth) to the first surface a
// denoiser can use, as Open Image Denoise asks for its auxiliary images.
// rtwave: max-depth 8
struct Payload {
  tint: vec3f,     // the specular chain's colour so far
  distance: f32,   // and its length
}

struct AovParams {
  kind: u32,     // 0 depth, 1 normal, 2 instance, 3 primitive, 4 albedo
  samples: u32,  // albedo, > 1: the mean of that many frames' rays, at rtSample2D(0) in the pixel as an
                 // image's samples are, each frame adding its share (the buffer starts at 0); misses
                 // count as white
}

const AOV_DEPTH: u32 = 0u;
const AOV_NORMAL: u32 = 1u;
const AOV_ALBEDO: u32 = 4u;
// A surface this smooth (perceptual roughness) reflects or refracts like a perfect mirror.
const AOV_SPECULAR_ROUGHNESS: f32 = 0.05;

@group(3) @binding(0) var<uniform> aovParams: AovParams;
// Float bits, RGBA per pixel of the current tile (bound per tile: the image may exceed one binding).
@group(3) @binding(1) var<storage, read_write> aovOut: array<vec4u>;

fn aovPixel() -> u32 {
  return rtTilePixelIndex();
}

fn averaged() -> bool {
  return aovParams.kind == AOV_ALBEDO && aovParams.samples > 1u;
}

fn raygen() {
  rtEmitPrimaryRay(rtCameraRay(select(vec2f(0.5), rtSample2D(0u), averaged())), Payload(vec3f(1.0), 0.0));
}

// Where a perfect specular surface sends the ray on (zero: the surface is not one).
fn specularContinuation(hit: RtHit, baseColor: vec3f) -> vec3f {
  let m = rtMaterial(hit.material);
  let mr = rtMaterialTexture(hit.material, RT_METALLIC_ROUGHNESS_TEXTURE, hit.uv);
  if (m.roughness * mr.g >= AOV_SPECULAR_ROUGHNESS || m.clearcoat > 0.0 || m.unlit) {
    return vec3f(0.0);
  }
  let d = hit.rayDirection;
  var n = rtShadingNormal(hit);
  if (dot(n, d) > 0.0) {
    n = -n;
  }
  if (m.metallic * mr.b >= 0.99) {
    return reflect(d, n);
  }
  let transmission = m.transmission * rtMaterialTexture(hit.material, RT_TRANSMISSION_TEXTURE, hit.uv).r;
  if (transmission < 0.99 || m.metallic * mr.b > 0.01) {
    return vec3f(0.0);
  }
  if (m.thickness <= 0.0) {
    return d;  // thin-walled: straight through
  }
  let eta = select(m.ior, 1.0 / m.ior, dot(hit.normal, d) < 0.0);
  let t = refract(d, n, eta);
  return select(t, reflect(d, n), dot(t, t) == 0.0);  // total internal reflection
}

fn closesthit(payload: Payload, hit: RtHit) {
  var v = vec4f(0.0, 0.0, 0.0, 1.0);
  switch aovParams.kind {
    case 0u: { v = vec4f(hit.t, hit.t, hit.t, 1.0); }
    case 2u: { v = vec4f(vec3f(f32(hit.instance)), 1.0); }
    case 3u: { v = vec4f(vec3f(f32(hit.primitive)), 1.0); }
    default: {
      let baseColor = clamp(rtBaseColor(hit).rgb, vec3f(0.0), vec3f(1.0));
      let next = specularContinuation(hit, baseColor);
      if (any(next != vec3f(0.0)) && rtCanEmit()) {
        let ng = select(hit.geometricNormal, -hit.geometricNormal, dot(next, hit.geometricNormal) < 0.0);
        rtEmitRay(rtRay(rtOffsetRayOrigin(hit.position, ng), next), Payload(payload.tint * baseColor, payload.distance + hit.t));
        return;
      }
      v = select(vec4f(rtShadingNormal(hit), payload.distance + hit.t), vec4f(payload.tint * baseColor, 1.0), aovParams.kind == AOV_ALBEDO);
    }
  }
  if (averaged()) {
    v = bitcast<vec4f>(aovOut[aovPixel()]) + v / f32(aovParams.samples);
  }
  aovOut[aovPixel()] = bitcast<vec4u>(v);
}

fn miss(payload: Payload, ray: RtRayDesc) {
  if (averaged()) {
    // What the ray sees counts as white: a pixel partly on the sky then demodulates to a bounded
    // value, not the sky's radiance over the sliver of surface beside it.
    let p = aovPixel();
    aovOut[p] = bitcast<vec4u>(bitcast<vec4f>(aovOut[p]) + vec4f(1.0) / f32(aovParams.samples));
    return;
  }
  let infinity = 0x7F800000u;
  var bits = bitcast<vec4u>(vec4f(-1.0, -1.0, -1.0, 0.0));
  if (aovParams.kind == AOV_DEPTH) {
    bits = vec4u(infinity, infinity, infinity, 0u);
  } else if (aovParams.kind == AOV_NORMAL || aovParams.kind == AOV_ALBEDO) {
    bits = vec4u(0u);
  }
  aovOut[aovPixel()] = bits;
}
