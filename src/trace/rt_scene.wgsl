// rtwave's scene (bind group 1) and its traversal: TLAS -> BLAS, ordered nearest child first, with
// the watertight triangle test and alpha testing (rt_materials.wgsl). The same expressions, in the
// same order, as src/cpu/intersect.h and src/cpu/reference_tracer.cpp, so GPU and CPU agree up to the
// rounding the tests state.
// Names starting with "rt" are rtwave's; user code must not declare them.

// Set to false for the unordered traversal (children in stored order): the same hits, more work.
override RT_ORDERED: bool = true;

const RT_FAR: f32 = 3.0e38;           // "no hit" distance; ray tMax values are clamped to it
const RT_BOX_WIDEN: f32 = 1.0000003576; // 1 + 2 gamma(3), see kBoxWiden
const RT_NO_HIT: u32 = 0xFFFFFFFFu;
const RT_WIDE_EMPTY: u32 = 0xFFu;     // kWideEmpty
const RT_STACK: u32 = 64u;            // entries of the TLAS and the BLAS stacks (kMaxBlasDepth; tlas.h)
const RT_INSTANCE_ROWS: u32 = 7u;
const RT_MESH_WORDS: u32 = 12u;
const RT_MATERIAL_WORDS: u32 = 192u;  // kMaterialRecordWords
const RT_TEXTURE_WORDS: u32 = 20u;

// Mirrors GpuSceneInfo in include/rtwave/trace/gpu_scene.h.
struct RtSceneInfo {
  instanceCount: u32,
  tlasPaddedCount: u32,
  tlasDepth: u32,
  tlasWideRow: u32,   // the widened TLAS, root first (tlas.h)
  instanceRow: u32,
  meshWord: u32,
  indexWord: u32,
  normalWord: u32,
  uvWord: u32,
  triangleMaterialWord: u32,
  materialWord: u32,
  textureWord: u32,
  texelWord: u32,
  materialCount: u32,
  textureCount: u32,
  positionWord: u32,
  colorWord: u32,
  envWidth: u32,            // 0: a uniform environment (envColor)
  envHeight: u32,
  envTexelWord: u32,
  envMarginalWord: u32,
  envConditionalWord: u32,
  lightCount: u32,          // emissive triangles
  lightWord: u32,
  lightCdfWord: u32,
  lightTotalPower: f32,
  sunCosHalfAngle: f32,
  pad0: u32,                // where GpuSceneInfo spells out the vec3f alignment
  sunDirection: vec3f,      // towards the sun, normalized
  sunEnabled: u32,
  sunColor: vec3f,          // irradiance on a surface facing the sun
  envIntensity: f32,
  ambient: vec3f,           // the environment's mean radiance
  punctualCount: u32,       // KHR_lights_punctual lights
  envColor: vec3f,
  punctualWord: u32,
  tangentWord: u32,
  albedoTableWord: u32,     // src/materials/albedo_tables.h
  shutterOpen: f32,         // scene seconds; == shutterClose: no motion blur
  shutterClose: f32,
  motionInstanceRow: u32,   // moving instances' open-key objectToWorld, 3 rows each
  motionPositionWord: u32,  // deforming vertices' open-key positions (as positionWord)
  lightTreeWord: u32,       // the emissive triangles' light tree (RT_NO_LIGHT_TREE: none)
  lightTrailWord: u32,      // each emissive triangle's path from its root
  lightSelectWord: u32,     // the CDF over the kinds of light, then the punctual lights' (rt_lights.wgsl)
}

const RT_INSTANCE_MOVING: u32 = 512u;      // kInstanceMoving
const RT_INSTANCE_DEFORMING: u32 = 1024u;  // kInstanceDeforming

@group(1) @binding(0) var<uniform> rtScene: RtSceneInfo;
@group(1) @binding(1) var<storage, read> rtAccel: array<vec4u>;
@group(1) @binding(2) var<storage, read> rtBlas: array<vec4u>;  // BLAS records, 3 rows each (BlasNode, BvhTriangle)
@group(1) @binding(3) var<storage, read> rtSceneData: array<u32>;

