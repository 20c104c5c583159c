// The GPU TLAS build (SPEC §3), twin of src/accel/tlas.cpp: the same expressions in the same order,
// so the codes, leaf order and bounds come out bit-identical.
//   tlasReset   1 thread        centroid bounds to "empty"
//   tlasBounds  n threads       padded world bounds of every instance; centroid bounds by atomics
//   tlasMorton  nPadded threads 30-bit codes; padding slots get the sentinel (which sorts last)
//   tlasSortLocal  one workgroup per 512 keys: the bitonic passes whose pairs lie inside a block, in
//                  workgroup memory (all of them for k <= 512; the j < 512 tail of each larger k)
//   tlasSort    nPadded/2       one (k, j) pass with j >= 512, in global memory
//   tlasRefit   2^level threads one level of the complete tree, bottom up
//   tlasLeaves  nPadded/4       the sorted instance of every leaf, four to a row

const GROUP_SIZE: u32 = 256u;
const SENTINEL: u32 = 0xFFFFFFFFu;
const EMPTY_LO: f32 = 1e30;
const EMPTY_HI: f32 = -1e30;

struct BuildPass {
  instanceCount: u32,
  paddedCount: u32,
  k: u32,          // tlasSort: size of the bitonic sequences being merged
  j: u32,          // tlasSort: distance of the compared pairs
  level: u32,      // tlasRefit: tree level (0 = root)
  leafRow: u32,    // first accel row of the leaf instance ids
  instanceRow: u32,// first accel row of the instance records
  _pad: u32,
}

@group(0) @binding(0) var<uniform> build: BuildPass;
// TLAS nodes (4 rows each, from row 0), leaf ids, instance records (7 rows each).
@group(0) @binding(1) var<storage, read_write> accel: array<vec4u>;
// keys[paddedCount] | values[paddedCount] | instance bounds[n * 2 rows] | mesh bounds[meshes * 2 rows],
// as u32 words; bounds rows are (lo.xyz, 0) and (hi.xyz, 0).
@group(0) @binding(2) var<storage, read_write> work: array<u32>;
// Centroid bounds as order-preserving u32: min x, y, z, max x, y, z.
@group(0) @binding(3) var<storage, read_write> centroidBounds: array<atomic<u32>, 8>;

fn linearId(gid: vec3u, groups: vec3u) -> u32 {
  return gid.x + gid.y * groups.x * GROUP_SIZE;
}

