// The GPU TLAS build (SPEC §3), twin of src/accel/tlas.cpp: the same expressions in the same order,
// so the codes, leaf order and bounds come out bit-identical.
//   tlasReset   1 thread        centroid bounds to "empty"
//   tlasBounds  n threads       padded world bounds of every instance; centroid bounds by atomics
//   tlasMorton  nPadded threads 30-bit codes; padding slots get the sentinel (which sorts last)
//   tlasSortLocal  one workgroup per 2048 keys: the bitonic passes whose pairs lie inside a block, in
//                  workgroup memory (all of them for k <= 2048; the j < 2048 tail of each larger k)
//   tlasSort    nPadded/2       one (k, j) pass with j >= 2048, in global memory
//   then the tree over the sorted instances (TlasBuilder in tlas.h), written as explicit BvhNodes:
//   tlasRefit   2^level threads Lbvh: one level of the complete tree, bottom up
//   tlasPlocInit n threads      Ploc: the sorted instances as clusters
//   a spread round (while many clusters are left; each round depends on the last):
//     tlasPlocNearest n threads          every cluster's nearest neighbour
//     tlasPlocCount   n/2048 workgroups  clusters kept and nodes made per block
//     tlasPlocScan    1 thread           the blocks' offsets; the next state
//     tlasPlocWrite   n/2048 workgroups  the surviving clusters and the new nodes
//   tlasPloc    one workgroup   Ploc: the remaining rounds, until one cluster is left
//   tlasWiden   a thread per node  the wide node of every binary node (what the traversal reads)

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
  clusterWord: u32,// tlasPloc: first work word of its clusters (two arrays of 8 words each) and neighbours
  instanceRow: u32,// first accel row of the instance records
  heightCap: u32,  // tlasPloc: the highest node a merge may make (kMaxTlasDepth - ceil(log2(n)))
  plocSlot: u32,   // tlasPloc*: the state slot the round reads (plocStateWord)
  nodeCount: u32,  // tlasWiden: binary nodes (and wide nodes), the wide ones from row wideRow
  wideRow: u32,
  motionRow: u32,  // moving instances' open-key transforms (3 accel rows each); 0xFFFFFFFF: none
}

@group(0) @binding(0) var<uniform> build: BuildPass;
// TLAS nodes (4 rows each, BvhNode, root at row 0), instance records (7 rows each).
@group(0) @binding(1) var<storage, read_write> accel: array<vec4u>;
// keys[paddedCount] | values[paddedCount] | instance bounds[n * 2 rows] | mesh bounds[meshes * 2 rows]
// | (Ploc) clusters[2][n * 8] | nearest neighbours[n], as u32 words; bounds rows are (lo.xyz, 0) and
// (hi.xyz, 0).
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
fn anyNotFinite(v: vec3f) -> bool { return notFinite(v.x) || notFinite(v.y) || notFinite(v.z); }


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