// A ray to trace. t is measured in units of |direction|; hits count in (tMin, tMax].
struct RtRayDesc {
  origin: vec3f,
  tMin: f32,
  direction: vec3f,
  tMax: f32,
  flags: u32,  // RT_FLAG_* and, in bits 8..15, a user ray type
  mask: u32,   // instances whose mask shares no bit are skipped (bits 0..7)
  time: f32,   // scene seconds: where moving geometry is met (SPEC §9), within the frame's shutter
}

// The time rtRay gives: in raygen a time of the frame's shutter, drawn per pixel and sample; in
// closesthit and miss the time of the ray they run for, which the rays they emit inherit.
var<private> rtCurrentTime: f32;

const RT_FLAG_TERMINATE_ON_FIRST_HIT: u32 = 1u;  // any hit is enough (shadow rays)
const RT_FLAG_SKIP_CLOSEST_HIT: u32 = 2u;        // SHADE runs only miss for this ray

// A ray with the defaults: from tMin = 0 to RT_FAR, every instance, no flags.
fn rtRay(origin: vec3f, direction: vec3f) -> RtRayDesc {
  return RtRayDesc(origin, 0.0, direction, RT_FAR, 0u, 0xFFu, rtCurrentTime);
}

// What a traversal found. instance == RT_NO_HIT for a miss.
struct RtHitRecord {
  t: f32,
  instance: u32,
  primitive: u32,  // the triangle's index in its mesh
  b1: f32,         // barycentric weight of vertex 1
  b2: f32,         // barycentric weight of vertex 2
}

fn rtMissRecord(tMax: f32) -> RtHitRecord {
  return RtHitRecord(tMax, RT_NO_HIT, RT_NO_HIT, 0.0, 0.0);
}

// Nearer, or as near with a lower (instance, primitive): the order-independent tie rule of beats().
fn rtBeats(t: f32, instance: u32, primitive: u32, best: RtHitRecord) -> bool {
  if (t != best.t) {
    return t < best.t;
  }
  if (instance != best.instance) {
    return instance < best.instance;
  }
  return primitive < best.primitive;
}

// Reciprocal direction with zero components replaced by a tiny value of the same sign.
fn rtSafeInverse(d: vec3f) -> vec3f {
  let tiny = bitcast<vec3f>((bitcast<vec3u>(d) & vec3u(0x80000000u)) | vec3u(bitcast<u32>(1e-30f)));
  return 1.0 / select(tiny, d, abs(d) > vec3f(1e-30));
}

// Woop, Benthin, Wald 2013 watertight test; the ray's permutation and shear are prepared once.
struct RtTriangleRay {
  o: vec3f,
  kx: u32,
  ky: u32,
  kz: u32,
  s: vec3f,  // sx, sy, sz
}

fn rtPrepareTriangleRay(o: vec3f, d: vec3f) -> RtTriangleRay {
  let a = abs(d);
  var kz = 2u;
  if (a.x > a.y) {
    if (a.x > a.z) {
      kz = 0u;
    }
  } else if (a.y > a.z) {
    kz = 1u;
  }
  var kx = (kz + 1u) % 3u;
  var ky = (kx + 1u) % 3u;
  if (d[kz] < 0.0) {
    let t = kx;
    kx = ky;
    ky = t;
  }
  return RtTriangleRay(o, kx, ky, kz, vec3f(d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]));
}

struct RtTriangleHit {
  hit: bool,
  t: f32,
  b1: f32,
  b2: f32,
}

fn rtIntersectTriangle(r: RtTriangleRay, row: u32, tMin: f32, tMax: f32) -> RtTriangleHit {
  return rtIntersectVertices(r, bitcast<vec3f>(rtBlas[row].xyz), bitcast<vec3f>(rtBlas[row + 1u].xyz),
                             bitcast<vec3f>(rtBlas[row + 2u].xyz), tMin, tMax);
}

