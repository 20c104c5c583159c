// The megakernel: the design the wavefront pipeline replaced, kept for A/B measurements. One thread
// per pixel runs raygen, then pops its rays from a private stack, traces each inline and shades it
// there, until none is left; rays emitted at depth maxDepth - 1 are counted, not traced. The user's
// stages run unchanged: the same API, the same exact accumulation, so a deterministic program renders
// the same image in both modes.

const RT_MEGA_STACK: u32 = 8u;  // rays one thread holds at once; more are counted as overflowed

struct RtQueued {
  ray: RtRayState,
  payload: Payload,
  depth: u32,
}

var<private> rtStack: array<RtQueued, RT_MEGA_STACK>;
var<private> rtStacked: u32;
var<private> rtDepth: u32;  // depth of the ray being shaded

fn rtBounce() -> u32 {
  return rtDepth;
}

// Whether a ray emitted now will be traced (false at depth maxDepth - 1).
fn rtCanEmit() -> bool {
  return rtDepth + 1u < rtParams.maxDepth;
}

fn rtPush(ray: RtRayDesc, payload: Payload, depth: u32, kindCounter: u32) {
  if (rtStacked >= RT_MEGA_STACK) {
    atomicAdd(&rtCounters[RT_OVERFLOWED], 1u);
    return;
  }
  rtStack[rtStacked] = RtQueued(RtRayState(ray.origin, ray.tMin, ray.direction, min(ray.tMax, RT_FAR), rtPixel, ray.flags,
                                           rtPackMask(ray), 0.0, RT_NO_HIT, RT_NO_HIT, 0.0, 0.0), payload, depth);
  rtStacked++;
  atomicAdd(&rtCounters[kindCounter], 1u);
}

fn rtEmitPrimaryRay(ray: RtRayDesc, payload: Payload) {
  rtPush(ray, payload, 0u, RT_EMITTED_PRIMARY);
}

fn rtEmitRay(ray: RtRayDesc, payload: Payload) {
  if (!rtCanEmit()) {
    atomicAdd(&rtCounters[RT_PAST_MAX_DEPTH], 1u);
    return;
  }
  let shadow = (ray.flags & RT_FLAG_TERMINATE_ON_FIRST_HIT) != 0u;
  rtPush(ray, payload, rtDepth + 1u, select(RT_EMITTED_SECONDARY, RT_EMITTED_SHADOW, shadow));
}

@compute @workgroup_size(RT_GROUP_SIZE)
fn rtMegakernel(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = rtThreadIndex(gid, groups);
  if (i >= rtParams.tilePixels) {
    return;
  }
  rtPixel = rtParams.tileFirst + i;
  rtDepth = 0u;
  rtStacked = 0u;
  rtSampleShutter();
  raygen();
  var traced = 0u;
  while (rtStacked > 0u) {
    rtStacked--;
    var ray = rtStack[rtStacked].ray;
    let payload = rtStack[rtStacked].payload;
    rtDepth = rtStack[rtStacked].depth;
    let hit = rtTraverse(rtDescOf(ray), (ray.flags & RT_FLAG_TERMINATE_ON_FIRST_HIT) != 0u);
    traced++;
    ray.hitT = hit.t;
    ray.hitInstance = hit.instance;
    ray.hitPrimitive = hit.primitive;
    ray.hitB1 = hit.b1;
    ray.hitB2 = hit.b2;
    rtCurrentTime = rtRayTime(ray);
    if (ray.hitInstance == RT_NO_HIT) {
      miss(payload, rtDescOf(ray));
    } else if ((ray.flags & RT_FLAG_SKIP_CLOSEST_HIT) == 0u) {
      closesthit(payload, rtMakeHit(ray));
    }
  }
  atomicAdd(&rtCounters[RT_TRACED], traced);
}
