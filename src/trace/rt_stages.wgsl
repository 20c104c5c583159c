// What every user stage can call, and the kernels both execution modes share (RESOLVE, the payload
// probe): parameters, ray state bindings, the camera, exact accumulation, hits, materials, textures
// and lights. Appended after the user's code together with rt_scene.wgsl and one of wavefront.wgsl
// (the wavefront pipeline) or megakernel.wgsl (the single-kernel comparison).

const RT_GROUP_SIZE: u32 = 64u;
// Radiance is accumulated per channel in 96-bit two's-complement fixed point with 24 fraction bits:
// steps of 2^-24, sums up to 2^71 in magnitude. One rtAccumulate adds at most RT_MAX_ACCUMULATE
// (2^40 - 2^16, the largest f32 below 2^40) per channel, so its magnitude fits the low 64 bits.
const RT_FIXED_SCALE: f32 = 16777216.0;        // 2^24
const RT_FRAME_WORDS: u32 = 16u;               // per pixel: R, G, B as 3 words each, RGBA output, moments
const RT_FRAME_OUTPUT_WORD: u32 = 9u;
// f32s: the sums' luminance at the last resolve, the squares of each sample's luminance summed, and
// the variance of the mean's luminance (-1 under two samples): the denoiser's noise estimate.
const RT_FRAME_MOMENT_WORD: u32 = 13u;
const RT_MAX_ACCUMULATE: f32 = 1099511562240.0;

// Counter words (rtCounters). The first six are per tile (cleared before each): for ray buffers A and
// B, path rays are stored upwards from slot 0 and shadow rays downwards from the top, so that TRACE
// and SHADE see each kind in runs rather than interleaved; TOTAL bounds both against the capacity.
const RT_COUNT_A: u32 = 0u;        // path rays in A (then B at 1)
const RT_COUNT_B: u32 = 1u;
const RT_SHADOW_COUNT_A: u32 = 2u; // shadow rays in A (then B at 3)
const RT_TOTAL_A: u32 = 4u;        // rays stored in A by SHADE (then B at 5)
const RT_TILE_COUNTERS: u32 = 6u;
const RT_OVERFLOWED: u32 = 6u;     // rays that found their buffer full: counted, not traced
const RT_EMITTED_PRIMARY: u32 = 7u;
const RT_EMITTED_SECONDARY: u32 = 8u;
const RT_EMITTED_SHADOW: u32 = 9u;
const RT_PAST_MAX_DEPTH: u32 = 10u; // rays emitted in the last round, which no round traces
const RT_TRACED: u32 = 11u;

// Mirrors WavefrontParams in include/rtwave/trace/wavefront.h.
struct RtParams {
  launchSize: vec2u,
  tileFirst: u32,      // first pixel (row-major index) of this tile
  tilePixels: u32,
  bounce: u32,         // 0-based round
  current: u32,        // ray buffer this round reads: 0 (A) or 1 (B)
  rayCapacity: u32,    // rays per buffer
  maxDepth: u32,
  sampleIndex: u32,
  samples: u32,        // samples accumulated so far, this one included (RESOLVE divides by it)
  sampler: u32,        // RT_SAMPLER_SOBOL or RT_SAMPLER_INDEPENDENT (rt_sampling.wgsl)
  fireflyClamp: f32,   // > 0: rtAccumulate's largest channel at most this (RenderTargetDesc::fireflyClamp)
  cameraEye: vec3f,
  cameraTanHalfFov: f32,
  cameraForward: vec3f,
  cameraAspect: f32,
  cameraRight: vec3f,
  cameraLensRadius: f32,    // 0: a pinhole
  cameraUp: vec3f,
  cameraFocusDistance: f32, // of the plane in focus, along forward
  lightSampler: u32,   // RT_LIGHT_SAMPLER_TREE or RT_LIGHT_SAMPLER_POWER (rt_lights.wgsl)
}

// A ray in flight and, after TRACE, what it hit (64 bytes).
struct RtRayState {
  origin: vec3f,
  tMin: f32,
  direction: vec3f,
  tMax: f32,
  pixel: u32,
  flags: u32,
  mask: u32,
  hitT: f32,
  hitInstance: u32,
  hitPrimitive: u32,
  hitB1: f32,
  hitB2: f32,
}