// The shutter position of `time`, in [0, 1] (0 without motion blur).
fn rtShutterFraction(time: f32) -> f32 {
  let span = rtScene.shutterClose - rtScene.shutterOpen;
  return select(0.0, clamp((time - rtScene.shutterOpen) / span, 0.0, 1.0), span > 0.0);
}

// A deforming mesh's vertex at shutter position u: between its open key and its close key (the
// scene's positions, which the BLAS records copy).
fn rtVertexAt(vertex: u32, close: vec3f, u: f32) -> vec3f {
  return mix(rtWordVec3(rtScene.motionPositionWord + 3u * vertex), close, u);
}

// The triangle of BLAS record `row` of a deforming mesh (record `meshRecord`) at shutter position u.
fn rtIntersectTriangleAt(r: RtTriangleRay, row: u32, meshRecord: u32, u: f32, tMin: f32, tMax: f32) -> RtTriangleHit {
  let i = rtTriangleVertices(meshRecord, rtBlas[row].w);
  return rtIntersectVertices(r, rtVertexAt(i.x, bitcast<vec3f>(rtBlas[row].xyz), u),
                             rtVertexAt(i.y, bitcast<vec3f>(rtBlas[row + 1u].xyz), u),
                             rtVertexAt(i.z, bitcast<vec3f>(rtBlas[row + 2u].xyz), u), tMin, tMax);
}

fn rtIntersectVertices(r: RtTriangleRay, p0: vec3f, p1: vec3f, p2: vec3f, tMin: f32, tMax: f32) -> RtTriangleHit {
  let v0 = p0 - r.o;
  let v1 = p1 - r.o;
  let v2 = p2 - r.o;
  let ax = v0[r.kx];
  let ay = v0[r.ky];
  let az = v0[r.kz];
  let bx = v1[r.kx];
  let by = v1[r.ky];
  let bz = v1[r.kz];
  let cx = v2[r.kx];
  let cy = v2[r.ky];
  let cz = v2[r.kz];
  let Ax = ax - r.s.x * az;
  let Ay = ay - r.s.y * az;
  let Bx = bx - r.s.x * bz;
  let By = by - r.s.y * bz;
  let Cx = cx - r.s.x * cz;
  let Cy = cy - r.s.y * cz;
  let U = Cx * By - Cy * Bx;
  let V = Ax * Cy - Ay * Cx;
  let W = Bx * Ay - By * Ax;
  var miss = RtTriangleHit(false, 0.0, 0.0, 0.0);
  if ((U < 0.0 || V < 0.0 || W < 0.0) && (U > 0.0 || V > 0.0 || W > 0.0)) {
    return miss;
  }
  let det = U + V + W;
  if (det == 0.0) {
    return miss;
  }
  // t from the barycentrics: finite wherever U, V, W are (see intersectTriangle, the CPU twin).
  let invDet = 1.0 / det;
  let b0 = U * invDet;
  let b1 = V * invDet;
  let b2 = W * invDet;
  let t = r.s.z * (b0 * az + b1 * bz + b2 * cz);
  if (!(t > tMin && t <= tMax)) {
    return miss;
  }
  return RtTriangleHit(true, t, b1, b2);
}

// The ray in an instance's object space (not renormalised: t carries over).
fn rtWorldToObject(instance: u32) -> mat3x4f {
  let row = rtScene.instanceRow + instance * RT_INSTANCE_ROWS;
  return mat3x4f(bitcast<vec4f>(rtAccel[row + 3u]), bitcast<vec4f>(rtAccel[row + 4u]), bitcast<vec4f>(rtAccel[row + 5u]));
}

fn rtObjectToWorld(instance: u32) -> mat3x4f {
  let row = rtScene.instanceRow + instance * RT_INSTANCE_ROWS;
  return mat3x4f(bitcast<vec4f>(rtAccel[row]), bitcast<vec4f>(rtAccel[row + 1u]), bitcast<vec4f>(rtAccel[row + 2u]));
}

