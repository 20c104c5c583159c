// webgpu.h over navigator.gpu: the wgpu* functions rtwave.wasm imports, for the browser build.
// Objects live in a handle table (a handle is the wasm pointer the C code holds); descriptor structs
// are read from wasm memory at the offsets the module itself reports (rtw_webgpu_layout, computed by
// the compiler from include/rtwave/gpu/webgpu.h); futures are promises, which wgpuInstanceWaitAny
// awaits with the wasm stack suspended (JSPI: WebAssembly.Suspending).

const U64_MAX = (1n << 64n) - 1n;
// Firefox only: the 100 ms poll was measured there (BENCHMARKS.md); Chromium was not seen to need it.
const kPokeQueuesWhileWaiting = typeof navigator !== 'undefined' && /Firefox\//.test(navigator.userAgent);
const U32_MAX = 0xffffffff;
// A 64-bit argument arrives as a signed BigInt.
const unsigned64 = (v) => BigInt.asUintN(64, BigInt(v));

export class WebGpuImports {
  constructor() {
    this.objects = new Map();  // handle -> { value, refs }
    this.nextHandle = 1;
    this.futures = new Map();  // id -> { promise, settled, fire, mode }
    this.nextFuture = 1;
    this.wasm = null;
    this.L = null;  // { structs, enums }
  }

  // After instantiation: the exports (memory, table, rtw_alloc/rtw_free, rtw_webgpu_layout).
  attach(exports) {
    this.wasm = exports;
    this.L = JSON.parse(this.cString(exports.rtw_webgpu_layout()));
    const e = this.L.enums;
    const table = (prefix, names) => {
      const out = new Map();
      for (const [c, js] of Object.entries(names)) {
        const key = prefix + c;
        if (!(key in e)) throw new Error(`webgpu.js: ${key} is not in rtwave's webgpu.h`);
        out.set(e[key], js);
      }
      return out;
    };
    this.enumTo = {
      bufferBinding: table('WGPUBufferBindingType_', { Undefined: 'uniform', Uniform: 'uniform', Storage: 'storage', ReadOnlyStorage: 'read-only-storage' }),
      samplerBinding: table('WGPUSamplerBindingType_', { Undefined: 'filtering', Filtering: 'filtering', NonFiltering: 'non-filtering', Comparison: 'comparison' }),
      sampleType: table('WGPUTextureSampleType_', { Undefined: 'float', Float: 'float', UnfilterableFloat: 'unfilterable-float', Depth: 'depth', Sint: 'sint', Uint: 'uint' }),
      storageAccess: table('WGPUStorageTextureAccess_', { Undefined: 'write-only', WriteOnly: 'write-only', ReadOnly: 'read-only', ReadWrite: 'read-write' }),
      feature: table('WGPUFeatureName_', { TimestampQuery: 'timestamp-query', ShaderF16: 'shader-f16', Subgroups: 'subgroups', BGRA8UnormStorage: 'bgra8unorm-storage', Float32Filterable: 'float32-filterable', IndirectFirstInstance: 'indirect-first-instance' }),
      errorFilter: table('WGPUErrorFilter_', { Validation: 'validation', OutOfMemory: 'out-of-memory', Internal: 'internal' }),
      powerPreference: table('WGPUPowerPreference_', { LowPower: 'low-power', HighPerformance: 'high-performance' }),
      queryType: table('WGPUQueryType_', { Occlusion: 'occlusion', Timestamp: 'timestamp' }),
      textureAspect: table('WGPUTextureAspect_', { Undefined: 'all', All: 'all', StencilOnly: 'stencil-only', DepthOnly: 'depth-only' }),
      viewDimension: table('WGPUTextureViewDimension_', { '1D': '1d', '2D': '2d', '2DArray': '2d-array', Cube: 'cube', CubeArray: 'cube-array', '3D': '3d' }),
      textureFormat: table('WGPUTextureFormat_', { R32Float: 'r32float', RGBA8Unorm: 'rgba8unorm', RGBA8UnormSrgb: 'rgba8unorm-srgb', BGRA8Unorm: 'bgra8unorm', BGRA8UnormSrgb: 'bgra8unorm-srgb', RGBA16Float: 'rgba16float', RGBA32Float: 'rgba32float' }),
    };
    this.enumFrom = { feature: new Map([...this.enumTo.feature].map(([k, v]) => [v, k])) };
  }

