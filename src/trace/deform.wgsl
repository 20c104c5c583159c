// DEFORM (SPEC §9): every deforming mesh's vertices at the pose GpuScene::setPose uploaded, written
// where TRACE's refit (blas_refit.wgsl) and SHADE read them: the scene's positions, normals and
// tangents. The CPU twin is deformMesh in src/scene/animation.cpp: morph targets first
// (rest + sum weight x delta), then the blend of the joint matrices; normals by the blend's
// cofactor matrix, both renormalized.

struct DeformParams {
  deformationCount: u32,
  threads: u32,        // vertices of all deforming meshes
  positionWord: u32,   // GpuSceneInfo's sections of the scene data (the open key's positions alone
  normalWord: u32,     // for motion blur, normals and tangents NONE)
  tangentWord: u32,
  _pad0: u32,
  _pad1: u32,
  _pad2: u32,
}

// A deformation's record: 16 words (gpu_deform.cpp writes them).
const DEFORM_RECORD: u32 = 16u;
const NONE: u32 = 0xFFFFFFFFu;

@group(0) @binding(0) var<uniform> params: DeformParams;
@group(0) @binding(1) var<storage, read_write> sceneData: array<u32>;
@group(0) @binding(2) var<storage, read> deformData: array<u32>;
@group(0) @binding(3) var<storage, read> pose: array<f32>;  // morph weights and joint matrices (3x4 rows)

fn loadVec3(word: u32) -> vec3f {
  return vec3f(bitcast<f32>(deformData[word]), bitcast<f32>(deformData[word + 1u]), bitcast<f32>(deformData[word + 2u]));
}

fn storeScene3(word: u32, v: vec3f) {
  sceneData[word] = bitcast<u32>(v.x);
  sceneData[word + 1u] = bitcast<u32>(v.y);
  sceneData[word + 2u] = bitcast<u32>(v.z);
}

fn safeNormalize(v: vec3f, fallback: vec3f) -> vec3f {
  let l = length(v);
  return select(fallback, v / l, l > 0.0 && !(l > 3.0e38));
}

@compute @workgroup_size(64)
fn deformVertices(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = gid.x + gid.y * groups.x * 64u;
  if (i >= params.threads) {
    return;
  }
  // The deformation whose vertices hold thread i: the last whose first thread is at or below it.
  var lo = 0u;
  var hi = params.deformationCount;
  while (hi - lo > 1u) {
    let mid = (lo + hi) / 2u;
    if (deformData[mid * DEFORM_RECORD] <= i) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  let rec = lo * DEFORM_RECORD;
  let v = i - deformData[rec];
  let sceneVertex = deformData[rec + 2u] + v;
  let restNormalWord = deformData[rec + 4u];
  let restTangentWord = deformData[rec + 5u];
  let targetCount = deformData[rec + 6u];
  let targetWord = deformData[rec + 7u];
  let influences = deformData[rec + 8u];
  let weightWord = deformData[rec + 11u];

  var p = loadVec3(deformData[rec + 3u] + 3u * v);
  var restN = vec3f(0.0);
  var restT = vec4f(0.0);
  if (restNormalWord != NONE) {
    restN = loadVec3(restNormalWord + 3u * v);
  }
  if (restTangentWord != NONE) {
    restT = vec4f(loadVec3(restTangentWord + 4u * v), bitcast<f32>(deformData[restTangentWord + 4u * v + 3u]));
  }
  var n = restN;
  var t = restT.xyz;
  for (var k = 0u; k < targetCount; k++) {
    let w = pose[weightWord + k];
    if (w == 0.0) {
      continue;
    }
    let tw = targetWord + 3u * k;
    if (deformData[tw] != NONE) {
      p += w * loadVec3(deformData[tw] + 3u * v);
    }
    if (deformData[tw + 1u] != NONE) {
      n += w * loadVec3(deformData[tw + 1u] + 3u * v);
    }
    if (deformData[tw + 2u] != NONE) {
      t += w * loadVec3(deformData[tw + 2u] + 3u * v);
    }
  }
  if (influences > 0u) {
    let jointWord = deformData[rec + 9u] + v * influences;
    let jointWeightWord = deformData[rec + 10u] + v * influences;
    let matrixWord = deformData[rec + 12u];
    let lastMatrix = deformData[rec + 13u] - 1u;
    var r0 = vec4f(0.0);
    var r1 = vec4f(0.0);
    var r2 = vec4f(0.0);
    for (var k = 0u; k < influences; k++) {
      let w = bitcast<f32>(deformData[jointWeightWord + k]);
      if (w == 0.0) {
        continue;
      }
      let m = matrixWord + 12u * min(deformData[jointWord + k], lastMatrix);
      r0 += w * vec4f(pose[m], pose[m + 1u], pose[m + 2u], pose[m + 3u]);
      r1 += w * vec4f(pose[m + 4u], pose[m + 5u], pose[m + 6u], pose[m + 7u]);
      r2 += w * vec4f(pose[m + 8u], pose[m + 9u], pose[m + 10u], pose[m + 11u]);
    }
    p = vec3f(dot(r0.xyz, p) + r0.w, dot(r1.xyz, p) + r1.w, dot(r2.xyz, p) + r2.w);
    // The cofactor matrix of the 3x3 part, row by row (normalMatrix in animation.cpp).
    let c0 = cross(r1.xyz, r2.xyz);
    let c1 = cross(r2.xyz, r0.xyz);
    let c2 = cross(r0.xyz, r1.xyz);
    n = vec3f(dot(c0, n), dot(c1, n), dot(c2, n));
    t = vec3f(dot(r0.xyz, t), dot(r1.xyz, t), dot(r2.xyz, t));
  }
  storeScene3(params.positionWord + 3u * sceneVertex, p);
  // The mesh's own normals and tangents, where it has them (a mesh stores only its attributes).
  let sceneNormal = deformData[rec + 14u];
  let sceneTangent = deformData[rec + 15u];
  if (restNormalWord != NONE && sceneNormal != NONE && params.normalWord != NONE) {
    storeScene3(params.normalWord + 3u * (sceneNormal + v), safeNormalize(n, restN));
  }
  if (restTangentWord != NONE && sceneTangent != NONE && params.tangentWord != NONE) {
    let w = params.tangentWord + 4u * (sceneTangent + v);
    storeScene3(w, safeNormalize(t, restT.xyz));
    sceneData[w + 3u] = bitcast<u32>(restT.w);
  }
}
