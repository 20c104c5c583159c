// The wavefront pipeline's kernels (SPEC §4), appended with rt_scene.wgsl and rt_stages.wgsl after
// the user's code, which declares `struct Payload`, `fn raygen()`,
// `fn closesthit(payload: Payload, hit: RtHit)`, `fn miss(payload: Payload, ray: RtRayDesc)` and
// optionally `fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f`.
//
//   rtGenerate  one thread per pixel of the tile: raygen()
//   rtPrep      one thread: indirect arguments from the live ray count; zeroes the next counts
//   rtTracePaths, rtTraceShadows
//               one thread per live path / shadow ray (indirect): traversal only, no user code
//   rtShade     one thread per live ray (indirect): closesthit() or miss()
//   rtResolve   (rt_stages.wgsl) one thread per pixel of the tile: resolve()

// Indirect arguments, bound by rtPrep only: TRACE over path rays, TRACE over shadow rays, SHADE over
// all live rays (x, y, z and a pad each).
@group(2) @binding(0) var<storage, read_write> rtIndirect: array<u32, 12>;

fn rtBounce() -> u32 {
  return rtParams.bounce;
}

// Whether a ray emitted now will be traced (false in the last round).
fn rtCanEmit() -> bool {
  return rtParams.bounce + 1u < rtParams.maxDepth;
}

fn rtWriteRay(index: u32, ray: RtRayDesc, payload: Payload) {
  rtRays[index] = RtRayState(ray.origin, ray.tMin, ray.direction, min(ray.tMax, RT_FAR), rtPixel, ray.flags,
                             rtPackMask(ray), 0.0, RT_NO_HIT, RT_NO_HIT, 0.0, 0.0);
  rtPayloads[index] = payload;
}

// From raygen: a primary ray for the current pixel, into buffer A (which holds only these, so their
// count bounds them). No ray is counted by kind as it is stored (an atomic per ray on one word cost a
// quarter of GENERATE): PREP adds each round's counts, and the host derives secondary = traced -
// primary - shadow.
fn rtEmitPrimaryRay(ray: RtRayDesc, payload: Payload) {
  let slot = atomicAdd(&rtCounters[RT_COUNT_A], 1u);
  if (slot >= rtParams.rayCapacity) {
    atomicAdd(&rtCounters[RT_OVERFLOWED], 1u);
    return;
  }
  rtWriteRay(slot, ray, payload);
}

// From closesthit / miss: a ray for the current ray's pixel, traced in the next round. Rays with
// RT_FLAG_TERMINATE_ON_FIRST_HIT are shadow rays: stored from the top of the next buffer, the others
// from the bottom.
fn rtEmitRay(ray: RtRayDesc, payload: Payload) {
  if (!rtCanEmit()) {
    atomicAdd(&rtCounters[RT_PAST_MAX_DEPTH], 1u);
    return;
  }
  let buffer = 1u - rtParams.current;
  if (atomicAdd(&rtCounters[RT_TOTAL_A + buffer], 1u) >= rtParams.rayCapacity) {
    atomicAdd(&rtCounters[RT_OVERFLOWED], 1u);
    return;
  }
  // The two ends never meet: every ray that got here holds one of the rayCapacity places.
  var slot: u32;
  if ((ray.flags & RT_FLAG_TERMINATE_ON_FIRST_HIT) != 0u) {
    slot = rtParams.rayCapacity - 1u - atomicAdd(&rtCounters[RT_SHADOW_COUNT_A + buffer], 1u);
  } else {
    slot = atomicAdd(&rtCounters[buffer], 1u);
  }
  rtWriteRay(buffer * rtParams.rayCapacity + slot, ray, payload);
}

fn rtPathRays() -> u32 {
  return min(atomicLoad(&rtCounters[rtParams.current]), rtParams.rayCapacity);
}

fn rtLiveRays() -> u32 {
  let shadow = atomicLoad(&rtCounters[RT_SHADOW_COUNT_A + rtParams.current]);
  return min(rtPathRays() + min(shadow, rtParams.rayCapacity), rtParams.rayCapacity);
}