@group(0) @binding(0) var<uniform> rtParams: RtParams;
@group(0) @binding(1) var<storage, read_write> rtRays: array<RtRayState>;  // buffer A, then buffer B
@group(0) @binding(2) var<storage, read_write> rtPayloads: array<Payload>; // indexed like rtRays
@group(0) @binding(3) var<storage, read_write> rtCounters: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> rtFrame: array<atomic<u32>>; // this tile's pixels

var<private> rtPixel: u32;  // the pixel the current thread works for

// ---- API for user stages ----

fn rtLaunchSize() -> vec2u {
  return rtParams.launchSize;
}

// The current pixel's index within its tile: the index into a buffer bound per tile
// (Renderer::setUserBufferPerPixel).
fn rtTilePixelIndex() -> u32 {
  return rtPixel - rtParams.tileFirst;
}

fn rtLaunchId() -> vec2u {
  return vec2u(rtPixel % rtParams.launchSize.x, rtPixel / rtParams.launchSize.x);
}

fn rtSampleIndex() -> u32 {
  return rtParams.sampleIndex;
}

// The frame's camera, for programs that build their own rays (the convention of
// include/rtwave/camera.h): the primary ray through image point (sx, sy) in [-1, 1]^2 (+y up) has
// direction normalize(forward + right * sx * tanHalfFov * aspect + up * sy * tanHalfFov). `up` is
// the orthonormal up (cross(right, forward)); lensRadius is half the aperture (0: a pinhole).
struct RtCamera {
  eye: vec3f,
  forward: vec3f,
  right: vec3f,
  up: vec3f,
  tanHalfFov: f32,
  aspect: f32,
  lensRadius: f32,
  focusDistance: f32,
}

fn rtCamera() -> RtCamera {
  return RtCamera(rtParams.cameraEye, rtParams.cameraForward, rtParams.cameraRight, rtParams.cameraUp,
                  rtParams.cameraTanHalfFov, rtParams.cameraAspect, rtParams.cameraLensRadius, rtParams.cameraFocusDistance);
}

// The camera ray of the current pixel, offset by `jitter` in [0, 1)^2 ((0.5, 0.5) is the centre):
// the convention of include/rtwave/camera.h.
fn rtCameraRay(jitter: vec2f) -> RtRayDesc {
  let id = rtLaunchId();
  let size = vec2f(rtParams.launchSize);
  let sx = 2.0 * (f32(id.x) + jitter.x) / size.x - 1.0;
  let sy = 1.0 - 2.0 * (f32(id.y) + jitter.y) / size.y;
  let t = rtParams.cameraTanHalfFov;
  let d = normalize(rtParams.cameraForward + rtParams.cameraRight * (sx * t * rtParams.cameraAspect) +
                    rtParams.cameraUp * (sy * t));
  return rtRay(rtParams.cameraEye, d);
}

// The camera ray of the current pixel through a thin lens: `lens` in [0, 1)^2 picks the point of the
// lens disc (uniform by area) the ray starts from; it still passes through the point where the pinhole
// ray of `jitter` meets the plane of focus (include/rtwave/camera.h). The pinhole ray without aperture.
fn rtCameraRayLens(jitter: vec2f, lens: vec2f) -> RtRayDesc {
  let pinhole = rtCameraRay(jitter);
  if (rtParams.cameraLensRadius <= 0.0) {
    return pinhole;
  }
  let focus = pinhole.origin + pinhole.direction * (rtParams.cameraFocusDistance / dot(pinhole.direction, rtParams.cameraForward));
  let r = rtParams.cameraLensRadius * sqrt(lens.x);
  let phi = 6.2831853 * lens.y;
  let origin = rtParams.cameraEye + rtParams.cameraRight * (r * cos(phi)) + rtParams.cameraUp * (r * sin(phi));
  return rtRay(origin, normalize(focus - origin));
}

