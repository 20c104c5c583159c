// The wavefront pipeline's kernels (SPEC §4), appended with rt_scene.wgsl and rt_stages.wgsl after
// the user's code, which declares `struct Payload`, `fn raygen()`,
// `fn closesthit(payload: Payload, hit: RtHit)`, `fn miss(payload: Payload, ray: RtRayDesc)` and
// optionally `fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f`.
//
//   rtGenerate  one thread per pixel of the tile: raygen()
//   rtPrep      one thread: indirect arguments from the live ray count; zeroes the next count
//   rtTrace     one thread per live ray (indirect): traversal only, no user code
//   rtShade     one thread per live ray (indirect): closesthit() or miss()
//   rtResolve   (rt_stages.wgsl) one thread per pixel of the tile: resolve()

@group(2) @binding(0) var<storage, read_write> rtIndirect: array<u32, 4>;  // bound by rtPrep only

fn rtBounce() -> u32 {
  return rtParams.bounce;
}

// Whether a ray emitted now will be traced (false in the last round).
fn rtCanEmit() -> bool {
  return rtParams.bounce + 1u < rtParams.maxDepth;
}

// Stores a ray and its payload in `buffer`. Only shadow rays are counted here: primary and traced rays
// are counted once per round by PREP (an atomic per ray on one word cost a quarter of GENERATE), and
// the host derives secondary = traced - primary - shadow.
fn rtStoreRay(buffer: u32, ray: RtRayDesc, payload: Payload, shadow: bool) {
  let slot = atomicAdd(&rtCounters[buffer], 1u);
  if (slot >= rtParams.rayCapacity) {
    atomicAdd(&rtCounters[RT_OVERFLOWED], 1u);
    return;
  }
  let index = buffer * rtParams.rayCapacity + slot;
  rtRays[index] = RtRayState(ray.origin, ray.tMin, ray.direction, min(ray.tMax, RT_FAR), rtPixel, ray.flags,
                             ray.mask, 0.0, RT_NO_HIT, RT_NO_HIT, 0.0, 0.0);
  rtPayloads[index] = payload;
  if (shadow) {
    atomicAdd(&rtCounters[RT_EMITTED_SHADOW], 1u);
  }
}

// From raygen: a primary ray for the current pixel.
fn rtEmitPrimaryRay(ray: RtRayDesc, payload: Payload) {
  rtStoreRay(RT_COUNT_A, ray, payload, false);
}

// From closesthit / miss: a ray for the current ray's pixel, traced in the next round. Rays with
// RT_FLAG_TERMINATE_ON_FIRST_HIT count as shadow rays.
fn rtEmitRay(ray: RtRayDesc, payload: Payload) {
  if (!rtCanEmit()) {
    atomicAdd(&rtCounters[RT_PAST_MAX_DEPTH], 1u);
    return;
  }
  rtStoreRay(1u - rtParams.current, ray, payload, (ray.flags & RT_FLAG_TERMINATE_ON_FIRST_HIT) != 0u);
}

fn rtLiveRays() -> u32 {
  return min(atomicLoad(&rtCounters[rtParams.current]), rtParams.rayCapacity);
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtGenerate(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtParams.tilePixels) {
    return;
  }
  rtPixel = rtParams.tileFirst + i;
  raygen();
}

@compute @workgroup_size(1)
fn rtPrep() {
  let live = rtLiveRays();
  let groups = (live + RT_GROUP_SIZE - 1u) / RT_GROUP_SIZE;
  let x = min(groups, 65535u);
  rtIndirect[0] = x;
  rtIndirect[1] = select(1u, (groups + x - 1u) / x, x > 0u);
  rtIndirect[2] = 1u;
  atomicStore(&rtCounters[1u - rtParams.current], 0u);
  atomicAdd(&rtCounters[RT_TRACED], live);
  if (rtParams.bounce == 0u) {
    atomicAdd(&rtCounters[RT_EMITTED_PRIMARY], live);
  }
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtTrace(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtLiveRays()) {
    return;
  }
  let index = rtParams.current * rtParams.rayCapacity + i;
  let ray = rtRays[index];
  let hit = rtTraverse(rtDescOf(ray), (ray.flags & RT_FLAG_TERMINATE_ON_FIRST_HIT) != 0u);
  rtRays[index].hitT = hit.t;
  rtRays[index].hitInstance = hit.instance;
  rtRays[index].hitPrimitive = hit.primitive;
  rtRays[index].hitB1 = hit.b1;
  rtRays[index].hitB2 = hit.b2;
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtShade(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtLiveRays()) {
    return;
  }
  let index = rtParams.current * rtParams.rayCapacity + i;
  let ray = rtRays[index];
  let payload = rtPayloads[index];
  rtPixel = ray.pixel;
  if (ray.hitInstance == RT_NO_HIT) {
    miss(payload, rtDescOf(ray));
  } else if ((ray.flags & RT_FLAG_SKIP_CLOSEST_HIT) == 0u) {
    closesthit(payload, rtMakeHit(ray));
  }
}