// Path rays are put in order twice per round by counting sorts of their slot numbers (the rays stay
// where SHADE stored them), written into rtCounters after the counter words:
//   before TRACE, by direction (RT_BINS cells of an octahedral map), so that neighbouring threads
//   follow similar paths through the BVH;
//   before SHADE, by what they hit (misses, then hits by material), keeping the direction order within
//   each group, so that neighbouring threads run the same shading code.
const RT_BINS: u32 = 64u;
const RT_SHADE_BINS: u32 = 16u;                      // misses, and hits by material id modulo 15
const RT_BIN_COUNTS: u32 = 12u;                      // after the counter words (kCounterWords)
const RT_BIN_CURSORS: u32 = RT_BIN_COUNTS + RT_BINS;
const RT_TRACE_ORDER: u32 = RT_BIN_CURSORS + RT_BINS; // rayCapacity words
// The shade order follows the trace order's rayCapacity words: rtShadeOrder().

fn rtShadeOrder() -> u32 {
  return RT_TRACE_ORDER + rtParams.rayCapacity;
}

fn rtDirectionBin(d: vec3f) -> u32 {
  let n = d / max(abs(d.x) + abs(d.y) + abs(d.z), 1e-30);
  var uv = n.xz;
  if (n.y < 0.0) {
    uv = (1.0 - abs(n.zx)) * select(vec2f(-1.0), vec2f(1.0), n.xz >= vec2f(0.0));
  }
  let cell = min(vec2u(clamp(uv * 0.5 + 0.5, vec2f(0.0), vec2f(1.0)) * 8.0), vec2u(7u));
  return cell.y * 8u + cell.x;
}

// What SHADE will run for the traced path ray in `slot`: 0 for a miss, 1 + material % 15 for a hit.
fn rtShadeBin(slot: u32) -> u32 {
  let ray = rtRays[rtParams.current * rtParams.rayCapacity + slot];
  if (ray.hitInstance == RT_NO_HIT) {
    return 0u;
  }
  let m = rtScene.meshWord + rtInstanceInfo(ray.hitInstance).y * RT_MESH_WORDS;
  let material = rtSceneData[rtScene.triangleMaterialWord + rtSceneData[m + 4u] + ray.hitPrimitive];
  return 1u + material % (RT_SHADE_BINS - 1u);
}

// The slot of path ray i in the order TRACE and SHADE take them. Round 0 is not sorted: primary rays
// arrive in pixel order, coherent already, and sorting them would crowd their atomics onto a few bins.
fn rtTraceSlot(i: u32) -> u32 {
  if (rtParams.bounce == 0u) {
    return i;
  }
  return atomicLoad(&rtCounters[RT_TRACE_ORDER + i]);
}

fn rtShadeSlot(i: u32) -> u32 {
  if (rtParams.bounce == 0u) {
    return i;
  }
  return atomicLoad(&rtCounters[rtShadeOrder() + i]);
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtGenerate(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtParams.tilePixels) {
    return;
  }
  rtPixel = rtParams.tileFirst + i;
  rtSampleShutter();
  raygen();
}

// Workgroups for `rays` threads as (x, y, 1) at `word` of the indirect arguments.
fn rtWriteGroups(word: u32, rays: u32) {
  let groups = (rays + RT_GROUP_SIZE - 1u) / RT_GROUP_SIZE;
  let x = min(groups, 65535u);
  rtIndirect[word] = x;
  rtIndirect[word + 1u] = select(1u, (groups + x - 1u) / x, x > 0u);
  rtIndirect[word + 2u] = 1u;
}