// Adds a 96-bit two's-complement value (w.x lowest) to the three words at `word`. Each add carries its
// own overflow into the next word, so concurrent adds sum exactly (mod 2^96) in any order.
fn rtAtomicAdd96(word: u32, w: vec3u) {
  let old0 = atomicAdd(&rtFrame[word], w.x);
  let carry0 = select(0u, 1u, old0 > 0xFFFFFFFFu - w.x);
  let add1 = w.y + carry0;
  var add2 = w.z + select(0u, 1u, carry0 == 1u && add1 == 0u);  // w.y + carry wrapped around
  if (add1 != 0u) {
    let old1 = atomicAdd(&rtFrame[word + 1u], add1);
    add2 += select(0u, 1u, old1 > 0xFFFFFFFFu - add1);
  }
  if (add2 != 0u) {
    atomicAdd(&rtFrame[word + 2u], add2);
  }
}

// v (finite, |v| <= RT_MAX_ACCUMULATE) as 96-bit fixed point, rounded to the nearest 2^-24.
fn rtToFixed(v: f32) -> vec3u {
  let x = round(abs(v) * RT_FIXED_SCALE);         // an integer below 2^64, exactly
  let hiF = floor(x / 4294967296.0);
  let lo = u32(x - hiF * 4294967296.0);            // exact: x's low bits, fewer than 24 significant
  let hi = u32(hiF);
  if (v >= 0.0) {
    return vec3u(lo, hi, 0u);
  }
  let nlo = ~lo + 1u;
  let nhi = ~hi + select(0u, 1u, lo == 0u);
  let ntop = 0xFFFFFFFFu + select(0u, 1u, lo == 0u && hi == 0u);
  return vec3u(nlo, nhi, ntop);
}

// `hi` shifted left by `s` (0..31) with the top bits of `lo` filling in.
fn rtFunnelShift(hi: u32, lo: u32, s: u32) -> u32 {
  return select((hi << s) | (lo >> (32u - s)), hi, s == 0u);
}

// A 96-bit fixed-point value as the nearest f32: the top 32 significant bits, with a sticky bit for
// the rest so that the conversion rounds once.
fn rtFixedToF32(w: vec3u) -> f32 {
  let negative = (w.z >> 31u) != 0u;
  var a = w;
  if (negative) {
    a = ~a;
    a.x += 1u;
    if (a.x == 0u) {
      a.y += 1u;
      if (a.y == 0u) {
        a.z += 1u;
      }
    }
  }
  var m = a.x;
  var e = -24;
  if (a.z != 0u) {
    let s = countLeadingZeros(a.z);
    let rest = (a.y << s) | a.x;  // the bits below the 32 taken
    m = rtFunnelShift(a.z, a.y, s) | select(0u, 1u, rest != 0u);
    e = 40 - i32(s);
  } else if (a.y != 0u) {
    let s = countLeadingZeros(a.y);
    m = rtFunnelShift(a.y, a.x, s) | select(0u, 1u, (a.x << s) != 0u);
    e = 8 - i32(s);
  }
  let f = ldexp(f32(m), e);
  return select(f, -f, negative);
}

// Adds radiance to the current pixel, exactly: integer atomics in 96-bit fixed point (steps of 2^-24,
// |value| <= RT_MAX_ACCUMULATE = 2^40 - 2^16 per call and channel, NaN counted as 0; a pixel holds
// sums up to 2^71). WGSL has no float atomics, and integer sums do not depend on the order in which
// a pixel's rays arrive, so frames are bit-identical run to run.
fn rtAccumulate(radiance: vec3f) {
  let base = (rtPixel - rtParams.tileFirst) * RT_FRAME_WORDS;
  // The firefly clamp (an option): the contribution scaled down, hue kept, so that no channel passes it.
  let largest = max(radiance.x, max(radiance.y, radiance.z));
  let scale = select(1.0, rtParams.fireflyClamp / largest, rtParams.fireflyClamp > 0.0 && largest > rtParams.fireflyClamp);
  for (var c = 0u; c < 3u; c++) {
    let v = radiance[c] * scale;
    let finite = clamp(select(0.0, v, v == v), -RT_MAX_ACCUMULATE, RT_MAX_ACCUMULATE);
    if (finite != 0.0) {
      rtAtomicAdd96(base + 3u * c, rtToFixed(finite));
    }
  }
}

// ---- hits, materials, textures ----