// One row of transformAabb (Arvo): the row's translation plus the smaller / larger of each column's
// two products, as (low, high), in math.cpp's order.
fn transformedSpan(row: vec4f, objLo: vec3f, objHi: vec3f) -> vec2f {
  var l = row.w;
  var h = row.w;
  for (var c = 0u; c < 3u; c++) {
    let p = row[c] * objLo[c];
    let q = row[c] * objHi[c];
    l += min(p, q);
    h += max(p, q);
  }
  return vec2f(l, h);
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
    // transformAabb (Arvo), then padBounds, as in math.cpp. A moving instance (kInstanceMoving) spans
    // its open key too: the transforms between the keys keep every point between its two ends.
    let moving = build.motionRow != SENTINEL && (accel[record + 6u].w & 512u) != 0u;
    for (var r = 0u; r < 3u; r++) {
      var span = transformedSpan(bitcast<vec4f>(accel[record + r]), objLo, objHi);
      if (moving) {
        let open = transformedSpan(bitcast<vec4f>(accel[build.motionRow + i * 3u + r]), objLo, objHi);
        span = vec2f(min(span.x, open.x), max(span.y, open.y));
      }
      lo[r] = padLow(span.x);
      hi[r] = padHigh(span.y);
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

// Keys per workgroup in tlasSortLocal (16 KiB of workgroup memory, WebGPU's default limit), sorted by
// SORT_GROUP threads taking SORT_BLOCK / 2 / SORT_GROUP pairs each per pass. Against 512 keys and 256
// threads this built the TLAS of 8000 instances ~25% faster on lavapipe: a third of the global passes,
// and at every barrier a CPU driver switches between a quarter of the SIMD batches.
const SORT_BLOCK: u32 = 2048u;
const SORT_GROUP: u32 = 64u;
// Passes with j < SORT_RUN stay within runs of SORT_RUN keys: a thread takes a run into registers and
// does them all there, with no workgroup memory traffic or barrier between them.
const SORT_RUN: u32 = 16u;

var<workgroup> blockKeys: array<u32, SORT_BLOCK>;
var<workgroup> blockValues: array<u32, SORT_BLOCK>;

// The compare-exchange of every bitonic pass: (key, value) pairs in ascending order, or descending.
fn sortExchange(keys: ptr<function, array<u32, SORT_RUN>>, values: ptr<function, array<u32, SORT_RUN>>, a: u32, b: u32,
                ascending: bool) {
  let ka = (*keys)[a];
  let kb = (*keys)[b];
  let va = (*values)[a];
  let vb = (*values)[b];
  let swap = (ka > kb || (ka == kb && va > vb)) == ascending;
  (*keys)[a] = select(ka, kb, swap);
  (*keys)[b] = select(kb, ka, swap);
  (*values)[a] = select(va, vb, swap);
  (*values)[b] = select(vb, va, swap);
}

// Passes j = jTop .. 1 of merge k over the run of the block's keys from `start` (global position
// `first`), in registers. Written out with constant indices: the same passes as loops left the arrays
// in memory on lavapipe and gained nothing, where these build the TLAS of 8000 instances ~15% faster.
fn sortRun(start: u32, first: u32, k: u32, jTop: u32) {
  var keys: array<u32, SORT_RUN>;
  var values: array<u32, SORT_RUN>;
  keys[0] = blockKeys[start + 0u];
  values[0] = blockValues[start + 0u];
  keys[1] = blockKeys[start + 1u];
  values[1] = blockValues[start + 1u];
  keys[2] = blockKeys[start + 2u];
  values[2] = blockValues[start + 2u];
  keys[3] = blockKeys[start + 3u];
  values[3] = blockValues[start + 3u];
  keys[4] = blockKeys[start + 4u];
  values[4] = blockValues[start + 4u];
  keys[5] = blockKeys[start + 5u];
  values[5] = blockValues[start + 5u];
  keys[6] = blockKeys[start + 6u];
  values[6] = blockValues[start + 6u];
  keys[7] = blockKeys[start + 7u];
  values[7] = blockValues[start + 7u];
  keys[8] = blockKeys[start + 8u];
  values[8] = blockValues[start + 8u];
  keys[9] = blockKeys[start + 9u];
  values[9] = blockValues[start + 9u];
  keys[10] = blockKeys[start + 10u];
  values[10] = blockValues[start + 10u];
  keys[11] = blockKeys[start + 11u];
  values[11] = blockValues[start + 11u];
  keys[12] = blockKeys[start + 12u];
  values[12] = blockValues[start + 12u];
  keys[13] = blockKeys[start + 13u];
  values[13] = blockValues[start + 13u];
  keys[14] = blockKeys[start + 14u];
  values[14] = blockValues[start + 14u];
  keys[15] = blockKeys[start + 15u];
  values[15] = blockValues[start + 15u];
  if (jTop >= 8u) {
    sortExchange(&keys, &values, 0u, 8u, ((first + 0u) & k) == 0u);
    sortExchange(&keys, &values, 1u, 9u, ((first + 1u) & k) == 0u);
    sortExchange(&keys, &values, 2u, 10u, ((first + 2u) & k) == 0u);
    sortExchange(&keys, &values, 3u, 11u, ((first + 3u) & k) == 0u);
    sortExchange(&keys, &values, 4u, 12u, ((first + 4u) & k) == 0u);
    sortExchange(&keys, &values, 5u, 13u, ((first + 5u) & k) == 0u);
    sortExchange(&keys, &values, 6u, 14u, ((first + 6u) & k) == 0u);
    sortExchange(&keys, &values, 7u, 15u, ((first + 7u) & k) == 0u);
  }
  if (jTop >= 4u) {
    sortExchange(&keys, &values, 0u, 4u, ((first + 0u) & k) == 0u);
    sortExchange(&keys, &values, 1u, 5u, ((first + 1u) & k) == 0u);
    sortExchange(&keys, &values, 2u, 6u, ((first + 2u) & k) == 0u);
    sortExchange(&keys, &values, 3u, 7u, ((first + 3u) & k) == 0u);
    sortExchange(&keys, &values, 8u, 12u, ((first + 8u) & k) == 0u);
    sortExchange(&keys, &values, 9u, 13u, ((first + 9u) & k) == 0u);
    sortExchange(&keys, &values, 10u, 14u, ((first + 10u) & k) == 0u);
    sortExchange(&keys, &values, 11u, 15u, ((first + 11u) & k) == 0u);
  }
  if (jTop >= 2u) {
    sortExchange(&keys, &values, 0u, 2u, ((first + 0u) & k) == 0u);
    sortExchange(&keys, &values, 1u, 3u, ((first + 1u) & k) == 0u);
    sortExchange(&keys, &values, 4u, 6u, ((first + 4u) & k) == 0u);
    sortExchange(&keys, &values, 5u, 7u, ((first + 5u) & k) == 0u);
    sortExchange(&keys, &values, 8u, 10u, ((first + 8u) & k) == 0u);
    sortExchange(&keys, &values, 9u, 11u, ((first + 9u) & k) == 0u);
    sortExchange(&keys, &values, 12u, 14u, ((first + 12u) & k) == 0u);
    sortExchange(&keys, &values, 13u, 15u, ((first + 13u) & k) == 0u);
  }
  if (jTop >= 1u) {
    sortExchange(&keys, &values, 0u, 1u, ((first + 0u) & k) == 0u);
    sortExchange(&keys, &values, 2u, 3u, ((first + 2u) & k) == 0u);
    sortExchange(&keys, &values, 4u, 5u, ((first + 4u) & k) == 0u);
    sortExchange(&keys, &values, 6u, 7u, ((first + 6u) & k) == 0u);
    sortExchange(&keys, &values, 8u, 9u, ((first + 8u) & k) == 0u);
    sortExchange(&keys, &values, 10u, 11u, ((first + 10u) & k) == 0u);
    sortExchange(&keys, &values, 12u, 13u, ((first + 12u) & k) == 0u);
    sortExchange(&keys, &values, 14u, 15u, ((first + 14u) & k) == 0u);
  }
  blockKeys[start + 0u] = keys[0];
  blockValues[start + 0u] = values[0];
  blockKeys[start + 1u] = keys[1];
  blockValues[start + 1u] = values[1];
  blockKeys[start + 2u] = keys[2];
  blockValues[start + 2u] = values[2];
  blockKeys[start + 3u] = keys[3];
  blockValues[start + 3u] = values[3];
  blockKeys[start + 4u] = keys[4];
  blockValues[start + 4u] = values[4];
  blockKeys[start + 5u] = keys[5];
  blockValues[start + 5u] = values[5];
  blockKeys[start + 6u] = keys[6];
  blockValues[start + 6u] = values[6];
  blockKeys[start + 7u] = keys[7];
  blockValues[start + 7u] = values[7];
  blockKeys[start + 8u] = keys[8];
  blockValues[start + 8u] = values[8];
  blockKeys[start + 9u] = keys[9];
  blockValues[start + 9u] = values[9];
  blockKeys[start + 10u] = keys[10];
  blockValues[start + 10u] = values[10];
  blockKeys[start + 11u] = keys[11];
  blockValues[start + 11u] = values[11];
  blockKeys[start + 12u] = keys[12];
  blockValues[start + 12u] = values[12];
  blockKeys[start + 13u] = keys[13];
  blockValues[start + 13u] = values[13];
  blockKeys[start + 14u] = keys[14];
  blockValues[start + 14u] = values[14];
  blockKeys[start + 15u] = keys[15];
  blockValues[start + 15u] = values[15];
}

// Pass `k` of the merge for every j < SORT_BLOCK, or (k == 0) the whole sort of each block.
@compute @workgroup_size(SORT_GROUP)
fn tlasSortLocal(@builtin(local_invocation_id) lid: vec3u, @builtin(workgroup_id) wid: vec3u,
                 @builtin(num_workgroups) groups: vec3u) {
  let base = (wid.x + wid.y * groups.x) * SORT_BLOCK;
  if (base >= build.paddedCount) {
    return;
  }
  let size = min(SORT_BLOCK, build.paddedCount);
  // Blocks smaller than a run (fewer than SORT_RUN instances) do every pass in workgroup memory.
  let runs = size >= SORT_RUN;
  let t = lid.x;
  for (var e = t; e < size; e += SORT_GROUP) {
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
    for (; j > 0u && !(runs && j < SORT_RUN); j >>= 1u) {
      for (var pair = t; pair < size / 2u; pair += SORT_GROUP) {
        let a = ((pair & ~(j - 1u)) << 1u) | (pair & (j - 1u));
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
    if (runs) {
      for (var run = t; run < size / SORT_RUN; run += SORT_GROUP) {
        sortRun(run * SORT_RUN, base + run * SORT_RUN, k, j);
      }
      workgroupBarrier();
    }
  }
  for (var e = t; e < size; e += SORT_GROUP) {
    work[keysAt() + base + e] = blockKeys[e];
    work[valuesAt() + base + e] = blockValues[e];
  }
}

// A subtree while the tree is built (Cluster in tlas.cpp): its box, how a parent refers to it (count 1:
// the instance child, 0: the node child) and its height.
struct Cluster {
  lo: vec3f,
  hi: vec3f,
  child: u32,
  count: u32,
  height: u32,
}

fn emptyCluster() -> Cluster {
  return Cluster(vec3f(EMPTY_LO), vec3f(EMPTY_HI), SENTINEL, 0u, 0u);
}

fn leafCluster(instance: u32) -> Cluster {
  return Cluster(loadVec3(instanceBoundsAt(instance)), loadVec3(instanceBoundsAt(instance) + 4u), instance, 1u, 0u);
}

// Writes node `index` over children a and b (the BvhNode rows) and returns the cluster standing for it.
fn makeNode(index: u32, a: Cluster, b: Cluster) -> Cluster {
  let row = index * 4u;
  accel[row] = vec4u(bitcast<vec3u>(a.lo), a.child);
  accel[row + 1u] = vec4u(bitcast<vec3u>(a.hi), a.count);
  accel[row + 2u] = vec4u(bitcast<vec3u>(b.lo), b.child);
  accel[row + 3u] = vec4u(bitcast<vec3u>(b.hi), b.count);
  return Cluster(min(a.lo, b.lo), max(a.hi, b.hi), index, 0u, max(a.height, b.height) + 1u);
}

fn sweepCluster(heap: u32) -> Cluster {
  let inner = build.paddedCount - 1u;
  if (heap >= inner) {
    let instance = work[valuesAt() + heap - inner];
    if (instance == SENTINEL) {
      return emptyCluster();
    }
    return leafCluster(instance);
  }
  let row = heap * 4u;
  let lo = min(bitcast<vec4f>(accel[row]).xyz, bitcast<vec4f>(accel[row + 2u]).xyz);
  let hi = max(bitcast<vec4f>(accel[row + 1u]).xyz, bitcast<vec4f>(accel[row + 3u]).xyz);
  return Cluster(lo, hi, heap, 0u, 0u);
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasRefit(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let t = linearId(gid, groups);
  if (build.paddedCount == 1u) {  // one instance: a root over it and an empty child
    if (t == 0u) {
      makeNode(0u, sweepCluster(0u), emptyCluster());
    }
    return;
  }
  let count = 1u << build.level;
  if (t >= count) {
    return;
  }
  let k = count - 1u + t;
  makeNode(k, sweepCluster(2u * k + 1u), sweepCluster(2u * k + 2u));
}

const PLOC_RADIUS: u32 = 8u;      // kPlocRadius
const PLOC_GROUP: u32 = 64u;       // threads of the merging workgroups (kPlocGroup)
const PLOC_PER_THREAD: u32 = 32u;  // consecutive clusters a thread handles in a merge step
const PLOC_CHUNK: u32 = PLOC_GROUP * PLOC_PER_THREAD;

// The state of the clustering, in two slots of 4 words after the neighbours: cluster count, nodes
// left to number, sweep (no mergeable pair was left: pair neighbours in order), parity (which cluster
// array holds the clusters). A spread round reads slot build.plocSlot and tlasPlocScan writes the other.
struct PlocState {
  count: u32,
  nodesLeft: u32,
  sweep: u32,
  parity: u32,
}

var<workgroup> plocState: PlocState;
var<workgroup> plocKept: array<u32, PLOC_GROUP>;    // clusters each thread writes, then its first place
var<workgroup> plocMerged: array<u32, PLOC_GROUP>;  // nodes each thread makes, then its first rank
var<workgroup> plocTotals: vec2u;

fn plocStateWord(slot: u32) -> u32 { return build.clusterWord + 17u * build.instanceCount + slot * 4u; }
// Per block of PLOC_CHUNK clusters: clusters kept and nodes made, then (tlasPlocScan) their offsets.
fn plocBlockWord(block: u32) -> u32 { return build.clusterWord + 17u * build.instanceCount + 8u + block * 2u; }

fn loadPlocState(slot: u32) -> PlocState {
  let w = plocStateWord(slot);
  return PlocState(work[w], work[w + 1u], work[w + 2u], work[w + 3u]);
}

fn storePlocState(slot: u32, state: PlocState) {
  let w = plocStateWord(slot);
  work[w] = state.count;
  work[w + 1u] = state.nodesLeft;
  work[w + 2u] = state.sweep;
  work[w + 3u] = state.parity;
}
fn clusterWordOf(parity: u32, i: u32) -> u32 { return build.clusterWord + (parity * build.instanceCount + i) * 8u; }
fn nearestWordOf(i: u32) -> u32 { return build.clusterWord + 16u * build.instanceCount + i; }

fn loadCluster(parity: u32, i: u32) -> Cluster {
  let w = clusterWordOf(parity, i);
  return Cluster(loadVec3(w), loadVec3(w + 4u), work[w + 3u], work[w + 7u] & 1u, work[w + 7u] >> 1u);
}

fn storeCluster(parity: u32, i: u32, c: Cluster) {
  let w = clusterWordOf(parity, i);
  storeVec3(w, c.lo);
  storeVec3(w + 4u, c.hi);
  work[w + 3u] = c.child;
  work[w + 7u] = c.count | (c.height << 1u);
}

// plocCost in tlas.cpp: extents truncated to 12 significant bits, so every product is exact and a
// fused multiply-add rounds as the CPU's separate multiply and add do.
fn plocCost(lo: vec3f, hi: vec3f) -> f32 {
  let e = bitcast<vec3f>(bitcast<vec3u>(max(hi - lo, vec3f(0x1p-60f))) & vec3u(0xFFFFF800u));
  return (e.x * e.y + e.y * e.z) + e.z * e.x;
}

// The cluster that i merges with this round, or i itself (see partner in buildPlocTree).
fn plocPartner(parity: u32, count: u32, sweep: bool, i: u32) -> u32 {
  if (sweep) {
    return select(i, i ^ 1u, (i ^ 1u) < count);
  }
  let j = work[nearestWordOf(i)];
  if (work[nearestWordOf(j)] != i) {
    return i;
  }
  let hi = work[clusterWordOf(parity, i) + 7u] >> 1u;
  let hj = work[clusterWordOf(parity, j) + 7u] >> 1u;
  return select(j, i, max(hi, hj) + 1u > build.heightCap);
}

// Among neighbours of equal cost: the nearer in order, then the sweep partner i ^ 1 (plocTieRank in
// tlas.cpp says why).
fn plocTieRank(i: u32, j: u32) -> u32 {
  let distance = select(j - i, i - j, i > j);
  return 2u * distance - select(0u, 1u, j == (i ^ 1u));
}

// Cluster i's neighbour within PLOC_RADIUS places whose union with it costs least, ties as
// plocTieRank orders them; the nearest neighbour in order starts the search (the CPU starts from
// infinity: the same pick, as no cost is NaN).
fn plocNearest(parity: u32, count: u32, i: u32) -> u32 {
  let c = loadCluster(parity, i);
  let first = select(0u, i - PLOC_RADIUS, i > PLOC_RADIUS);
  let last = min(count - 1u, i + PLOC_RADIUS);
  var bestJ = select(first, i + 1u, i == first);
  let start = loadCluster(parity, bestJ);
  var best = plocCost(min(c.lo, start.lo), max(c.hi, start.hi));
  for (var j = bestJ + 1u; j <= last; j++) {
    if (j == i) {
      continue;
    }
    let o = loadCluster(parity, j);
    let cost = plocCost(min(c.lo, o.lo), max(c.hi, o.hi));
    if (cost < best || (cost == best && plocTieRank(i, j) < plocTieRank(i, bestJ))) {
      best = cost;
      bestJ = j;
    }
  }
  return bestJ;
}

// One merge step over the PLOC_PER_THREAD clusters from `first`: how many the thread keeps (merged
// or not) and how many nodes it makes.
fn plocThreadCounts(state: PlocState, first: u32) -> vec2u {
  var counts = vec2u(0u);
  for (var i = first; i < min(first + PLOC_PER_THREAD, state.count); i++) {
    let j = plocPartner(state.parity, state.count, state.sweep != 0u, i);
    counts += vec2u(select(0u, 1u, j >= i), select(0u, 1u, j > i));
  }
  return counts;
}

// Writes those clusters from place `place` and their nodes from rank `rank` (node nodesLeft - 1 - rank).
fn plocThreadWrite(state: PlocState, first: u32, firstPlace: u32, firstRank: u32) {
  var place = firstPlace;
  var rank = firstRank;
  for (var i = first; i < min(first + PLOC_PER_THREAD, state.count); i++) {
    let j = plocPartner(state.parity, state.count, state.sweep != 0u, i);
    if (j == i) {
      storeCluster(1u - state.parity, place, loadCluster(state.parity, i));
      place++;
    } else if (i < j) {
      let node = makeNode(state.nodesLeft - 1u - rank, loadCluster(state.parity, i), loadCluster(state.parity, j));
      storeCluster(1u - state.parity, place, node);
      place++;
      rank++;
    }
  }
}

// Thread 0: the workgroup's counts turned into exclusive prefix sums, in thread order (places and
// ranks must not depend on timing); returns the totals.
fn plocScanThreads() -> vec2u {
  var sum = vec2u(0u);
  for (var k = 0u; k < PLOC_GROUP; k++) {
    let here = vec2u(plocKept[k], plocMerged[k]);
    plocKept[k] = sum.x;
    plocMerged[k] = sum.y;
    sum += here;
  }
  return sum;
}

// The state after a round that kept `kept` clusters and made `merged` nodes.
fn plocNextState(state: PlocState, totals: vec2u) -> PlocState {
  let stuck = state.sweep == 0u && totals.y == 0u;
  return PlocState(totals.x, state.nodesLeft - totals.y, select(state.sweep, 1u, stuck), 1u - state.parity);
}

// The state of this dispatch's slot, the same in every thread of the workgroup.
fn plocSharedState(t: u32) -> PlocState {
  if (t == 0u) {
    plocState = loadPlocState(build.plocSlot);
  }
  return workgroupUniformLoad(&plocState);
}

// The counting half of a merge step over one block, by the whole workgroup: every thread's counts, then
// (thread 0) each thread's first place and rank in plocKept / plocMerged and the block's totals in
// plocTotals.
fn plocScanBlock(state: PlocState, t: u32, first: u32) {
  let counts = plocThreadCounts(state, first);
  plocKept[t] = counts.x;
  plocMerged[t] = counts.y;
  workgroupBarrier();
  if (t == 0u) {
    plocTotals = plocScanThreads();
  }
  workgroupBarrier();
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasPlocInit(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = linearId(gid, groups);
  let n = build.instanceCount;
  if (i >= n) {
    return;
  }
  if (n == 1u) {
    makeNode(0u, leafCluster(work[valuesAt()]), emptyCluster());
  }
  storeCluster(0u, i, leafCluster(work[valuesAt() + i]));
  if (i == 0u) {
    storePlocState(0u, PlocState(n, n - 1u, 0u, 0u));
  }
}

// A spread round, 1 of 4: every cluster's nearest neighbour.
@compute @workgroup_size(GROUP_SIZE)
fn tlasPlocNearest(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = linearId(gid, groups);
  let state = loadPlocState(build.plocSlot);
  if (i >= state.count || state.count <= 1u || state.sweep != 0u) {
    return;
  }
  work[nearestWordOf(i)] = plocNearest(state.parity, state.count, i);
}

// 2 of 4: clusters kept and nodes made per block of PLOC_CHUNK clusters (one workgroup each).
@compute @workgroup_size(PLOC_GROUP)
fn tlasPlocCount(@builtin(local_invocation_id) lid: vec3u, @builtin(workgroup_id) wid: vec3u) {
  let t = lid.x;
  let state = plocSharedState(t);
  if (state.count <= 1u || wid.x * PLOC_CHUNK >= state.count) {
    return;
  }
  plocScanBlock(state, t, wid.x * PLOC_CHUNK + t * PLOC_PER_THREAD);
  if (t == 0u) {
    work[plocBlockWord(wid.x)] = plocTotals.x;
    work[plocBlockWord(wid.x) + 1u] = plocTotals.y;
  }
}

// 3 of 4 (one thread): the blocks' offsets, in order, and the next state into the other slot.
@compute @workgroup_size(1)
fn tlasPlocScan() {
  let state = loadPlocState(build.plocSlot);
  if (state.count <= 1u) {
    storePlocState(1u - build.plocSlot, state);
    return;
  }
  var sum = vec2u(0u);
  for (var b = 0u; b * PLOC_CHUNK < state.count; b++) {
    let here = vec2u(work[plocBlockWord(b)], work[plocBlockWord(b) + 1u]);
    work[plocBlockWord(b)] = sum.x;
    work[plocBlockWord(b) + 1u] = sum.y;
    sum += here;
  }
  storePlocState(1u - build.plocSlot, plocNextState(state, sum));
}

// 4 of 4: every block writes its clusters and nodes from its offsets.
@compute @workgroup_size(PLOC_GROUP)
fn tlasPlocWrite(@builtin(local_invocation_id) lid: vec3u, @builtin(workgroup_id) wid: vec3u) {
  let t = lid.x;
  let state = plocSharedState(t);
  if (state.count <= 1u || wid.x * PLOC_CHUNK >= state.count) {
    return;
  }
  let first = wid.x * PLOC_CHUNK + t * PLOC_PER_THREAD;
  plocScanBlock(state, t, first);
  plocThreadWrite(state, first, work[plocBlockWord(wid.x)] + plocKept[t], work[plocBlockWord(wid.x) + 1u] + plocMerged[t]);
}

// The remaining rounds in one workgroup, until one cluster is left (rounds with few clusters are
// cheaper here than as four dispatches each).
@compute @workgroup_size(PLOC_GROUP)
fn tlasPloc(@builtin(local_invocation_id) lid: vec3u) {
  let t = lid.x;
  if (t == 0u) {
    plocState = loadPlocState(build.plocSlot);
  }
  loop {
    let state = workgroupUniformLoad(&plocState);
    if (state.count <= 1u) {
      break;
    }
    if (state.sweep == 0u) {
      for (var i = t; i < state.count; i += PLOC_GROUP) {
        work[nearestWordOf(i)] = plocNearest(state.parity, state.count, i);
      }
    }
    storageBarrier();
    var base = vec2u(0u);
    for (var chunk = 0u; chunk < state.count; chunk += PLOC_CHUNK) {
      let first = chunk + t * PLOC_PER_THREAD;
      plocScanBlock(state, t, first);
      plocThreadWrite(state, first, base.x + plocKept[t], base.y + plocMerged[t]);
      base += workgroupUniformLoad(&plocTotals);
    }
    storageBarrier();
    if (t == 0u) {
      plocState = plocNextState(state, base);
    }
  }
}

// ---- The widened tree (widen in tlas.cpp; the grids are wide_grid.wgsl's) ----

struct WideSlots {
  lo: array<vec3f, 4>,
  hi: array<vec3f, 4>,
  kind: array<u32, 4>,  // 0: a node, 1: an instance
  child: array<u32, 4>,
  count: u32,
}

fn childEmpty(lo: vec3f, hi: vec3f) -> bool { return lo.x > hi.x; }  // childBounds in bvh_layout.h

fn addSlot(slots: ptr<function, WideSlots>, row: u32) {
  let lo = bitcast<vec3f>(accel[row].xyz);
  let hi = bitcast<vec3f>(accel[row + 1u].xyz);
  let child = accel[row].w;
  if (child == SENTINEL || childEmpty(lo, hi)) {
    return;
  }
  let k = (*slots).count;
  (*slots).lo[k] = lo;
  (*slots).hi[k] = hi;
  (*slots).kind[k] = select(1u, 0u, accel[row + 1u].w == 0u);
  (*slots).child[k] = child;
  (*slots).count = k + 1u;
}

@compute @workgroup_size(GROUP_SIZE)
fn tlasWiden(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let k = linearId(gid, groups);
  if (k >= build.nodeCount) {
    return;
  }
  var slots: WideSlots;
  slots.count = 0u;
  for (var side = 0u; side < 2u; side++) {
    let row = k * 4u + side * 2u;
    let child = accel[row].w;
    if (child != SENTINEL && accel[row + 1u].w == 0u &&
        !childEmpty(bitcast<vec3f>(accel[row].xyz), bitcast<vec3f>(accel[row + 1u].xyz))) {
      addSlot(&slots, child * 4u);
      addSlot(&slots, child * 4u + 2u);
    } else {
      addSlot(&slots, row);
    }
  }
  // Free slots go to the inner slot of largest surface area, which gives way to its two children at
  // the end (widen in tlas.cpp).
  loop {
    if (slots.count >= 4u) {
      break;
    }
    var open = 4u;
    var largest = 0.0;
    for (var c = 0u; c < slots.count; c++) {
      if (slots.kind[c] == 0u) {
        let cost = plocCost(slots.lo[c], slots.hi[c]);
        if (open == 4u || cost > largest) {
          open = c;
          largest = cost;
        }
      }
    }
    if (open == 4u) {
      break;
    }
    let inner = slots.child[open];
    for (var c = open; c + 1u < slots.count; c++) {
      slots.lo[c] = slots.lo[c + 1u];
      slots.hi[c] = slots.hi[c + 1u];
      slots.kind[c] = slots.kind[c + 1u];
      slots.child[c] = slots.child[c + 1u];
    }
    slots.count -= 1u;
    addSlot(&slots, inner * 4u);
    addSlot(&slots, inner * 4u + 2u);
  }
  let fit = fitWideGrid(slots.lo, slots.hi, (1u << slots.count) - 1u);
  var metas = vec4u(0xFFu);
  var refs = vec4u(SENTINEL);
  for (var c = 0u; c < slots.count; c++) {
    metas[c] = slots.kind[c];
    refs[c] = slots.child[c];
  }
  let row = build.wideRow + k * 4u;
  accel[row] = vec4u(bitcast<vec3u>(fit.origin), packBytes(metas));
  accel[row + 1u] = fit.row1;
  accel[row + 2u] = vec4u(fit.row2.xyz, 0u);
  accel[row + 3u] = refs;
}