@compute @workgroup_size(1)
fn rtPrep() {
  let live = rtLiveRays();
  let path = rtPathRays();
  rtWriteGroups(0u, path);
  rtWriteGroups(4u, live - path);
  rtWriteGroups(8u, live);
  let next = 1u - rtParams.current;
  atomicStore(&rtCounters[next], 0u);
  atomicStore(&rtCounters[RT_SHADOW_COUNT_A + next], 0u);
  atomicStore(&rtCounters[RT_TOTAL_A + next], 0u);
  atomicAdd(&rtCounters[RT_TRACED], live);
  atomicAdd(&rtCounters[RT_EMITTED_SHADOW], live - path);
  if (rtParams.bounce == 0u) {
    atomicAdd(&rtCounters[RT_EMITTED_PRIMARY], live);
  }
}

fn rtTraceRay(index: u32, anyHit: bool) {
  let ray = rtRays[index];
  let hit = rtTraverse(rtDescOf(ray), anyHit);
  rtRays[index].hitT = hit.t;
  rtRays[index].hitInstance = hit.instance;
  rtRays[index].hitPrimitive = hit.primitive;
  rtRays[index].hitB1 = hit.b1;
  rtRays[index].hitB2 = hit.b2;
}

// The counting sorts: count per bin, first place per bin (one thread), then each slot to its place.
@compute @workgroup_size(RT_GROUP_SIZE)
fn rtSortForTraceCount(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i < rtPathRays()) {
    atomicAdd(&rtCounters[RT_BIN_COUNTS + rtDirectionBin(rtRays[rtParams.current * rtParams.rayCapacity + i].direction)], 1u);
  }
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtSortForTraceScatter(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i < rtPathRays()) {
    let bin = rtDirectionBin(rtRays[rtParams.current * rtParams.rayCapacity + i].direction);
    atomicStore(&rtCounters[RT_TRACE_ORDER + atomicAdd(&rtCounters[RT_BIN_CURSORS + bin], 1u)], i);
  }
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtSortForShadeCount(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i < rtPathRays()) {
    atomicAdd(&rtCounters[RT_BIN_COUNTS + rtShadeBin(rtTraceSlot(i))], 1u);
  }
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtSortForShadeScatter(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i < rtPathRays()) {
    let slot = rtTraceSlot(i);
    atomicStore(&rtCounters[rtShadeOrder() + atomicAdd(&rtCounters[RT_BIN_CURSORS + rtShadeBin(slot)], 1u)], slot);
  }
}

// Each bin's first place in the order; the counts go back to zero for the next sort.
@compute @workgroup_size(1)
fn rtSortPrefix() {
  var run = 0u;
  for (var b = 0u; b < RT_BINS; b++) {
    let count = atomicExchange(&rtCounters[RT_BIN_COUNTS + b], 0u);
    atomicStore(&rtCounters[RT_BIN_CURSORS + b], run);
    run += count;
  }
}

// TRACE runs as two dispatches, each with the traversal specialised for its kind: closest hits for
// path rays (from the bottom of the buffer, in direction order), any hit for shadow rays (from the top).
@compute @workgroup_size(RT_GROUP_SIZE)
fn rtTracePaths(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtPathRays()) {
    return;
  }
  rtTraceRay(rtParams.current * rtParams.rayCapacity + rtTraceSlot(i), false);
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtTraceShadows(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtLiveRays() - rtPathRays()) {
    return;
  }
  rtTraceRay(rtParams.current * rtParams.rayCapacity + rtParams.rayCapacity - 1u - i, true);
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtShade(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtLiveRays()) {
    return;
  }
  let path = rtPathRays();
  let index = rtParams.current * rtParams.rayCapacity +
              select(rtParams.rayCapacity - 1u - (i - path), rtShadeSlot(i), i < path);
  let ray = rtRays[index];
  let payload = rtPayloads[index];
  rtPixel = ray.pixel;
  rtCurrentTime = rtRayTime(ray);
  if (ray.hitInstance == RT_NO_HIT) {
    miss(payload, rtDescOf(ray));
  } else if ((ray.flags & RT_FLAG_SKIP_CLOSEST_HIT) == 0u) {
    closesthit(payload, rtMakeHit(ray));
  }
}
