// What every user stage can call, and the kernels both execution modes share (RESOLVE, the payload
// probe): parameters, ray state bindings, the camera, exact accumulation, hits, materials, textures
// and lights. Appended after the user's code together with rt_scene.wgsl and one of wavefront.wgsl
// (the wavefront pipeline) or megakernel.wgsl (the single-kernel comparison).

const RT_GROUP_SIZE: u32 = 64u;
const RT_FIXED_SCALE: f32 = 65536.0;       // radiance is accumulated in 48.16 fixed point
const RT_FRAME_WORDS: u32 = 10u;           // per pixel: R, G, B as (lo, hi) pairs, then RGBA output
const RT_MAX_ACCUMULATE: f32 = 32767.0;    // largest |radiance| one rtAccumulate adds per channel

// Counter words (rtCounters).
const RT_COUNT_A: u32 = 0u;
const RT_COUNT_B: u32 = 1u;
const RT_OVERFLOWED: u32 = 2u;     // rays that found their buffer full: counted, not traced
const RT_EMITTED_PRIMARY: u32 = 3u;
const RT_EMITTED_SECONDARY: u32 = 4u;
const RT_EMITTED_SHADOW: u32 = 5u;
const RT_PAST_MAX_DEPTH: u32 = 6u; // rays emitted in the last round, which no round traces
const RT_TRACED: u32 = 7u;

// Mirrors WavefrontParams in src/trace/wavefront.h.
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
  _pad0: u32,
  _pad1: u32,
  cameraEye: vec3f,
  cameraTanHalfFov: f32,
  cameraForward: vec3f,
  cameraAspect: f32,
  cameraRight: vec3f,
  _pad2: f32,
  cameraUp: vec3f,
  _pad3: f32,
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

// Adds a 64-bit two's-complement value to the (lo, hi) word pair at `word`; each add carries its own
// overflow into hi, so concurrent adds sum exactly.
fn rtAtomicAdd64(word: u32, value: i32) {
  let lo = bitcast<u32>(value);
  let old = atomicAdd(&rtFrame[word], lo);
  let carry = select(0u, 1u, old > 0xFFFFFFFFu - lo);
  let hi = select(0u, 0xFFFFFFFFu, value < 0) + carry;
  if (hi != 0u) {
    atomicAdd(&rtFrame[word + 1u], hi);
  }
}