// A moving instance's objectToWorld at shutter position u: between its open key and its close key.
fn rtObjectToWorldAt(instance: u32, u: f32) -> mat3x4f {
  let close = rtObjectToWorld(instance);
  if ((rtInstanceInfo(instance).w & RT_INSTANCE_MOVING) == 0u) {
    return close;
  }
  let row = rtScene.motionInstanceRow + instance * 3u;
  return mat3x4f(mix(bitcast<vec4f>(rtAccel[row]), close[0], u), mix(bitcast<vec4f>(rtAccel[row + 1u]), close[1], u),
                 mix(bitcast<vec4f>(rtAccel[row + 2u]), close[2], u));
}

// The inverse of an affine transform (3x3 part by its adjugate; the caller's is invertible).
fn rtInverseAffine(m: mat3x4f) -> mat3x4f {
  let a = m[0].xyz;
  let b = m[1].xyz;
  let c = m[2].xyz;
  let c0 = cross(b, c);
  let c1 = cross(c, a);
  let c2 = cross(a, b);
  let invDet = 1.0 / dot(a, c0);
  let r0 = vec3f(c0.x, c1.x, c2.x) * invDet;
  let r1 = vec3f(c0.y, c1.y, c2.y) * invDet;
  let r2 = vec3f(c0.z, c1.z, c2.z) * invDet;
  let t = vec3f(m[0].w, m[1].w, m[2].w);
  return mat3x4f(vec4f(r0, -dot(r0, t)), vec4f(r1, -dot(r1, t)), vec4f(r2, -dot(r2, t)));
}

// Its inverse: the stored one for an instance that does not move.
fn rtWorldToObjectAt(instance: u32, u: f32) -> mat3x4f {
  if ((rtInstanceInfo(instance).w & RT_INSTANCE_MOVING) == 0u) {
    return rtWorldToObject(instance);
  }
  return rtInverseAffine(rtObjectToWorldAt(instance, u));
}

// (blasRoot, mesh, customIndex, mask) of an instance; mask holds Instance::mask in bits 0..7 and
// RT_INSTANCE_ALPHA_TESTED.
fn rtInstanceInfo(instance: u32) -> vec4u {
  return rtAccel[rtScene.instanceRow + instance * RT_INSTANCE_ROWS + 6u];
}

fn rtTransformPoint(m: mat3x4f, p: vec3f) -> vec3f {
  return vec3f(m[0].x * p.x + m[0].y * p.y + m[0].z * p.z + m[0].w,
               m[1].x * p.x + m[1].y * p.y + m[1].z * p.z + m[1].w,
               m[2].x * p.x + m[2].y * p.y + m[2].z * p.z + m[2].w);
}

fn rtTransformVector(m: mat3x4f, v: vec3f) -> vec3f {
  return vec3f(m[0].x * v.x + m[0].y * v.y + m[0].z * v.z,
               m[1].x * v.x + m[1].y * v.y + m[1].z * v.z,
               m[2].x * v.x + m[2].y * v.y + m[2].z * v.z);
}

// One wide node, TLAS (BvhWideNode, bvh_layout.h) or BLAS (BlasNode), from its rows 0..2 and the
// reference of each child (`refs`, by slot): each child's grid box decoded and tested side by side
// (lane c of each vec4 is child c; the slab test of intersectBox in cpu/intersect.h, axis by axis in
// the same order: the entry distance, or a miss when tNear > tFar within [tMin, tMax]); the hits
// ordered by their visit keys (rtVisitKeys), or by slot with RT_ORDERED off.
struct RtWideVisit {
  keys: vec4u,      // sorted ascending; a key's low two bits are its slot, misses are RT_KEY_MISS
  children: vec4u,  // by slot: (ref << 4) | meta
  count: u32,
  t: vec4f,         // entry distance of each slot
}

const RT_KEY_MISS: u32 = 0xFFFFFFFFu;