  // ---- memory ----
  get view() {
    if (!this.dataView || this.dataView.buffer !== this.wasm.memory.buffer) this.dataView = new DataView(this.wasm.memory.buffer);
    return this.dataView;
  }
  get bytes() { return new Uint8Array(this.wasm.memory.buffer); }
  // The GPUQueues of the devices the module opened.
  queues() {
    const out = new Set();
    for (const { value } of this.objects.values()) if (value.queue) out.add(value.queue);
    return out;
  }
  u32(p) { return this.view.getUint32(p, true); }
  i32(p) { return this.view.getInt32(p, true); }
  u64(p) { return this.view.getBigUint64(p, true); }
  f64(p) { return this.view.getFloat64(p, true); }
  setU32(p, v) { this.view.setUint32(p, v >>> 0, true); }
  setU64(p, v) { this.view.setBigUint64(p, BigInt(v), true); }
  // A field's offset (and size) in a struct, from the layout the module reported.
  off(struct, field) {
    const s = this.L.structs[struct];
    if (!s || !(field in s)) throw new Error(`webgpu.js: ${struct}.${field} is not in the module's layout`);
    return s[field][0];
  }
  size(struct) { return this.L.structs[struct].$size; }
  field(p, struct, field) {
    const [o, n] = this.L.structs[struct]?.[field] ?? [];
    if (o === undefined) throw new Error(`webgpu.js: ${struct}.${field} is not in the module's layout`);
    if (n === 8) return Number(this.u64(p + o));
    if (n === 4) return this.u32(p + o);
    if (n === 2) return this.view.getUint16(p + o, true);
    return this.bytes[p + o];
  }
  // A 64-bit field as a size: undefined for the "whole" sentinel.
  size64(p, struct, field) {
    const v = this.u64(p + this.off(struct, field));
    return v === U64_MAX ? undefined : Number(v);
  }
  cString(p) {
    const b = this.bytes;
    let end = p;
    while (b[end] !== 0) ++end;
    return new TextDecoder().decode(b.subarray(p, end));
  }
  // A WGPUStringView at `p`: undefined when it is null.
  stringView(p) {
    const data = this.u32(p + this.off('WGPUStringView', 'data'));
    const length = this.u32(p + this.off('WGPUStringView', 'length'));
    if (data === 0) return undefined;
    if (length === U32_MAX) return this.cString(data);
    return new TextDecoder().decode(this.bytes.subarray(data, data + length));
  }
  label(p, struct) { return p === 0 ? undefined : this.stringView(p + this.off(struct, 'label')); }
  // Writes `text` as a WGPUStringView at `p`, its bytes in wasm memory the caller frees.
  putString(p, text) {
    const encoded = new TextEncoder().encode(text ?? '');
    const data = this.wasm.rtw_alloc(encoded.length + 1);
    this.bytes.set(encoded, data);
    this.bytes[data + encoded.length] = 0;
    this.setU32(p + this.off('WGPUStringView', 'data'), data);
    this.setU32(p + this.off('WGPUStringView', 'length'), encoded.length);
    return data;
  }
  // Calls back into wasm with a WGPUStringView argument (`callback(..., &view, ...)`).
  withStringView(text, use) {
    const view = this.wasm.rtw_alloc(this.size('WGPUStringView'));
    const data = this.putString(view, text);
    try { return use(view); } finally { this.wasm.rtw_free(data); this.wasm.rtw_free(view); }
  }
  fn(p) { return this.wasm.__indirect_function_table.get(p); }

  // ---- handles ----
  add(value) {
    const h = this.nextHandle++;
    this.objects.set(h, { value, refs: 1 });
    return h;
  }
  get(h) {
    if (h === 0) return undefined;
    const o = this.objects.get(h);
    if (!o) throw new Error(`webgpu.js: handle ${h} was released or never made`);
    return o.value;
  }
  release(h) {
    const o = this.objects.get(h);
    if (o && --o.refs === 0) this.objects.delete(h);
  }

  // ---- futures ----
  // `work` resolves to a function that runs the C callback; the callback runs when the C code waits
  // (or processes events), as webgpu.h's AllowProcessEvents and WaitAnyOnly modes say.
  future(work) {
    const id = this.nextFuture++;
    const entry = { settled: false, fire: null };
    entry.promise = work.then(
      (fire) => { entry.settled = true; entry.fire = fire; },
      (error) => { entry.settled = true; entry.fire = () => { throw error; }; });
    this.futures.set(id, entry);
    return BigInt(id);
  }
  fire(id) {
    const entry = this.futures.get(id);
    if (!entry || !entry.settled) return false;
    this.futures.delete(id);
    entry.fire();
    return true;
  }
  callbackInfo(p, struct) {
    return { callback: this.u32(p + this.off(struct, 'callback')), ud1: this.u32(p + this.off(struct, 'userdata1')), ud2: this.u32(p + this.off(struct, 'userdata2')) };
  }