// Everything a closest-hit shader gets about its hit, in world space.
struct RtHit {
  t: f32,
  instance: u32,
  primitive: u32,      // triangle index in its mesh
  customIndex: u32,
  mesh: u32,
  material: u32,
  barycentrics: vec2f, // weights of vertices 1 and 2
  position: vec3f,
  frontFace: bool,     // the ray meets the side the triangle's winding faces
  geometricNormal: vec3f, // unit, the winding's side
  normal: vec3f,          // unit, interpolated (the geometric normal without vertex normals)
  uv: vec2f,              // interpolated TEXCOORD_0 (the barycentrics without UVs)
  rayOrigin: vec3f,
  rayDirection: vec3f,
  rayFlags: u32,
  color: vec4f,           // interpolated COLOR_0 (white without vertex colours)
  // The hit moved onto the smooth surface the vertex normals describe (Hanika 2021, "Hacking the
  // shadow terminator"): the origin for secondary rays, so that coarse smooth meshes do not shadow
  // themselves in steps. `position` without vertex normals.
  smoothPosition: vec3f,
  tangent: vec4f,         // unit, world space, along increasing u; w: the sign of the bitangent. Zero
                          // without tangents (a mesh with no normal-mapped material)
}

// Normal transform: the transpose of world-to-object's 3x3 part.
fn rtNormalToWorld(w2o: mat3x4f, n: vec3f) -> vec3f {
  return normalize(vec3f(w2o[0].x * n.x + w2o[1].x * n.y + w2o[2].x * n.z,
                         w2o[0].y * n.x + w2o[1].y * n.y + w2o[2].y * n.z,
                         w2o[0].z * n.x + w2o[1].z * n.y + w2o[2].z * n.z));
}

fn rtMakeHit(ray: RtRayState) -> RtHit {
  let info = rtInstanceInfo(ray.hitInstance);
  let mesh = info.y;
  let m = rtScene.meshWord + mesh * RT_MESH_WORDS;
  let hasNormals = rtMeshHas(m, RT_MESH_HAS_NORMALS);
  let hasUvs = rtMeshHas(m, RT_MESH_HAS_UVS);
  let triangleBase = rtSceneData[m + 4u];
  let tri = ray.hitPrimitive;
  let i = rtTriangleVertices(m, tri);
  let w = vec3f(1.0 - ray.hitB1 - ray.hitB2, ray.hitB1, ray.hitB2);
  var p0 = rtWordVec3(rtScene.positionWord + 3u * i.x);
  var p1 = rtWordVec3(rtScene.positionWord + 3u * i.y);
  var p2 = rtWordVec3(rtScene.positionWord + 3u * i.z);
  // Where the ray met moving geometry: its transform and vertices at the ray's time.
  let u = rtRayFraction(ray);
  if ((info.w & RT_INSTANCE_DEFORMING) != 0u) {
    p0 = rtVertexAt(i.x, p0, u);
    p1 = rtVertexAt(i.y, p1, u);
    p2 = rtVertexAt(i.z, p2, u);
  }
  let o2w = rtObjectToWorldAt(ray.hitInstance, u);
  var w2o = rtWorldToObject(ray.hitInstance);
  if ((info.w & RT_INSTANCE_MOVING) != 0u) {
    w2o = rtInverseAffine(o2w);
  }
  let ng = rtNormalToWorld(w2o, cross(p1 - p0, p2 - p0));
  var n = ng;
  let pObject = w.x * p0 + w.y * p1 + w.z * p2;
  var smoothObject = pObject;
  if (hasNormals) {
    let n0 = rtVertexNormal(m, i.x);
    let n1 = rtVertexNormal(m, i.y);
    let n2 = rtVertexNormal(m, i.z);
    let nObject = w.x * n0 + w.y * n1 + w.z * n2;
    n = rtNormalToWorld(w2o, nObject);
    // Vertex normals turned towards the side the ray arrives from; each pulls the point out of the
    // tangent plane at its vertex by as much as the point lies below it.
    let side = select(-1.0, 1.0, dot(n, ray.direction) < 0.0);
    let s0 = normalize(n0) * side;
    let s1 = normalize(n1) * side;
    let s2 = normalize(n2) * side;
    smoothObject = pObject - w.x * min(0.0, dot(pObject - p0, s0)) * s0 - w.y * min(0.0, dot(pObject - p1, s1)) * s1 -
                   w.z * min(0.0, dot(pObject - p2, s2)) * s2;
  }
  var uv = vec2f(ray.hitB1, ray.hitB2);
  if (hasUvs) {
    uv = w.x * rtVertexUv(m, i.x) + w.y * rtVertexUv(m, i.y) + w.z * rtVertexUv(m, i.z);
  }
  var tangent = vec4f(0.0);
  if (rtMeshHas(m, RT_MESH_HAS_TANGENTS)) {
    let t0 = rtVertexTangent(m, i.x);
    let tw = rtTransformVector(o2w, w.x * t0.xyz + w.y * rtVertexTangent(m, i.y).xyz + w.z * rtVertexTangent(m, i.z).xyz);
    if (dot(tw, tw) > 0.0) {
      tangent = vec4f(normalize(tw), select(-1.0, 1.0, t0.w >= 0.0));
    }
  }
  var color = vec4f(1.0);
  if (rtMeshHas(m, RT_MESH_HAS_COLORS)) {
    color = w.x * rtVertexColor(m, i.x) + w.y * rtVertexColor(m, i.y) + w.z * rtVertexColor(m, i.z);
  }
  let material = rtSceneData[rtScene.triangleMaterialWord + triangleBase + tri];
  let position = ray.origin + ray.direction * ray.hitT;
  var smoothPosition = position;
  if (hasNormals) {
    // The offset in world space added to the traced position (exact on the surface up to rounding).
    smoothPosition = position + rtTransformVector(o2w, smoothObject - pObject);
  }
  return RtHit(ray.hitT, ray.hitInstance, tri, info.z, mesh, material, vec2f(ray.hitB1, ray.hitB2), position,
               dot(ng, ray.direction) < 0.0, ng, n, uv, ray.origin, ray.direction, ray.flags, color, smoothPosition,
               tangent);
}