// Adds radiance to the current pixel. Integer atomics in fixed point (2^-16 steps, |value| <= 32767
// per call and channel): WGSL has no float atomics, and integer sums are exact and independent of the
// order in which rays of one pixel arrive, so frames are bit-identical run to run.
fn rtAccumulate(radiance: vec3f) {
  let base = (rtPixel - rtParams.tileFirst) * RT_FRAME_WORDS;
  for (var c = 0u; c < 3u; c++) {
    let v = radiance[c];
    let finite = select(0.0, v, v == v);
    let fixed = i32(round(clamp(finite, -RT_MAX_ACCUMULATE, RT_MAX_ACCUMULATE) * RT_FIXED_SCALE));
    if (fixed != 0) {
      rtAtomicAdd64(base + 2u * c, fixed);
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
}

struct RtMaterial {
  baseColorFactor: vec4f,
  emissive: vec3f,
  baseColorTexture: i32,  // -1: none
  twoSided: bool,
  alphaMode: u32,         // 0 opaque, 1 mask, 2 blend
  alphaCutoff: f32,
}

fn rtWordF(word: u32) -> f32 {
  return bitcast<f32>(rtSceneData[word]);
}

fn rtWordVec3(word: u32) -> vec3f {
  return vec3f(rtWordF(word), rtWordF(word + 1u), rtWordF(word + 2u));
}

fn rtMaterial(id: u32) -> RtMaterial {
  let w = rtScene.materialWord + min(id, rtScene.materialCount - 1u) * RT_MATERIAL_WORDS;
  let flags = rtSceneData[w + 8u];
  return RtMaterial(vec4f(rtWordF(w), rtWordF(w + 1u), rtWordF(w + 2u), rtWordF(w + 3u)), rtWordVec3(w + 4u),
                    bitcast<i32>(rtSceneData[w + 7u]), (flags & 1u) != 0u, flags >> 1u, rtWordF(w + 9u));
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
  let indexBase = rtSceneData[m];
  let vertexBase = rtSceneData[m + 1u];
  let hasNormals = rtSceneData[m + 2u] != 0u;
  let hasUvs = rtSceneData[m + 3u] != 0u;
  let triangleBase = rtSceneData[m + 4u];
  let tri = ray.hitPrimitive;
  let i = vec3u(rtSceneData[rtScene.indexWord + indexBase + 3u * tri],
                rtSceneData[rtScene.indexWord + indexBase + 3u * tri + 1u],
                rtSceneData[rtScene.indexWord + indexBase + 3u * tri + 2u]) + vec3u(vertexBase);
  let w = vec3f(1.0 - ray.hitB1 - ray.hitB2, ray.hitB1, ray.hitB2);
  let p0 = rtWordVec3(rtScene.positionWord + 3u * i.x);
  let p1 = rtWordVec3(rtScene.positionWord + 3u * i.y);
  let p2 = rtWordVec3(rtScene.positionWord + 3u * i.z);
  let w2o = rtWorldToObject(ray.hitInstance);
  let ng = rtNormalToWorld(w2o, cross(p1 - p0, p2 - p0));
  var n = ng;
  if (hasNormals) {
    n = rtNormalToWorld(w2o, w.x * rtWordVec3(rtScene.normalWord + 3u * i.x) + w.y * rtWordVec3(rtScene.normalWord + 3u * i.y) +
                                 w.z * rtWordVec3(rtScene.normalWord + 3u * i.z));
  }
  var uv = vec2f(ray.hitB1, ray.hitB2);
  if (hasUvs) {
    let uv0 = vec2f(rtWordF(rtScene.uvWord + 2u * i.x), rtWordF(rtScene.uvWord + 2u * i.x + 1u));
    let uv1 = vec2f(rtWordF(rtScene.uvWord + 2u * i.y), rtWordF(rtScene.uvWord + 2u * i.y + 1u));
    let uv2 = vec2f(rtWordF(rtScene.uvWord + 2u * i.z), rtWordF(rtScene.uvWord + 2u * i.z + 1u));
    uv = w.x * uv0 + w.y * uv1 + w.z * uv2;
  }
  let material = rtSceneData[rtScene.triangleMaterialWord + triangleBase + tri];
  return RtHit(ray.hitT, ray.hitInstance, tri, info.z, mesh, material, vec2f(ray.hitB1, ray.hitB2),
               ray.origin + ray.direction * ray.hitT, dot(ng, ray.direction) < 0.0, ng, n, uv, ray.origin,
               ray.direction, ray.flags);
}

fn rtSrgbToLinear(c: vec3f) -> vec3f {
  return select(pow((c + 0.055) / 1.055, vec3f(2.4)), c / 12.92, c <= vec3f(0.04045));
}

fn rtTexel(texelWord: u32, width: u32, x: u32, y: u32) -> vec4f {
  return unpack4x8unorm(rtSceneData[rtScene.texelWord + texelWord + y * width + x]);
}

// Bilinear sample of mip level `level` (clamped) of texture `texture`, repeating; sRGB textures are
// decoded to linear. Returns white for a missing texture.
fn rtSampleTexture(texture: i32, uv: vec2f, level: u32) -> vec4f {
  if (texture < 0 || u32(texture) >= rtScene.textureCount) {
    return vec4f(1.0);
  }
  let rec = rtScene.textureWord + u32(texture) * RT_TEXTURE_WORDS;
  let mips = rtSceneData[rec + 2u];
  if (mips == 0u) {
    return vec4f(1.0);
  }
  let mip = min(level, mips - 1u);
  let width = max(rtSceneData[rec] >> mip, 1u);
  let height = max(rtSceneData[rec + 1u] >> mip, 1u);
  let texels = rtSceneData[rec + 4u + mip];
  let p = fract(uv) * vec2f(f32(width), f32(height)) - 0.5;
  let f = fract(p);
  let x0 = (i32(floor(p.x)) + i32(width)) % i32(width);
  let y0 = (i32(floor(p.y)) + i32(height)) % i32(height);
  let x1 = (x0 + 1) % i32(width);
  let y1 = (y0 + 1) % i32(height);
  let a = mix(rtTexel(texels, width, u32(x0), u32(y0)), rtTexel(texels, width, u32(x1), u32(y0)), f.x);
  let b = mix(rtTexel(texels, width, u32(x0), u32(y1)), rtTexel(texels, width, u32(x1), u32(y1)), f.x);
  var c = mix(a, b, f.y);
  if (rtSceneData[rec + 3u] != 0u) {
    c = vec4f(rtSrgbToLinear(c.rgb), c.a);
  }
  return c;
}

// The material's base colour at the hit: factor times texture (mip 0).
fn rtBaseColor(hit: RtHit) -> vec4f {
  let m = rtMaterial(hit.material);
  return m.baseColorFactor * rtSampleTexture(m.baseColorTexture, hit.uv, 0u);
}

fn rtSunDirection() -> vec3f {
  return rtScene.sunDirection;
}

fn rtSunColor() -> vec3f {
  return rtScene.sunColor;
}

fn rtAmbient() -> vec3f {
  return rtScene.ambient;
}

// ---- entry points ----

fn rtThreadIndex(gid: vec3u, groups: vec3u) -> u32 {
  return gid.x + gid.y * groups.x * RT_GROUP_SIZE;
}

fn rtDescOf(ray: RtRayState) -> RtRayDesc {
  return RtRayDesc(ray.origin, ray.tMin, ray.direction, ray.tMax, ray.flags, ray.mask);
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
    // (hi * 2^32 + lo) / 2^16 = (hi * 2^16 + lo / 2^16) + (lo % 2^16) / 2^16: the whole part in
    // integers, so the sum is rounded to f32 once (exact while |sum| < 2^24 and below 2^31 in all).
    let lo = atomicLoad(&rtFrame[base + 2u * c]);
    let hi = bitcast<i32>(atomicLoad(&rtFrame[base + 2u * c + 1u]));
    let whole = hi * 65536 + i32(lo >> 16u);
    sum[c] = f32(whole) + f32(lo & 0xFFFFu) / RT_FIXED_SCALE;
  }
  let out = resolve(sum / f32(max(rtParams.samples, 1u)), rtLaunchId());
  for (var c = 0u; c < 4u; c++) {
    atomicStore(&rtFrame[base + 6u + c], bitcast<u32>(out[c]));
  }
}

// Writes arrayLength(&rtPayloads) to rtCounters[0]: the host derives the Payload stride from it.
@compute @workgroup_size(1)
fn rtProbePayloadStride() {
  atomicStore(&rtCounters[0], arrayLength(&rtPayloads));
}