  // ---- descriptors ----
  limitFields() { return Object.entries(this.L.structs.WGPULimits).filter(([name]) => name !== '$size'); }
  limitsFrom(gpuLimits, p) {
    for (const [name, [o, n]] of this.limitFields()) {
      if (!(name in gpuLimits)) continue;
      if (n === 8) this.setU64(p + o, gpuLimits[name]); else this.setU32(p + o, gpuLimits[name]);
    }
  }
  requiredLimits(p, adapter) {
    const out = {};
    if (p === 0) return out;
    for (const [name, [o, n]] of this.limitFields()) {
      if (!(name in adapter.limits)) continue;
      const v = n === 8 ? this.u64(p + o) : BigInt(this.u32(p + o));
      if (v === (n === 8 ? U64_MAX : BigInt(U32_MAX))) continue;  // undefined: the default
      out[name] = Number(v);
    }
    return out;
  }
  bindGroupLayoutEntry(p) {
    const S = 'WGPUBindGroupLayoutEntry';
    const e = this.L.enums;
    const entry = { binding: this.field(p, S, 'binding'), visibility: this.field(p, S, 'visibility') };
    const b = p + this.off(S, 'buffer');
    const bufferType = this.field(b, 'WGPUBufferBindingLayout', 'type');
    if (bufferType !== e.WGPUBufferBindingType_BindingNotUsed)
      entry.buffer = { type: this.enumTo.bufferBinding.get(bufferType), hasDynamicOffset: this.field(b, 'WGPUBufferBindingLayout', 'hasDynamicOffset') !== 0,
                       minBindingSize: this.field(b, 'WGPUBufferBindingLayout', 'minBindingSize') };
    const s = p + this.off(S, 'sampler');
    const samplerType = this.field(s, 'WGPUSamplerBindingLayout', 'type');
    if (samplerType !== e.WGPUSamplerBindingType_BindingNotUsed) entry.sampler = { type: this.enumTo.samplerBinding.get(samplerType) };
    const t = p + this.off(S, 'texture');
    const sampleType = this.field(t, 'WGPUTextureBindingLayout', 'sampleType');
    if (sampleType !== e.WGPUTextureSampleType_BindingNotUsed)
      entry.texture = { sampleType: this.enumTo.sampleType.get(sampleType), viewDimension: this.enumTo.viewDimension.get(this.field(t, 'WGPUTextureBindingLayout', 'viewDimension')) ?? '2d',
                        multisampled: this.field(t, 'WGPUTextureBindingLayout', 'multisampled') !== 0 };
    const st = p + this.off(S, 'storageTexture');
    const access = this.field(st, 'WGPUStorageTextureBindingLayout', 'access');
    if (access !== e.WGPUStorageTextureAccess_BindingNotUsed)
      entry.storageTexture = { access: this.enumTo.storageAccess.get(access), format: this.enumTo.textureFormat.get(this.field(st, 'WGPUStorageTextureBindingLayout', 'format')),
                               viewDimension: this.enumTo.viewDimension.get(this.field(st, 'WGPUStorageTextureBindingLayout', 'viewDimension')) ?? '2d' };
    return entry;
  }
  array(p, count, struct, read) {
    const out = [];
    for (let i = 0; i < count; ++i) out.push(read(p + i * this.size(struct)));
    return out;
  }
  handles(p, count) {
    const out = [];
    for (let i = 0; i < count; ++i) out.push(this.get(this.u32(p + 4 * i)));
    return out;
  }
  texelCopyTexture(p) {
    const S = 'WGPUTexelCopyTextureInfo', o = p + this.off(S, 'origin');
    return { texture: this.get(this.field(p, S, 'texture')).texture, mipLevel: this.field(p, S, 'mipLevel'),
             origin: { x: this.u32(o), y: this.u32(o + 4), z: this.u32(o + 8) }, aspect: this.enumTo.textureAspect.get(this.field(p, S, 'aspect')) };
  }
  texelCopyLayout(p) {
    const S = 'WGPUTexelCopyBufferLayout';
    return { offset: Number(this.u64(p + this.off(S, 'offset'))), bytesPerRow: this.field(p, S, 'bytesPerRow'), rowsPerImage: this.field(p, S, 'rowsPerImage') };
  }
  extent(p) { return { width: this.u32(p), height: this.u32(p + 4), depthOrArrayLayers: this.u32(p + 8) }; }