// The visit key of each slot (wideVisitKey in cpu/intersect.h): nearest entry first; ties by slot,
// except for closest-hit queries among boxes the ray starts in, which go by exit distance. Bit 31 is
// clear for a box the ray starts in, bits 2..30 hold the top of the distance mapped to an unsigned
// integer of the same order, bits 0..1 the slot. With RT_ORDERED off, the slot alone.
fn rtOrderedBits(t: vec4f) -> vec4u {
  let bits = select(bitcast<vec4u>(t), vec4u(0u), bitcast<vec4u>(t) == vec4u(0x80000000u));  // -0 as +0
  return select(bits | vec4u(0x80000000u), ~bits, bits >= vec4u(0x80000000u));
}

fn rtVisitKeys(anyHit: bool, tMin: f32, entry: vec4f, exit: vec4f, hit: vec4<bool>) -> vec4u {
  let startsIn = entry <= vec4f(tMin);
  let rank = rtOrderedBits(select(entry, exit, startsIn & vec4<bool>(!anyHit)));
  let ordered = select(vec4u(0x80000000u), vec4u(0u), startsIn) | ((rank >> vec4u(1u)) & vec4u(0x7FFFFFFCu));
  let keys = select(ordered, vec4u(0u), vec4<bool>(!RT_ORDERED)) | vec4u(0u, 1u, 2u, 3u);
  return select(vec4u(RT_KEY_MISS), keys, hit);
}

const RT_META_SHIFTS = vec4u(0u, 8u, 16u, 24u);

fn rtWideMeta(r0: vec4u) -> vec4u {
  return (vec4u(r0.w) >> RT_META_SHIFTS) & vec4u(0xFFu);
}

// The record of each child of a BLAS node (blasChildRecord in bvh_layout.h): its first child's, plus
// the records of the slots before it (one for an inner node, its triangles for a leaf).
fn rtBlasChildRecords(r0: vec4u, r2: vec4u) -> vec4u {
  let childMeta = rtWideMeta(r0);
  let span = select(select(childMeta, vec4u(1u), childMeta == vec4u(0u)), vec4u(0u), childMeta == vec4u(RT_WIDE_EMPTY));
  return vec4u(r2.w) + vec4u(0u, span.x, span.x + span.y, span.x + span.y + span.z);
}

fn rtVisitWide(r0: vec4u, r1: vec4u, r2: vec4u, refs: vec4u, o: vec3f, inv: vec3f, tMin: f32, tMax: f32,
               anyHit: bool) -> RtWideVisit {
  let shifts = RT_META_SHIFTS;
  let childMeta = rtWideMeta(r0);
  // The exponent bytes, and each axis's two leading mantissa bits from the byte after them (wideStep).
  let steps = bitcast<vec3f>((((r2.zzz >> vec3u(0u, 8u, 16u)) & vec3u(0xFFu)) << vec3u(23u)) |
                             (((r2.zzz >> vec3u(24u, 26u, 28u)) & vec3u(3u)) << vec3u(21u)));
  let qloWords = r1.xyz;
  let qhiWords = vec3u(r1.w, r2.x, r2.y);
  var tNear = vec4f(tMin);
  var tFar = vec4f(tMax);
  for (var a = 0u; a < 3u; a++) {
    let qlo = vec4f((vec4u(qloWords[a]) >> shifts) & vec4u(0xFFu));
    let qhi = vec4f((vec4u(qhiWords[a]) >> shifts) & vec4u(0xFFu));
    let origin = bitcast<f32>(r0[a]);
    let lo = origin + qlo * steps[a];
    let hi = origin + qhi * steps[a];
    let positive = inv[a] >= 0.0;
    let nearPlane = select(hi, lo, positive);
    let farPlane = select(lo, hi, positive);
    tNear = max(tNear, (nearPlane - o[a]) * inv[a]);
    tFar = min(tFar, (farPlane - o[a]) * inv[a] * RT_BOX_WIDEN);
  }
  let hit = (tNear <= tFar) & (childMeta != vec4u(RT_WIDE_EMPTY));
  // A network of five compare-exchanges; misses sort last.
  let k = rtVisitKeys(anyHit, tMin, tNear, tFar, hit);
  let a0 = min(k.x, k.y);
  let a1 = max(k.x, k.y);
  let a2 = min(k.z, k.w);
  let a3 = max(k.z, k.w);
  let b0 = min(a0, a2);
  let b2 = max(a0, a2);
  let b1 = min(a1, a3);
  let b3 = max(a1, a3);
  let sorted = vec4u(b0, min(b1, b2), max(b1, b2), b3);
  return RtWideVisit(sorted, (refs << vec4u(4u)) | childMeta, u32(hit.x) + u32(hit.y) + u32(hit.z) + u32(hit.w), tNear);
}

