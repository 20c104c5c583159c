// The usage-scope proof the wavefront pipeline relies on (SPEC §4):
//   seed    - emits a data-dependent subset of 0..N-1 into queue 0 with an atomic counter;
//   prep    - one thread: turns the live count of the current queue into dispatchWorkgroupsIndirect
//             arguments, logs it, and zeroes the next queue's counter;
//   consume - dispatched indirectly: processes exactly the live items and re-emits some of them.
// The indirect arguments live in group 2, bound only by prep, so no dispatch that consumes them as
// INDIRECT has them bound writable.

const GROUP_SIZE: u32 = 64u;

struct Params {
  round: u32,     // 0-based round index
  current: u32,   // queue read this round (0 or 1); the other one is written
  capacity: u32,  // items per queue
  seedCount: u32, // N
}

@group(0) @binding(0) var<uniform> params: Params;

// queues[q * capacity + i]: item i of queue q.
@group(1) @binding(0) var<storage, read_write> queues: array<u32>;
// counters[0..1]: live count of queue 0 / 1; counters[2 + r]: count consumed in round r.
@group(1) @binding(1) var<storage, read_write> counters: array<atomic<u32>>;
// visits[item]: how many rounds processed the item.
@group(1) @binding(2) var<storage, read_write> visits: array<atomic<u32>>;

@group(2) @binding(0) var<storage, read_write> indirectArgs: array<u32, 3>;

fn hash(x: u32) -> u32 {
  var h = x * 0x9E3779B1u;
  h ^= h >> 15u;
  h *= 0x85EBCA77u;
  h ^= h >> 13u;
  return h;
}

fn push(queue: u32, item: u32) {
  let slot = atomicAdd(&counters[queue], 1u);
  queues[queue * params.capacity + slot] = item;
}

@compute @workgroup_size(GROUP_SIZE)
fn seed(@builtin(global_invocation_id) gid: vec3u) {
  let i = gid.x;
  if (i < params.seedCount && hash(i) % 3u != 0u) {
    push(0u, i);
  }
}

@compute @workgroup_size(1)
fn prep() {
  let live = atomicLoad(&counters[params.current]);
  indirectArgs[0] = (live + GROUP_SIZE - 1u) / GROUP_SIZE;
  indirectArgs[1] = 1u;
  indirectArgs[2] = 1u;
  atomicStore(&counters[2u + params.round], live);
  atomicStore(&counters[1u - params.current], 0u);
}

@compute @workgroup_size(GROUP_SIZE)
fn consume(@builtin(global_invocation_id) gid: vec3u) {
  let i = gid.x;
  if (i >= atomicLoad(&counters[2u + params.round])) {
    return;
  }
  let item = queues[params.current * params.capacity + i];
  atomicAdd(&visits[item], 1u);
  if (hash(item ^ (params.round * 0x27D4EB2Fu)) % 4u != 0u) {
    push(1u - params.current, item);
  }
}
