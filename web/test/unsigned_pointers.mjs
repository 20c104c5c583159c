// webgpu.js reads the wasm module's pointers and sizes unsigned: wasm passes them as i32, which JS sees
// negative once the module's memory passes 2 GiB, and every import once failed from there on. Runs
// in Node (no browser, no GPU): the imports are called with stub objects, and what reaches them is
// checked. Prints "N passed, N failed".
//   node web/test/unsigned_pointers.mjs
// Node 20 has no JavaScript Promise Integration; the suspending wait is not called here.
WebAssembly.Suspending ??= class { constructor(f) { this.f = f; } };
const { WebGpuImports } = await import('../site/webgpu.js');

let passed = 0, failed = 0;
function check(ok, what, detail) {
  console.log(`${ok ? 'PASS' : 'FAIL'} ${what}${ok ? '' : `: ${detail}`}`);
  if (ok) ++passed; else ++failed;
}

const gpu = new WebGpuImports();
const seen = {};
// Handles 1 (a queue) and 2 (a buffer), as the module would hold them.
gpu.objects.set(1, { value: { queue: { writeBuffer: (buffer, offset, memory, data, size) => Object.assign(seen, { data, size }) } }, refs: 1 });
gpu.objects.set(2, { value: { buffer: {} }, refs: 1 });
gpu.wasm = { memory: { buffer: new ArrayBuffer(16) } };
const f = gpu.functions();

// A pointer at 3 GiB and a size of 2^31 + 4, as i32 arguments.
f.wgpuQueueWriteBuffer(1, 2, 0n, (3 * 2 ** 30) | 0, (2 ** 31 + 4) | 0);
check(seen.data === 3 * 2 ** 30, 'a data pointer past 2 GiB reaches writeBuffer unsigned', `got ${seen.data}`);
check(seen.size === 2 ** 31 + 4, 'a size past 2 GiB reaches writeBuffer unsigned', `got ${seen.size}`);
f.wgpuQueueWriteBuffer(1, 2, 0n, 4096, 16);
check(seen.data === 4096 && seen.size === 16, 'small pointers and sizes pass unchanged', `got ${seen.data}, ${seen.size}`);
const wrapped = Object.entries(f).filter(([, v]) => typeof v !== 'function').map(([k]) => k);
check(wrapped.length === 1 && wrapped[0] === 'wgpuInstanceWaitAny', 'every import but the suspending wait goes through the unsigned wrapper',
      `not functions: ${wrapped.join(', ')}`);

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