// The child of the i-th hit in visit order.
fn rtVisitChild(v: RtWideVisit, i: u32) -> u32 {
  return v.children[v.keys[i] & 3u];
}

// The traversal stacks: module-scope, so that they are zeroed once per invocation (WGSL zeroes every
// variable), not on every BLAS an instance enters. Traversals never nest, so one pair per level serves
// every call. Entries are children as (ref << 4) | meta or count, and their entry distances.
var<private> rtTlasStackChild: array<u32, RT_STACK>;
var<private> rtTlasStackT: array<f32, RT_STACK>;
var<private> rtBlasStackChild: array<u32, RT_STACK>;
var<private> rtBlasStackT: array<f32, RT_STACK>;

// Pushes a visit's hits after the nearest, farthest first. Constant indices: a loop over a dynamic one
// kept the hit arrays in memory instead of registers. Any-hit queries keep no entry distances: until
// they stop, the closest distance stays tMax, which every pushed entry is within, so no pop is culled.
fn rtPushWide(v: RtWideVisit, anyHit: bool, stackChild: ptr<private, array<u32, RT_STACK>>,
              stackT: ptr<private, array<f32, RT_STACK>>, sp: ptr<function, u32>) {
  if (v.count > 3u && *sp < RT_STACK) {
    (*stackChild)[*sp] = rtVisitChild(v, 3u);
    if (!anyHit) {
      (*stackT)[*sp] = v.t[v.keys[3] & 3u];
    }
    *sp += 1u;
  }
  if (v.count > 2u && *sp < RT_STACK) {
    (*stackChild)[*sp] = rtVisitChild(v, 2u);
    if (!anyHit) {
      (*stackT)[*sp] = v.t[v.keys[2] & 3u];
    }
    *sp += 1u;
  }
  if (v.count > 1u && *sp < RT_STACK) {
    (*stackChild)[*sp] = rtVisitChild(v, 1u);
    if (!anyHit) {
      (*stackT)[*sp] = v.t[v.keys[1] & 3u];
    }
    *sp += 1u;
  }
}

