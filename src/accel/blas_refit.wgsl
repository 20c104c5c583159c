// BLAS refit (SPEC §9): the BLAS of every deforming mesh made to fit its vertices as DEFORM left them,
// keeping the tree's topology (appendBlasRecords' layout, bvh_layout.h):
//   refitLeaves  a thread per leaf: its triangle records' vertices again from the scene data, and
//                the leaf's box (padded; with motion blur over the open key's vertices too)
//   refitNodes   a thread per node of one level, deepest level first: the node's grid fitted to its
//                children's boxes (wide_grid.wgsl), and its own box for its parent; a root's box goes
//                to the TLAS build's mesh bounds.
// The tree degrades as the mesh moves away from the pose it was built for (gpu_deform.h).

struct RefitParams {
  firstEntry: u32,     // refitNodes: the level's first node entry
  count: u32,          // leaves, or the level's nodes
  indexWord: u32,      // GpuSceneInfo's sections of the scene data
  positionWord: u32,
  meshWord: u32,
  meshBoundsWord: u32, // the TLAS build work buffer's mesh bounds (8 words each)
  motionPositionWord: u32,  // motion blur: the open key's positions, which leaf boxes hold too; NONE: off
  _pad0: u32,
}

const NONE: u32 = 0xFFFFFFFFu;
const MESH_WORDS: u32 = 12u;  // kMeshRecordWords: first index word, first vertex, ...
const NODE_ENTRY: u32 = 8u;  // record, box slot, root mesh (NONE), mesh, child box slots[4]
const LEAF_ENTRY: u32 = 4u;  // first triangle record, triangles, mesh, box slot

@group(0) @binding(0) var<uniform> refit: RefitParams;
@group(0) @binding(1) var<storage, read_write> blas: array<vec4u>;
@group(0) @binding(2) var<storage, read> sceneData: array<u32>;
// leaf entries | node entries, deepest level first
@group(0) @binding(3) var<storage, read> entries: array<u32>;
@group(0) @binding(4) var<storage, read_write> boxes: array<vec4f>;  // per node box slot: lo, hi
@group(0) @binding(5) var<storage, read_write> work: array<u32>;

fn threadId(gid: vec3u, groups: vec3u) -> u32 { return gid.x + gid.y * groups.x * 64u; }

fn padLo(v: vec3f) -> vec3f { return vec3f(padLow(v.x), padLow(v.y), padLow(v.z)); }
fn padHi(v: vec3f) -> vec3f { return vec3f(padHigh(v.x), padHigh(v.y), padHigh(v.z)); }

fn sceneVertex(word: u32) -> vec3f {
  return vec3f(bitcast<f32>(sceneData[word]), bitcast<f32>(sceneData[word + 1u]), bitcast<f32>(sceneData[word + 2u]));
}

@compute @workgroup_size(64)
fn refitLeaves(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = threadId(gid, groups);
  if (i >= refit.count) {
    return;
  }
  let entry = i * LEAF_ENTRY;
  let first = entries[entry];
  let mesh = refit.meshWord + entries[entry + 2u] * MESH_WORDS;
  let base = sceneData[mesh + 1u];
  var lo = vec3f(3.0e38);
  var hi = vec3f(-3.0e38);
  for (var t = 0u; t < entries[entry + 1u]; t++) {
    let row = (first + t) * 3u;
    let primitive = blas[row].w;
    let index = refit.indexWord + sceneData[mesh] + 3u * primitive;
    for (var k = 0u; k < 3u; k++) {
      let vertex = base + sceneData[index + k];
      let p = sceneVertex(refit.positionWord + 3u * vertex);
      blas[row + k] = vec4u(bitcast<vec3u>(p), select(0u, primitive, k == 0u));
      lo = min(lo, p);
      hi = max(hi, p);
      if (refit.motionPositionWord != NONE) {
        let q = sceneVertex(refit.motionPositionWord + 3u * vertex);
        lo = min(lo, q);
        hi = max(hi, q);
      }
    }
  }
  let slot = entries[entry + 3u];
  boxes[2u * slot] = vec4f(padLo(lo), 0.0);
  boxes[2u * slot + 1u] = vec4f(padHi(hi), 0.0);
}

@compute @workgroup_size(64)
fn refitNodes(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = threadId(gid, groups);
  if (i >= refit.count) {
    return;
  }
  let entry = (refit.firstEntry + i) * NODE_ENTRY;
  let row = entries[entry] * 3u;
  let node0 = blas[row];
  let node2 = blas[row + 2u];
  var los: array<vec3f, 4>;
  var his: array<vec3f, 4>;
  var present = 0u;
  for (var c = 0u; c < 4u; c++) {
    if (((node0.w >> (8u * c)) & 0xFFu) == 0xFFu) {
      continue;
    }
    present |= 1u << c;
    let slot = entries[entry + 4u + c];
    los[c] = boxes[2u * slot].xyz;
    his[c] = boxes[2u * slot + 1u].xyz;
  }
  let fit = fitWideGrid(los, his, present);
  blas[row] = vec4u(bitcast<vec3u>(fit.origin), node0.w);
  blas[row + 1u] = fit.row1;
  blas[row + 2u] = vec4u(fit.row2.xyz, node2.w);
  var lo = vec3f(3.0e38);
  var hi = vec3f(-3.0e38);
  for (var c = 0u; c < 4u; c++) {
    if ((present & (1u << c)) != 0u) {
      lo = min(lo, los[c]);
      hi = max(hi, his[c]);
    }
  }
  let slot = entries[entry + 1u];
  boxes[2u * slot] = vec4f(lo, 0.0);
  boxes[2u * slot + 1u] = vec4f(hi, 0.0);
  let rootMesh = entries[entry + 2u];
  if (rootMesh != NONE) {
    let w = refit.meshBoundsWord + rootMesh * 8u;
    work[w] = bitcast<u32>(lo.x);
    work[w + 1u] = bitcast<u32>(lo.y);
    work[w + 2u] = bitcast<u32>(lo.z);
    work[w + 3u] = 0u;
    work[w + 4u] = bitcast<u32>(hi.x);
    work[w + 5u] = bitcast<u32>(hi.y);
    work[w + 6u] = bitcast<u32>(hi.z);
    work[w + 7u] = 0u;
  }
}