// An unsigned integer whose order is the float's order.
fn orderable(f: f32) -> u32 {
  let b = bitcast<u32>(f);
  return select(b | 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

fn fromOrderable(u: u32) -> f32 {
  return bitcast<f32>(select(~u, u & 0x7FFFFFFFu, (u & 0x80000000u) != 0u));
}

// Infinity or NaN, from the bits: compilers may assume floats are never NaN and fold a comparison.
fn notFinite(x: f32) -> bool { return (bitcast<u32>(x) & 0x7F800000u) == 0x7F800000u; }
fn anyNotFinite(v: vec3f) -> bool { return notFinite(v.x) || notFinite(v.y) || notFinite(v.z); }

fn padLow(x: f32) -> f32 { return x - max(abs(x) * 0x1p-20f, 0x1p-100f); }
fn padHigh(x: f32) -> f32 { return x + max(abs(x) * 0x1p-20f, 0x1p-100f); }

fn keysAt() -> u32 { return 0u; }
fn valuesAt() -> u32 { return build.paddedCount; }
fn instanceBoundsAt(i: u32) -> u32 { return 2u * build.paddedCount + i * 8u; }
fn meshBoundsAt(m: u32) -> u32 { return 2u * build.paddedCount + build.instanceCount * 8u + m * 8u; }

fn loadVec3(word: u32) -> vec3f {
  return vec3f(bitcast<f32>(work[word]), bitcast<f32>(work[word + 1u]), bitcast<f32>(work[word + 2u]));
}

fn storeVec3(word: u32, v: vec3f) {
  work[word] = bitcast<u32>(v.x);
  work[word + 1u] = bitcast<u32>(v.y);
  work[word + 2u] = bitcast<u32>(v.z);
  work[word + 3u] = 0u;
}

@compute @workgroup_size(1)
fn tlasReset() {
  for (var a = 0u; a < 3u; a++) {
    atomicStore(&centroidBounds[a], SENTINEL);
    atomicStore(&centroidBounds[3u + a], 0u);
  }
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasBounds(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = linearId(gid, groups);
  if (i >= build.instanceCount) {
    return;
  }
  let record = build.instanceRow + i * 7u;
  let mesh = accel[record + 6u].y;
  let objLo = loadVec3(meshBoundsAt(mesh));
  let objHi = loadVec3(meshBoundsAt(mesh) + 4u);
  var lo = vec3f(EMPTY_LO);
  var hi = vec3f(EMPTY_HI);
  let empty = objLo.x > objHi.x || objLo.y > objHi.y || objLo.z > objHi.z;
  if (!empty) {
    // transformAabb (Arvo), then padBounds, as in math.cpp.
    for (var r = 0u; r < 3u; r++) {
      let row = bitcast<vec4f>(accel[record + r]);
      var l = row.w;
      var h = row.w;
      for (var c = 0u; c < 3u; c++) {
        let p = row[c] * objLo[c];
        let q = row[c] * objHi[c];
        l += min(p, q);
        h += max(p, q);
      }
      lo[r] = padLow(l);
      hi[r] = padHigh(h);
    }
    let centre = (lo + hi) * 0.5;
    if (anyNotFinite(lo) || anyNotFinite(hi) || anyNotFinite(centre)) {
      // Bounds that overflow float (or hold a NaN): the instance counts as empty (Aabb::finite).
      lo = vec3f(EMPTY_LO);
      hi = vec3f(EMPTY_HI);
    } else {
      for (var a = 0u; a < 3u; a++) {
        atomicMin(&centroidBounds[a], orderable(centre[a]));
        atomicMax(&centroidBounds[3u + a], orderable(centre[a]));
      }
    }
  }
  storeVec3(instanceBoundsAt(i), lo);
  storeVec3(instanceBoundsAt(i) + 4u, hi);
}

fn expandBits(v: u32) -> u32 {
  var x = (v * 0x00010001u) & 0xFF0000FFu;
  x = (x * 0x00000101u) & 0x0F00F00Fu;
  x = (x * 0x00000011u) & 0xC30C30C3u;
  x = (x * 0x00000005u) & 0x49249249u;
  return x;
}

// 2^(10 - e) for extent = m * 2^e, m in [0.5, 1): exact, no division (see mortonScale in tlas.h).
fn mortonScale(extent: f32) -> f32 {
  if (!(extent > 0.0) || notFinite(extent)) {
    return 0.0;
  }
  return ldexp(1.0, 10 - frexp(extent).exp);
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasMorton(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = linearId(gid, groups);
  if (i >= build.paddedCount) {
    return;
  }
  if (i >= build.instanceCount) {
    work[keysAt() + i] = SENTINEL;
    work[valuesAt() + i] = SENTINEL;
    return;
  }
  var lo = vec3f(0.0);
  var hi = vec3f(0.0);
  if (atomicLoad(&centroidBounds[0]) != SENTINEL) {  // at least one non-empty instance
    for (var a = 0u; a < 3u; a++) {
      lo[a] = fromOrderable(atomicLoad(&centroidBounds[a]));
      hi[a] = fromOrderable(atomicLoad(&centroidBounds[3u + a]));
    }
  }
  let extent = hi - lo;
  let scale = vec3f(mortonScale(extent.x), mortonScale(extent.y), mortonScale(extent.z));
  let bLo = loadVec3(instanceBoundsAt(i));
  let bHi = loadVec3(instanceBoundsAt(i) + 4u);
  var code = SENTINEL - 1u;  // an empty instance sorts just before the padding
  if (!(bLo.x > bHi.x || bLo.y > bHi.y || bLo.z > bHi.z)) {
    let centre = (bLo + bHi) * 0.5;
    var q: vec3u;
    for (var a = 0u; a < 3u; a++) {
      let cell = select(max((centre[a] - lo[a]) * scale[a], 0.0), 0.0, scale[a] == 0.0);
      q[a] = min(1023u, u32(cell));
    }
    code = (expandBits(q.x) << 2u) | (expandBits(q.y) << 1u) | expandBits(q.z);
  }
  work[keysAt() + i] = code;
  work[valuesAt() + i] = i;
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasSort(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = linearId(gid, groups);
  if (i >= build.paddedCount / 2u) {
    return;
  }
  let j = build.j;
  let a = ((i & ~(j - 1u)) << 1u) | (i & (j - 1u));
  let b = a | j;
  let ascending = (a & build.k) == 0u;
  let ka = work[keysAt() + a];
  let kb = work[keysAt() + b];
  let va = work[valuesAt() + a];
  let vb = work[valuesAt() + b];
  let aAfterB = ka > kb || (ka == kb && va > vb);
  if (aAfterB == ascending) {
    work[keysAt() + a] = kb;
    work[keysAt() + b] = ka;
    work[valuesAt() + a] = vb;
    work[valuesAt() + b] = va;
  }
}

const SORT_BLOCK: u32 = 512u;  // keys per workgroup in tlasSortLocal (4 KiB of workgroup memory)

var<workgroup> blockKeys: array<u32, SORT_BLOCK>;
var<workgroup> blockValues: array<u32, SORT_BLOCK>;

// Pass `k` of the merge for every j < SORT_BLOCK, or (k == 0) the whole sort of each block.
@compute @workgroup_size(GROUP_SIZE)
fn tlasSortLocal(@builtin(local_invocation_id) lid: vec3u, @builtin(workgroup_id) wid: vec3u,
                 @builtin(num_workgroups) groups: vec3u) {
  let base = (wid.x + wid.y * groups.x) * SORT_BLOCK;
  if (base >= build.paddedCount) {
    return;
  }
  let size = min(SORT_BLOCK, build.paddedCount);
  let t = lid.x;
  for (var e = t; e < size; e += GROUP_SIZE) {
    blockKeys[e] = work[keysAt() + base + e];
    blockValues[e] = work[valuesAt() + base + e];
  }
  workgroupBarrier();
  var kFirst = build.k;
  var kLast = build.k;
  var jFirst = SORT_BLOCK >> 1u;
  if (build.k == 0u) {
    kFirst = 2u;
    kLast = size;
  }
  for (var k = kFirst; k <= kLast; k <<= 1u) {
    var j = select(jFirst, k >> 1u, build.k == 0u);
    for (; j > 0u; j >>= 1u) {
      if (t < size / 2u) {
        let a = ((t & ~(j - 1u)) << 1u) | (t & (j - 1u));
        let b = a | j;
        // The direction comes from the global position, as in tlasSort.
        let ascending = ((base + a) & k) == 0u;
        let ka = blockKeys[a];
        let kb = blockKeys[b];
        let va = blockValues[a];
        let vb = blockValues[b];
        let aAfterB = ka > kb || (ka == kb && va > vb);
        if (aAfterB == ascending) {
          blockKeys[a] = kb;
          blockKeys[b] = ka;
          blockValues[a] = vb;
          blockValues[b] = va;
        }
      }
      workgroupBarrier();
    }
  }
  for (var e = t; e < size; e += GROUP_SIZE) {
    work[keysAt() + base + e] = blockKeys[e];
    work[valuesAt() + base + e] = blockValues[e];
  }
}

struct Box {
  lo: vec3f,
  hi: vec3f,
}

fn childBox(heap: u32) -> Box {
  let inner = build.paddedCount - 1u;
  if (heap >= inner) {
    let instance = work[valuesAt() + heap - inner];
    if (instance == SENTINEL) {
      return Box(vec3f(EMPTY_LO), vec3f(EMPTY_HI));
    }
    return Box(loadVec3(instanceBoundsAt(instance)), loadVec3(instanceBoundsAt(instance) + 4u));
  }
  let row = heap * 4u;
  let lo = min(bitcast<vec4f>(accel[row]).xyz, bitcast<vec4f>(accel[row + 2u]).xyz);
  let hi = max(bitcast<vec4f>(accel[row + 1u]).xyz, bitcast<vec4f>(accel[row + 3u]).xyz);
  return Box(lo, hi);
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasRefit(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let t = linearId(gid, groups);
  let count = 1u << build.level;
  if (t >= count) {
    return;
  }
  let k = count - 1u + t;
  let left = childBox(2u * k + 1u);
  let right = childBox(2u * k + 2u);
  let row = k * 4u;
  accel[row] = vec4u(bitcast<vec3u>(left.lo), 0u);
  accel[row + 1u] = vec4u(bitcast<vec3u>(left.hi), 0u);
  accel[row + 2u] = vec4u(bitcast<vec3u>(right.lo), 0u);
  accel[row + 3u] = vec4u(bitcast<vec3u>(right.hi), 0u);
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasLeaves(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let r = linearId(gid, groups);
  if (r * 4u >= build.paddedCount) {
    return;
  }
  var ids = vec4u(SENTINEL);
  for (var c = 0u; c < 4u; c++) {
    if (r * 4u + c < build.paddedCount) {
      ids[c] = work[valuesAt() + r * 4u + c];
    }
  }
  accel[build.leafRow + r] = ids;
}
