// Traces a buffer of rays with rtwave's ray query and stores every hit record (closest or any).
struct TestRay {
  origin: vec3f,
  tMin: f32,
  direction: vec3f,
  tMax: f32,
}

struct Params {
  count: u32,
  anyHit: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rays: array<TestRay>;
@group(0) @binding(2) var<storage, read_write> hits: array<RtHitRecord>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = gid.x + gid.y * groups.x * 64u;
  if (i >= params.count) {
    return;
  }
  var ray = rtRay(rays[i].origin, rays[i].direction);
  ray.tMin = rays[i].tMin;
  ray.tMax = rays[i].tMax;
  if (params.anyHit != 0u) {
    var record = rtMissRecord(ray.tMax);
    if (rtTraceAny(ray)) {
      record.instance = 0u;
    }
    hits[i] = record;
  } else {
    hits[i] = rtTraceClosest(ray);
  }
}