// The material's base colour at the hit: factor x texture (mip 0, transformed UV) x vertex colour.
fn rtBaseColor(hit: RtHit) -> vec4f {
  let m = rtMaterial(hit.material);
  return m.baseColorFactor * rtMaterialTexture(hit.material, RT_BASE_COLOR_TEXTURE, hit.uv) * hit.color;
}

// The shading normal at the hit with the material's normal map applied (tangent space: x along the
// tangent, y along the bitangent cross(n, t) * w, z along the interpolated normal; x and y scaled by
// normalScale): hit.normal when the material has no normal map or the mesh no tangents. Unit, on the
// side of the winding like hit.normal.
fn rtShadingNormal(hit: RtHit) -> vec3f {
  return rtMappedNormal(hit, RT_NORMAL_TEXTURE, rtMaterial(hit.material).normalScale);
}

// hit.normal perturbed by the tangent-space normal map in texture `slot` of the hit's material, its
// x and y scaled by `scale` (rtShadingNormal's rule; KHR_materials_clearcoat's normal uses it too).
fn rtMappedNormal(hit: RtHit, slot: u32, scale: f32) -> vec3f {
  if (!rtMaterialHasTexture(hit.material, slot) || hit.tangent.w == 0.0) {
    return hit.normal;
  }
  let texel = rtMaterialTexture(hit.material, slot, hit.uv).xyz * 2.0 - 1.0;
  let local = vec3f(texel.xy * scale, texel.z);
  let t = normalize(hit.tangent.xyz - hit.normal * dot(hit.normal, hit.tangent.xyz));
  let b = cross(hit.normal, t) * hit.tangent.w;
  let n = t * local.x + b * local.y + hit.normal * local.z;
  return select(hit.normal, normalize(n), dot(n, n) > 0.0);
}

// A ray origin just off the surface at `p`, on the side `n` (the geometric normal, turned to the side
// the new ray leaves by) points to: a few float ulps away, in integer steps far from the origin and a
// fixed step near it (Waechter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection",
// Ray Tracing Gems, 2019). No acne, and thin walls are not crossed.
fn rtOffsetRayOrigin(p: vec3f, n: vec3f) -> vec3f {
  let steps = vec3i(256.0 * n);
  let moved = bitcast<vec3f>(bitcast<vec3i>(p) + select(steps, -steps, p < vec3f(0.0)));
  return select(moved, p + n * (1.0 / 65536.0), abs(p) < vec3f(1.0 / 32.0));
}