// Traverses one instance's BLAS, tightening `best`. Returns true when an any-hit query may stop.
fn rtTraceInstance(ray: RtRayDesc, instance: u32, anyHit: bool, best: ptr<function, RtHitRecord>) -> bool {
  let info = rtInstanceInfo(instance);
  if ((info.w & ray.mask & 0xFFu) == 0u) {
    return false;
  }
  let alphaTested = (info.w & RT_INSTANCE_ALPHA_TESTED) != 0u;
  // Motion blur: a moving instance's transform and a deforming mesh's vertices at the ray's time.
  let deforming = (info.w & RT_INSTANCE_DEFORMING) != 0u;
  let meshRecord = rtScene.meshWord + info.y * RT_MESH_WORDS;
  var u = 0.0;
  var w2o = rtWorldToObject(instance);
  if ((info.w & (RT_INSTANCE_MOVING | RT_INSTANCE_DEFORMING)) != 0u) {
    u = rtShutterFraction(ray.time);
    w2o = rtWorldToObjectAt(instance, u);
  }
  let o = rtTransformPoint(w2o, ray.origin);
  let d = rtTransformVector(w2o, ray.direction);
  let inv = rtSafeInverse(d);
  let triRay = rtPrepareTriangleRay(o, d);
  // A child as its record << 4 | triangle count: leaves hold at most 15 triangles.
  var sp = 0u;
  var cur = info.x;
  var curCount = 0u;
  loop {
    var descended = false;
    if (curCount > 0u) {
      for (var i = cur; i < cur + curCount; i++) {
        var h: RtTriangleHit;
        if (deforming) {
          h = rtIntersectTriangleAt(triRay, i * 3u, meshRecord, u, ray.tMin, (*best).t);
        } else {
          h = rtIntersectTriangle(triRay, i * 3u, ray.tMin, (*best).t);
        }
        if (h.hit) {
          let primitive = rtBlas[i * 3u].w;
          if (rtBeats(h.t, instance, primitive, *best) &&
              (!alphaTested || rtAlphaAccepts(ray, instance, info.y, primitive, h.b1, h.b2))) {
            *best = RtHitRecord(h.t, instance, primitive, h.b1, h.b2);
            if (anyHit) {
              return true;
            }
          }
        }
      }
    } else {
      let row = cur * 3u;
      let r0 = rtBlas[row];
      let r2 = rtBlas[row + 2u];
      let v = rtVisitWide(r0, rtBlas[row + 1u], r2, rtBlasChildRecords(r0, r2), o, inv, ray.tMin, (*best).t, anyHit);
      if (v.count > 0u) {
        rtPushWide(v, anyHit, &rtBlasStackChild, &rtBlasStackT, &sp);
        cur = rtVisitChild(v, 0u) >> 4u;
        curCount = rtVisitChild(v, 0u) & 15u;
        descended = true;
      }
    }
    if (descended) {
      continue;
    }
    var popped = false;
    while (sp > 0u) {
      sp--;
      if (anyHit || rtBlasStackT[sp] <= (*best).t) {
        cur = rtBlasStackChild[sp] >> 4u;
        curCount = rtBlasStackChild[sp] & 15u;
        popped = true;
        break;
      }
    }
    if (!popped) {
      return false;
    }
  }
  return false;
}

// The closest hit (anyHit = false) or the first found (anyHit = true) along `ray`.
fn rtTraverse(ray: RtRayDesc, anyHit: bool) -> RtHitRecord {
  var best = rtMissRecord(min(ray.tMax, RT_FAR));
  let inv = rtSafeInverse(ray.direction);
  // A child as (ref << 4) | meta: meta 1 is an instance, 0 a wide node (tlas.h).
  var sp = 0u;
  var cur = 0u;  // the root node
  var curCount = 0u;
  loop {
    var descended = false;
    if (curCount > 0u) {
      if (rtTraceInstance(ray, cur, anyHit, &best)) {
        return best;
      }
    } else {
      let row = rtScene.tlasWideRow + cur * 4u;
      let v = rtVisitWide(rtAccel[row], rtAccel[row + 1u], rtAccel[row + 2u], rtAccel[row + 3u], ray.origin, inv, ray.tMin,
                          best.t, anyHit);
      if (v.count > 0u) {
        rtPushWide(v, anyHit, &rtTlasStackChild, &rtTlasStackT, &sp);
        cur = rtVisitChild(v, 0u) >> 4u;
        curCount = rtVisitChild(v, 0u) & 15u;
        descended = true;
      }
    }
    if (descended) {
      continue;
    }
    var popped = false;
    while (sp > 0u) {
      sp--;
      if (anyHit || rtTlasStackT[sp] <= best.t) {
        cur = rtTlasStackChild[sp] >> 4u;
        curCount = rtTlasStackChild[sp] & 15u;
        popped = true;
        break;
      }
    }
    if (!popped) {
      return best;
    }
  }
  return best;
}

// Ray queries for user code: the closest hit, or whether anything lies along the ray.
fn rtTraceClosest(ray: RtRayDesc) -> RtHitRecord {
  return rtTraverse(ray, false);
}

fn rtTraceAny(ray: RtRayDesc) -> bool {
  return rtTraverse(ray, true).instance != RT_NO_HIT;
}