  // The import object's `env` functions.
  functions() {
    const self = this;
    const E = () => self.L.enums;
    const status = (ok) => ok ? E().WGPUStatus_Success : E().WGPUStatus_Error;
    const releasers = {};
    for (const kind of ['Adapter', 'BindGroup', 'BindGroupLayout', 'Buffer', 'CommandBuffer', 'CommandEncoder', 'ComputePassEncoder',
                        'ComputePipeline', 'Device', 'Instance', 'PipelineLayout', 'QuerySet', 'Queue', 'ShaderModule'])
      releasers[`wgpu${kind}Release`] = (h) => self.release(h);
    const functions = {
      ...releasers,
      wgpuCreateInstance: () => self.add({ kind: 'instance' }),
      wgpuInstanceProcessEvents: () => { for (const id of [...self.futures.keys()]) self.fire(id); },
      // Suspends the wasm caller until one of the futures is done (or the timeout passes).
      wgpuInstanceWaitAny: new WebAssembly.Suspending(async (instance, count, infosSigned, timeout) => {
        const infos = unsigned32(infosSigned);
        const timeoutNs = unsigned64(timeout);
        const S = 'WGPUFutureWaitInfo', size = self.size(S);
        const ids = [];
        for (let i = 0; i < count; ++i) ids.push(Number(self.u64(infos + i * size + self.off(S, 'future'))));
        const unknown = ids.find((id) => !self.futures.has(id));
        if (unknown !== undefined) return E().WGPUWaitStatus_Error;
        const pending = ids.map((id) => self.futures.get(id));
        if (!pending.some((f) => f.settled) && timeoutNs !== 0n) {
          const waits = [Promise.race(pending.map((f) => f.promise))];
          if (timeoutNs !== U64_MAX) waits.push(new Promise((r) => setTimeout(r, Number(timeoutNs / 1000000n))));
          // Firefox looks for finished GPU work from a 100 ms timer unless its queue is busy, so a
          // frame would cost at least one 100 ms step: an empty submit every 2 ms while rtwave waits
          // makes it cost what its GPU work costs (BENCHMARKS.md, "The browser build's waits").
          const poke = kPokeQueuesWhileWaiting ? setInterval(() => { for (const q of self.queues()) q.submit([]); }, 2) : null;
          try {
            await Promise.race(waits);
          } finally {
            if (poke !== null) clearInterval(poke);
          }
        }
        let any = false;
        ids.forEach((id, i) => {
          if (self.fire(id)) { self.setU32(infos + i * size + self.off(S, 'completed'), 1); any = true; }
        });
        return any ? E().WGPUWaitStatus_Success : E().WGPUWaitStatus_TimedOut;
      }),
      wgpuInstanceRequestAdapter: (instance, options, info) => {
        const cb = self.callbackInfo(info, 'WGPURequestAdapterCallbackInfo');
        const opts = {};
        if (options !== 0) {
          const S = 'WGPURequestAdapterOptions';
          const pref = self.enumTo.powerPreference.get(self.field(options, S, 'powerPreference'));
          if (pref) opts.powerPreference = pref;
          if (self.field(options, S, 'forceFallbackAdapter')) opts.forceFallbackAdapter = true;
        }
        const work = (navigator.gpu ? navigator.gpu.requestAdapter(opts) : Promise.reject(new Error('navigator.gpu is missing'))).then(
          (adapter) => () => self.withStringView('', (msg) =>
            self.fn(cb.callback)(adapter ? E().WGPURequestAdapterStatus_Success : E().WGPURequestAdapterStatus_Unavailable, adapter ? self.add({ adapter }) : 0, msg, cb.ud1, cb.ud2)),
          (error) => () => self.withStringView(String(error.message ?? error), (msg) => self.fn(cb.callback)(E().WGPURequestAdapterStatus_Error, 0, msg, cb.ud1, cb.ud2)));
        return self.future(work);
      },
      wgpuAdapterGetInfo: (h, p) => {
        const { adapter } = self.get(h);
        const info = adapter.info ?? {};
        const S = 'WGPUAdapterInfo';
        self.putString(p + self.off(S, 'vendor'), info.vendor);
        self.putString(p + self.off(S, 'architecture'), info.architecture);
        self.putString(p + self.off(S, 'device'), info.device);
        self.putString(p + self.off(S, 'description'), info.description || (adapter.isFallbackAdapter || info.isFallbackAdapter ? 'fallback adapter' : 'browser adapter'));
        self.setU32(p + self.off(S, 'backendType'), E().WGPUBackendType_WebGPU);
        // The browser says only whether the adapter is a fallback (CPU) one.
        self.setU32(p + self.off(S, 'adapterType'), (info.isFallbackAdapter || adapter.isFallbackAdapter) ? E().WGPUAdapterType_CPU : E().WGPUAdapterType_Unknown);
        self.setU32(p + self.off(S, 'vendorID'), 0);
        self.setU32(p + self.off(S, 'deviceID'), 0);
        self.setU32(p + self.off(S, 'subgroupMinSize'), info.subgroupMinSize ?? 0);
        self.setU32(p + self.off(S, 'subgroupMaxSize'), info.subgroupMaxSize ?? 0);
        return E().WGPUStatus_Success;
      },
      wgpuAdapterInfoFreeMembers: (p) => {
        for (const f of ['vendor', 'architecture', 'device', 'description'])
          self.wasm.rtw_free(self.u32(p + self.off('WGPUAdapterInfo', f) + self.off('WGPUStringView', 'data')));
      },
      wgpuAdapterGetLimits: (h, p) => { self.limitsFrom(self.get(h).adapter.limits, p); return E().WGPUStatus_Success; },
      wgpuAdapterGetFeatures: (h, p) => {
        const names = [...self.get(h).adapter.features].filter((f) => self.enumFrom.feature.has(f));
        const list = self.wasm.rtw_alloc(4 * Math.max(1, names.length));
        names.forEach((f, i) => self.setU32(list + 4 * i, self.enumFrom.feature.get(f)));
        self.setU32(p + self.off('WGPUSupportedFeatures', 'featureCount'), names.length);
        self.setU32(p + self.off('WGPUSupportedFeatures', 'features'), list);
      },
      wgpuSupportedFeaturesFreeMembers: (p) => self.wasm.rtw_free(self.u32(p + self.off('WGPUSupportedFeatures', 'features'))),
      wgpuAdapterRequestDevice: (h, desc, info) => {
        const { adapter } = self.get(h);
        const cb = self.callbackInfo(info, 'WGPURequestDeviceCallbackInfo');
        const S = 'WGPUDeviceDescriptor';
        const features = [];
        const count = self.field(desc, S, 'requiredFeatureCount'), list = self.field(desc, S, 'requiredFeatures');
        for (let i = 0; i < count; ++i) features.push(self.enumTo.feature.get(self.u32(list + 4 * i)));
        const lost = self.callbackInfo(desc + self.off(S, 'deviceLostCallbackInfo'), 'WGPUDeviceLostCallbackInfo');
        const uncaptured = self.callbackInfo(desc + self.off(S, 'uncapturedErrorCallbackInfo'), 'WGPUUncapturedErrorCallbackInfo');
        const label = self.label(desc, S);
        const work = adapter.requestDevice({ label, requiredFeatures: features, requiredLimits: self.requiredLimits(self.field(desc, S, 'requiredLimits'), adapter) }).then(
          (device) => () => {
            const handle = self.add({ device, queue: device.queue });
            const deviceSlot = self.wasm.rtw_alloc(4);
            self.setU32(deviceSlot, handle);
            if (uncaptured.callback !== 0)
              device.addEventListener('uncapturederror', (event) => {
                const type = event.error instanceof GPUValidationError ? E().WGPUErrorType_Validation
                  : event.error instanceof GPUOutOfMemoryError ? E().WGPUErrorType_OutOfMemory : E().WGPUErrorType_Internal;
                self.withStringView(event.error.message, (msg) => self.fn(uncaptured.callback)(deviceSlot, type, msg, uncaptured.ud1, uncaptured.ud2));
              });
            if (lost.callback !== 0)
              device.lost.then((l) => self.withStringView(l.message, (msg) =>
                self.fn(lost.callback)(deviceSlot, l.reason === 'destroyed' ? E().WGPUDeviceLostReason_Destroyed : E().WGPUDeviceLostReason_Unknown, msg, lost.ud1, lost.ud2)));
            self.withStringView('', (msg) => self.fn(cb.callback)(E().WGPURequestDeviceStatus_Success, handle, msg, cb.ud1, cb.ud2));
          },
          (error) => () => self.withStringView(String(error.message ?? error), (msg) => self.fn(cb.callback)(E().WGPURequestDeviceStatus_Error, 0, msg, cb.ud1, cb.ud2)));
        return self.future(work);
      },
      wgpuDeviceGetQueue: (h) => self.add({ queue: self.get(h).queue }),
      wgpuDeviceGetLimits: (h, p) => { self.limitsFrom(self.get(h).device.limits, p); return E().WGPUStatus_Success; },
      wgpuDevicePushErrorScope: (h, filter) => self.get(h).device.pushErrorScope(self.enumTo.errorFilter.get(filter)),
      wgpuDevicePopErrorScope: (h, info) => {
        const cb = self.callbackInfo(info, 'WGPUPopErrorScopeCallbackInfo');
        const work = self.get(h).device.popErrorScope().then((error) => () => {
          const type = !error ? E().WGPUErrorType_NoError : error instanceof GPUValidationError ? E().WGPUErrorType_Validation
            : error instanceof GPUOutOfMemoryError ? E().WGPUErrorType_OutOfMemory : E().WGPUErrorType_Internal;
          self.withStringView(error ? error.message : '', (msg) => self.fn(cb.callback)(E().WGPUPopErrorScopeStatus_Success, type, msg, cb.ud1, cb.ud2));
        }, (error) => () => self.withStringView(String(error.message ?? error), (msg) =>
          self.fn(cb.callback)(E().WGPUPopErrorScopeStatus_Error, E().WGPUErrorType_Unknown, msg, cb.ud1, cb.ud2)));
        return self.future(work);
      },
      wgpuDeviceCreateBuffer: (h, desc) => {
        const S = 'WGPUBufferDescriptor';
        const buffer = self.get(h).device.createBuffer({ label: self.label(desc, S), usage: self.field(desc, S, 'usage'), size: self.field(desc, S, 'size'),
                                                         mappedAtCreation: self.field(desc, S, 'mappedAtCreation') !== 0 });
        return self.add({ buffer, ranges: [] });
      },
      wgpuBufferMapAsync: (h, mode, offset, size, info) => {
        const cb = self.callbackInfo(info, 'WGPUBufferMapCallbackInfo');
        const m = Number(mode);  // WGPUMapMode is 64-bit: a BigInt here
        const gpuMode = (m & E().WGPUMapMode_Read ? GPUMapMode.READ : 0) | (m & E().WGPUMapMode_Write ? GPUMapMode.WRITE : 0);
        const work = self.get(h).buffer.mapAsync(gpuMode, offset, size === U32_MAX ? undefined : size).then(
          () => () => self.withStringView('', (msg) => self.fn(cb.callback)(E().WGPUMapAsyncStatus_Success, msg, cb.ud1, cb.ud2)),
          (error) => () => self.withStringView(String(error.message ?? error), (msg) => self.fn(cb.callback)(E().WGPUMapAsyncStatus_Error, msg, cb.ud1, cb.ud2)));
        return self.future(work);
      },
      // A copy of the mapped bytes in wasm memory, freed at unmap.
      wgpuBufferGetConstMappedRange: (h, offset, size) => {
        const b = self.get(h);
        const range = b.buffer.getMappedRange(offset, size === U32_MAX ? undefined : size);
        const p = self.wasm.rtw_alloc(Math.max(1, range.byteLength));
        self.bytes.set(new Uint8Array(range), p);
        b.ranges.push(p);
        return p;
      },
      wgpuBufferUnmap: (h) => {
        const b = self.get(h);
        for (const p of b.ranges) self.wasm.rtw_free(p);
        b.ranges = [];
        b.buffer.unmap();
      },
      wgpuDeviceCreateShaderModule: (h, desc) => {
        const S = 'WGPUShaderModuleDescriptor';
        let chain = self.field(desc, S, 'nextInChain');
        let code;
        while (chain !== 0) {
          if (self.field(chain, 'WGPUChainedStruct', 'sType') === E().WGPUSType_ShaderSourceWGSL) code = self.stringView(chain + self.off('WGPUShaderSourceWGSL', 'code'));
          chain = self.field(chain, 'WGPUChainedStruct', 'next');
        }
        if (code === undefined) throw new Error('webgpu.js: wgpuDeviceCreateShaderModule without WGSL (only WGSL is supported)');
        return self.add({ module: self.get(h).device.createShaderModule({ label: self.label(desc, S), code }) });
      },
      wgpuShaderModuleGetCompilationInfo: (h, info) => {
        const cb = self.callbackInfo(info, 'WGPUCompilationInfoCallbackInfo');
        const work = self.get(h).module.getCompilationInfo().then((ci) => () => {
          const M = 'WGPUCompilationMessage', size = self.size(M);
          const messages = self.wasm.rtw_alloc(size * Math.max(1, ci.messages.length));
          self.bytes.fill(0, messages, messages + size * Math.max(1, ci.messages.length));
          const strings = [];
          ci.messages.forEach((m, i) => {
            const p = messages + i * size;
            strings.push(self.putString(p + self.off(M, 'message'), m.message));
            self.setU32(p + self.off(M, 'type'), m.type === 'error' ? E().WGPUCompilationMessageType_Error : m.type === 'warning' ? E().WGPUCompilationMessageType_Warning : E().WGPUCompilationMessageType_Info);
            self.setU64(p + self.off(M, 'lineNum'), m.lineNum);
            self.setU64(p + self.off(M, 'linePos'), m.linePos);
            self.setU64(p + self.off(M, 'offset'), m.offset);
            self.setU64(p + self.off(M, 'length'), m.length);
          });
          const C = 'WGPUCompilationInfo';
          const infoPtr = self.wasm.rtw_alloc(self.size(C));
          self.bytes.fill(0, infoPtr, infoPtr + self.size(C));
          self.setU32(infoPtr + self.off(C, 'messageCount'), ci.messages.length);
          self.setU32(infoPtr + self.off(C, 'messages'), messages);
          try { self.fn(cb.callback)(E().WGPUCompilationInfoRequestStatus_Success, infoPtr, cb.ud1, cb.ud2); }
          finally { for (const s of strings) self.wasm.rtw_free(s); self.wasm.rtw_free(messages); self.wasm.rtw_free(infoPtr); }
        });
        return self.future(work);
      },
      wgpuDeviceCreateBindGroupLayout: (h, desc) => {
        const S = 'WGPUBindGroupLayoutDescriptor';
        const entries = self.array(self.field(desc, S, 'entries'), self.field(desc, S, 'entryCount'), 'WGPUBindGroupLayoutEntry', (p) => self.bindGroupLayoutEntry(p));
        return self.add({ layout: self.get(h).device.createBindGroupLayout({ label: self.label(desc, S), entries }) });
      },
      wgpuDeviceCreateBindGroup: (h, desc) => {
        const S = 'WGPUBindGroupDescriptor', B = 'WGPUBindGroupEntry';
        const entries = self.array(self.field(desc, S, 'entries'), self.field(desc, S, 'entryCount'), B, (p) => {
          const binding = self.field(p, B, 'binding');
          const buffer = self.field(p, B, 'buffer'), view = self.field(p, B, 'textureView'), sampler = self.field(p, B, 'sampler');
          if (buffer !== 0) return { binding, resource: { buffer: self.get(buffer).buffer, offset: Number(self.u64(p + self.off(B, 'offset'))), size: self.size64(p, B, 'size') } };
          if (view !== 0) return { binding, resource: self.get(view).view };
          return { binding, resource: self.get(sampler).sampler };
        });
        return self.add({ group: self.get(h).device.createBindGroup({ label: self.label(desc, S), layout: self.get(self.field(desc, S, 'layout')).layout, entries }) });
      },
      wgpuDeviceCreatePipelineLayout: (h, desc) => {
        const S = 'WGPUPipelineLayoutDescriptor';
        const layouts = self.handles(self.field(desc, S, 'bindGroupLayouts'), self.field(desc, S, 'bindGroupLayoutCount')).map((o) => o.layout);
        return self.add({ layout: self.get(h).device.createPipelineLayout({ label: self.label(desc, S), bindGroupLayouts: layouts }) });
      },
      wgpuDeviceCreateComputePipeline: (h, desc) => {
        const S = 'WGPUComputePipelineDescriptor', C = 'WGPUComputeState', K = 'WGPUConstantEntry';
        const c = desc + self.off(S, 'compute');
        const constants = {};
        self.array(self.field(c, C, 'constants'), self.field(c, C, 'constantCount'), K, (p) => { constants[self.stringView(p + self.off(K, 'key'))] = self.f64(p + self.off(K, 'value')); });
        const layout = self.field(desc, S, 'layout');
        const pipeline = self.get(h).device.createComputePipeline({
          label: self.label(desc, S), layout: layout === 0 ? 'auto' : self.get(layout).layout,
          compute: { module: self.get(self.field(c, C, 'module')).module, entryPoint: self.stringView(c + self.off(C, 'entryPoint')), constants } });
        return self.add({ pipeline });
      },
      wgpuDeviceCreateQuerySet: (h, desc) => {
        const S = 'WGPUQuerySetDescriptor';
        return self.add({ querySet: self.get(h).device.createQuerySet({ label: self.label(desc, S), type: self.enumTo.queryType.get(self.field(desc, S, 'type')), count: self.field(desc, S, 'count') }) });
      },
      wgpuDeviceCreateCommandEncoder: (h, desc) => self.add({ encoder: self.get(h).device.createCommandEncoder({ label: self.label(desc, 'WGPUCommandEncoderDescriptor') }) }),
      wgpuCommandEncoderBeginComputePass: (h, desc) => {
        const S = 'WGPUComputePassDescriptor', T = 'WGPUPassTimestampWrites';
        const d = { label: self.label(desc, S) };
        const tw = desc === 0 ? 0 : self.field(desc, S, 'timestampWrites');
        if (tw !== 0) {
          d.timestampWrites = { querySet: self.get(self.field(tw, T, 'querySet')).querySet };
          const b = self.field(tw, T, 'beginningOfPassWriteIndex'), e = self.field(tw, T, 'endOfPassWriteIndex');
          if (b !== U32_MAX) d.timestampWrites.beginningOfPassWriteIndex = b;
          if (e !== U32_MAX) d.timestampWrites.endOfPassWriteIndex = e;
        }
        return self.add({ pass: self.get(h).encoder.beginComputePass(d) });
      },
      wgpuCommandEncoderClearBuffer: (h, buffer, offset, size) =>
        self.get(h).encoder.clearBuffer(self.get(buffer).buffer, Number(offset), unsigned64(size) === U64_MAX ? undefined : Number(size)),
      wgpuCommandEncoderCopyBufferToBuffer: (h, src, srcOffset, dst, dstOffset, size) =>
        self.get(h).encoder.copyBufferToBuffer(self.get(src).buffer, Number(srcOffset), self.get(dst).buffer, Number(dstOffset), Number(size)),
      wgpuCommandEncoderCopyBufferToTexture: (h, src, dst, size) => {
        const S = 'WGPUTexelCopyBufferInfo';
        self.get(h).encoder.copyBufferToTexture({ buffer: self.get(self.field(src, S, 'buffer')).buffer, ...self.texelCopyLayout(src + self.off(S, 'layout')) },
                                                self.texelCopyTexture(dst), self.extent(size));
      },
      wgpuCommandEncoderResolveQuerySet: (h, querySet, first, count, dst, offset) =>
        self.get(h).encoder.resolveQuerySet(self.get(querySet).querySet, first, count, self.get(dst).buffer, Number(offset)),
      wgpuCommandEncoderFinish: (h, desc) => self.add({ commands: self.get(h).encoder.finish({ label: self.label(desc, 'WGPUCommandBufferDescriptor') }) }),
      wgpuComputePassEncoderSetPipeline: (h, pipeline) => self.get(h).pass.setPipeline(self.get(pipeline).pipeline),
      wgpuComputePassEncoderSetBindGroup: (h, index, group, count, offsets) => {
        const dynamic = [];
        for (let i = 0; i < count; ++i) dynamic.push(self.u32(offsets + 4 * i));
        self.get(h).pass.setBindGroup(index, group === 0 ? null : self.get(group).group, dynamic);
      },
      wgpuComputePassEncoderDispatchWorkgroups: (h, x, y, z) => self.get(h).pass.dispatchWorkgroups(x, y, z),
      wgpuComputePassEncoderDispatchWorkgroupsIndirect: (h, buffer, offset) => self.get(h).pass.dispatchWorkgroupsIndirect(self.get(buffer).buffer, Number(offset)),
      wgpuComputePassEncoderEnd: (h) => self.get(h).pass.end(),
      wgpuQueueSubmit: (h, count, list) => self.get(h).queue.submit(self.handles(list, count).map((o) => o.commands)),
      wgpuQueueWriteBuffer: (h, buffer, offset, data, size) =>
        self.get(h).queue.writeBuffer(self.get(buffer).buffer, Number(offset), self.wasm.memory.buffer, data, size),
      wgpuQueueOnSubmittedWorkDone: (h, info) => {
        const cb = self.callbackInfo(info, 'WGPUQueueWorkDoneCallbackInfo');
        const work = self.get(h).queue.onSubmittedWorkDone().then(() => () => self.fn(cb.callback)(E().WGPUQueueWorkDoneStatus_Success, cb.ud1, cb.ud2),
                                                                  () => () => self.fn(cb.callback)(E().WGPUQueueWorkDoneStatus_Error, cb.ud1, cb.ud2));
        return self.future(work);
      },
    };
    // wasm passes pointers and sizes as i32, which JS sees signed: past 2 GiB of memory they turn
    // negative. Every argument of these functions is unsigned (no import takes a float or a signed
    // integer), so each goes through >>> 0.
    return Object.fromEntries(Object.entries(functions).map(([name, f]) => [name, typeof f === 'function' ? (...args) => f(...args.map(unsigned32)) : f]));
  }
}

const unsigned32 = (v) => (typeof v === 'number' && v < 0 ? v >>> 0 : v);
