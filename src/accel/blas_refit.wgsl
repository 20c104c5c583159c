// BLAS refit (SPEC §9): the BLAS of every deforming mesh made to fit its vertices as DEFORM left them,
// keeping the tree's topology (appendBlasRecords' layout, bvh_layout.h):
//   refitTriangles  a thread per triangle record: its three vertices again from the scene data
//   refitNodes      a thread per node of one level, deepest level first: each child's box (a leaf's
//                   from its triangles, padded; an inner child's as its own refit left it), the node's
//                   grid fitted to them (wide_grid.wgsl), and its box for its parent; a root's box
//                   goes to the TLAS build's mesh bounds.
// The tree degrades as the mesh moves away from the pose it was built for (gpu_deform.h says when it
// is rebuilt instead).

struct RefitParams {
  firstEntry: u32,     // refitNodes: the level's first node entry
  count: u32,          // triangle records, or the level's nodes
  indexWord: u32,      // GpuSceneInfo's sections of the scene data
  positionWord: u32,
  meshWord: u32,
  meshBoundsWord: u32, // the TLAS build work buffer's mesh bounds (8 words each)
  motionPositionWord: u32,  // motion blur: the open key's positions, which leaf boxes hold too; NONE: off
  _pad0: u32,
}

const NONE: u32 = 0xFFFFFFFFu;
const NODE_ENTRY: u32 = 8u;  // record, box slot, root mesh (NONE), mesh, child box slots[4]

@group(0) @binding(0) var<uniform> refit: RefitParams;
@group(0) @binding(1) var<storage, read_write> blas: array<vec4u>;
@group(0) @binding(2) var<storage, read> sceneData: array<u32>;
// (record, mesh) per triangle record | node entries, deepest level first
@group(0) @binding(3) var<storage, read> entries: array<u32>;
@group(0) @binding(4) var<storage, read_write> boxes: array<vec4f>;  // per node box slot: lo, hi
@group(0) @binding(5) var<storage, read_write> work: array<u32>;

fn threadId(gid: vec3u, groups: vec3u) -> u32 { return gid.x + gid.y * groups.x * 64u; }

fn scenePosition(vertex: u32) -> vec3f {
  let w = refit.positionWord + 3u * vertex;
  return vec3f(bitcast<f32>(sceneData[w]), bitcast<f32>(sceneData[w + 1u]), bitcast<f32>(sceneData[w + 2u]));
}

@compute @workgroup_size(64)
fn refitTriangles(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = threadId(gid, groups);
  if (i >= refit.count) {
    return;
  }
  let row = entries[2u * i] * 3u;
  let mesh = refit.meshWord + entries[2u * i + 1u] * 8u;
  let primitive = blas[row].w;
  let index = refit.indexWord + sceneData[mesh] + 3u * primitive;
  let base = sceneData[mesh + 1u];
  blas[row] = vec4u(bitcast<vec3u>(scenePosition(base + sceneData[index])), primitive);
  blas[row + 1u] = vec4u(bitcast<vec3u>(scenePosition(base + sceneData[index + 1u])), 0u);
  blas[row + 2u] = vec4u(bitcast<vec3u>(scenePosition(base + sceneData[index + 2u])), 0u);
}

fn padLo(v: vec3f) -> vec3f { return vec3f(padLow(v.x), padLow(v.y), padLow(v.z)); }
fn padHi(v: vec3f) -> vec3f { return vec3f(padHigh(v.x), padHigh(v.y), padHigh(v.z)); }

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
  var record = node2.w;  // the first child's record
  for (var c = 0u; c < 4u; c++) {
    let kind = (node0.w >> (8u * c)) & 0xFFu;
    if (kind == 0xFFu) {
      continue;
    }
    present |= 1u << c;
    if (kind == 0u) {
      let slot = entries[entry + 4u + c];
      los[c] = boxes[2u * slot].xyz;
      his[c] = boxes[2u * slot + 1u].xyz;
      record += 1u;
      continue;
    }
    var lo = vec3f(3.0e38);
    var hi = vec3f(-3.0e38);
    for (var t = 0u; t < kind; t++) {
      let tri = (record + t) * 3u;
      for (var k = 0u; k < 3u; k++) {
        let p = bitcast<vec3f>(blas[tri + k].xyz);
        lo = min(lo, p);
        hi = max(hi, p);
      }
      if (refit.motionPositionWord != NONE) {
        let mesh = refit.meshWord + entries[entry + 3u] * 8u;
        let index = refit.indexWord + sceneData[mesh] + 3u * blas[tri].w;
        for (var k = 0u; k < 3u; k++) {
          let w = refit.motionPositionWord + 3u * (sceneData[mesh + 1u] + sceneData[index + k]);
          let p = vec3f(bitcast<f32>(sceneData[w]), bitcast<f32>(sceneData[w + 1u]), bitcast<f32>(sceneData[w + 2u]));
          lo = min(lo, p);
          hi = max(hi, p);
        }
      }
    }
    los[c] = padLo(lo);
    his[c] = padHi(hi);
    record += kind;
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