fn rtSunDirection() -> vec3f {
  return rtScene.sunDirection;
}

// The sun's irradiance; zero when the scene has no sun (--sun off).
fn rtSunColor() -> vec3f {
  return select(vec3f(0.0), rtScene.sunColor, rtScene.sunEnabled != 0u);
}

fn rtAmbient() -> vec3f {
  return rtScene.ambient;
}

// ---- entry points ----

fn rtThreadIndex(gid: vec3u, groups: vec3u) -> u32 {
  return gid.x + gid.y * groups.x * RT_GROUP_SIZE;
}

// A ray's time travels in its mask word's upper half, as its shutter position in 1/65535ths.
fn rtPackMask(ray: RtRayDesc) -> u32 {
  return (ray.mask & 0xFFu) | (u32(round(rtShutterFraction(ray.time) * 65535.0)) << 16u);
}

fn rtRayFraction(ray: RtRayState) -> f32 {
  return f32(ray.mask >> 16u) / 65535.0;
}

fn rtRayTime(ray: RtRayState) -> f32 {
  return mix(rtScene.shutterOpen, rtScene.shutterClose, rtRayFraction(ray));
}

fn rtDescOf(ray: RtRayState) -> RtRayDesc {
  return RtRayDesc(ray.origin, ray.tMin, ray.direction, ray.tMax, ray.flags, ray.mask & 0xFFu, rtRayTime(ray));
}

// Raygen's time for the current pixel and sample: uniform over the shutter (a hash of both).
fn rtSampleShutter() {
  var h = (rtPixel * 0x9E3779B9u) ^ (rtParams.sampleIndex * 0x85EBCA6Bu + 0x27D4EB2Du);
  h = (h ^ (h >> 16u)) * 0x7FEB352Du;
  h = (h ^ (h >> 15u)) * 0x846CA68Bu;
  h = h ^ (h >> 16u);
  rtCurrentTime = mix(rtScene.shutterOpen, rtScene.shutterClose, f32(h >> 8u) / 16777216.0);
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtResolve(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtParams.tilePixels) {
    return;
  }
  rtPixel = rtParams.tileFirst + i;
  let base = i * RT_FRAME_WORDS;
  var sum: vec3f;
  for (var c = 0u; c < 3u; c++) {
    let w = base + 3u * c;
    sum[c] = rtFixedToF32(vec3u(atomicLoad(&rtFrame[w]), atomicLoad(&rtFrame[w + 1u]), atomicLoad(&rtFrame[w + 2u])));
  }
  // A frame adds one sample to each pixel: what the luminance of its sums gained since the last
  // resolve is that sample's.
  let m = base + RT_FRAME_MOMENT_WORD;
  let luminance = rtLuminance(sum);
  let gained = luminance - bitcast<f32>(atomicLoad(&rtFrame[m]));
  let squares = bitcast<f32>(atomicLoad(&rtFrame[m + 1u])) + gained * gained;
  let n = f32(max(rtParams.samples, 1u));
  let variance = select(-1.0, max(squares - luminance * luminance / n, 0.0) / (n * (n - 1.0)), rtParams.samples >= 2u);
  atomicStore(&rtFrame[m], bitcast<u32>(luminance));
  atomicStore(&rtFrame[m + 1u], bitcast<u32>(squares));
  atomicStore(&rtFrame[m + 2u], bitcast<u32>(variance));
  let out = resolve(sum / n, rtLaunchId());
  for (var c = 0u; c < 4u; c++) {
    atomicStore(&rtFrame[base + RT_FRAME_OUTPUT_WORD + c], bitcast<u32>(out[c]));
  }
}

// Writes arrayLength(&rtPayloads) to rtCounters[0]: the host derives the Payload stride from it.
@compute @workgroup_size(1)
fn rtProbePayloadStride() {
  atomicStore(&rtCounters[0], arrayLength(&rtPayloads));
}
