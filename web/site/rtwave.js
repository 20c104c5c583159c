// rtwave in the browser: loads rtwave.wasm (the C++ library built for wasm32-wasi), gives it
// webgpu.h over navigator.gpu (webgpu.js) and the few WASI calls libc makes, and wraps its entry
// points (web/src/rtwave_web.cpp) as async methods. C++ errors arrive as RtwaveError with the
// native build's message.
import { WebGpuImports } from './webgpu.js';

export class RtwaveError extends Error {
  constructor(message) { super(message); this.name = 'RtwaveError'; }
}

// Why this browser cannot run rtwave, or null when it can.
export function missingWebGpu() {
  if (typeof navigator === 'undefined' || !navigator.gpu)
    return 'This browser has no WebGPU (navigator.gpu is missing). Use Chromium with --enable-unsafe-webgpu on Linux, '
      + 'or Firefox with dom.webgpu.enabled = true.';
  if (typeof WebAssembly.Suspending !== 'function' || typeof WebAssembly.promising !== 'function')
    return 'This browser has WebGPU but not JavaScript Promise Integration (WebAssembly.Suspending), which rtwave needs '
      + 'to wait for the GPU; Chromium 137+ and Firefox 139+ have it.';
  return null;
}

// The WASI calls libc's start-up, clocks and stderr make; there are no files.
function wasiImports(memory, onLine) {
  const EBADF = 8, ENOSYS = 52;
  const partial = { 1: '', 2: '' };
  return {
    fd_write(fd, iovs, count, written) {
      const view = new DataView(memory().buffer);
      let total = 0;
      for (let i = 0; i < count; ++i) {
        const p = view.getUint32(iovs + 8 * i, true), n = view.getUint32(iovs + 8 * i + 4, true);
        if (fd === 1 || fd === 2) partial[fd] += new TextDecoder().decode(new Uint8Array(memory().buffer, p, n));
        total += n;
      }
      for (const f of [1, 2]) {
        let nl;
        while ((nl = partial[f].indexOf('\n')) >= 0) { onLine(f, partial[f].slice(0, nl)); partial[f] = partial[f].slice(nl + 1); }
      }
      view.setUint32(written, total, true);
      return fd === 1 || fd === 2 ? 0 : EBADF;
    },
    clock_time_get(id, precision, out) {
      const ns = id === 0 ? BigInt(Date.now()) * 1000000n : BigInt(Math.round(performance.now() * 1e6));
      new DataView(memory().buffer).setBigUint64(out, ns, true);
      return 0;
    },
    environ_sizes_get(count, size) {
      const v = new DataView(memory().buffer);
      v.setUint32(count, 0, true);
      v.setUint32(size, 0, true);
      return 0;
    },
    environ_get() { return 0; },
    proc_exit(code) { throw new RtwaveError(`rtwave.wasm exited (status ${code})`); },
    fd_close: () => EBADF, fd_fdstat_get: () => EBADF, fd_fdstat_set_flags: () => EBADF, fd_prestat_get: () => EBADF,
    fd_prestat_dir_name: () => EBADF, fd_read: () => EBADF, fd_seek: () => EBADF, path_open: () => ENOSYS,
  };
}

// The tone curves by --tonemap's names, in rtw_set_display's order.
export const TONEMAPS = ['none', 'reinhard', 'aces', 'agx'];
function tonemapIndex(tonemap) {
  if (typeof tonemap === 'number' || /^[0-3]$/.test(String(tonemap))) return Number(tonemap);
  const i = TONEMAPS.indexOf(String(tonemap));
  if (i < 0) throw new RtwaveError(`--tonemap ${tonemap}: ${TONEMAPS.join(', ')}`);
  return i;
}

export class Rtwave {
  // `url`: where rtwave.wasm is; `onLog(line)` receives what the library prints (warnings).
  static async load(url = new URL('./rtwave.wasm', import.meta.url), onLog = (line) => console.log(line)) {
    const why = missingWebGpu();
    if (why) throw new RtwaveError(why);
    const gpu = new WebGpuImports();
    let exports = null;
    const imports = {
      env: gpu.functions(),
      wasi_snapshot_preview1: wasiImports(() => exports.memory, (fd, line) => onLog(line)),
      rtwave: {
        throw_error(p, n) {
          throw new RtwaveError(new TextDecoder().decode(new Uint8Array(exports.memory.buffer, p >>> 0, n >>> 0)));
        },
      },
    };
    const bytes = await (await fetch(url)).arrayBuffer();
    const module = await WebAssembly.compile(bytes);
    const missing = WebAssembly.Module.imports(module).filter((i) => !(i.name in (imports[i.module] ?? {})));
    if (missing.length > 0) throw new RtwaveError(`rtwave.wasm imports what webgpu.js lacks: ${missing.map((i) => `${i.module}.${i.name}`).join(', ')}`);
    const instance = await WebAssembly.instantiate(module, imports);
    exports = instance.exports;
    gpu.attach(exports);
    exports._initialize();
    return new Rtwave(exports, gpu);
  }

  constructor(exports, gpu) {
    this.exports = exports;
    this.gpu = gpu;
    this.queue = Promise.resolve();  // one call into the module at a time: its stack is shared
    this.call = {};
    for (const [name, value] of Object.entries(exports))
      if (name.startsWith('rtw_') && typeof value === 'function') this.call[name] = WebAssembly.promising(value);
  }

  // Runs an entry point with arguments that may be strings or byte arrays (copied into wasm memory).
  async invoke(name, ...args) { return this.invokeThen((result) => result, name, ...args); }
  // A C string result, read before the next queued call runs (they share one buffer: give() in rtwave_web.cpp).
  async invokeString(name, ...args) { return this.invokeThen((p) => this.string(p), name, ...args); }

  // Calls run one at a time, in order; `read` takes the result before the next call can overwrite it.
  async invokeThen(read, name, ...args) {
    const run = async () => {
      const stack = this.exports.__stack_pointer.value;
      const temporaries = [];
      const raw = args.map((a) => {
        if (typeof a === 'string') a = new TextEncoder().encode(a + '\0');
        if (a instanceof Uint8Array || a instanceof Float32Array) {
          const p = this.exports.rtw_alloc(Math.max(1, a.byteLength)) >>> 0;  // unsigned: memory may pass 2 GiB
          new Uint8Array(this.exports.memory.buffer, p, a.byteLength).set(new Uint8Array(a.buffer, a.byteOffset, a.byteLength));
          temporaries.push(p);
          return p;
        }
        return a ?? 0;
      });
      try {
        const result = await this.call[name](...raw);
        return read(typeof result === 'number' ? result >>> 0 : result);  // pointers and counts, all unsigned
      } catch (error) {
        // A C++ throw unwound the wasm frames without restoring the stack pointer.
        this.exports.__stack_pointer.value = stack;
        if (error instanceof RtwaveError) throw new RtwaveError(error.message);
        if (error instanceof WebAssembly.RuntimeError) throw new RtwaveError(`rtwave.wasm trapped in ${name}: ${error.message}`);
        throw error;
      } finally {
        for (const p of temporaries) this.exports.rtw_free(p);
      }
    };
    const result = this.queue.then(run, run);
    this.queue = result.catch(() => {});
    return result;
  }
  string(p) { return this.gpu.cString(p); }
  async json(name, ...args) { return JSON.parse(await this.invokeString(name, ...args)); }

  async open() { return await this.invokeString('rtw_open'); }
  async adapter() { return this.json('rtw_adapter_json'); }
  async loadBuiltin(name) { await this.invoke('rtw_load_builtin', name); }
  async loadGltf(bytes, name) { await this.invoke('rtw_load_gltf', bytes, bytes.byteLength, name); }
  async defaultProgram(scene) { return await this.invokeString('rtw_default_program', scene); }
  async setProgram(name) { await this.invoke('rtw_set_program', name, 0, 0, 0); }
  async setProgramSource(source, file, maxDepth = 0) { await this.invoke('rtw_set_program', 0, source, file, maxDepth); }
  async setSize(width, height) { await this.invoke('rtw_set_size', width, height); this.width = width; this.height = height; }
  async setCamera(eye, target, up, fov) { await this.invoke('rtw_set_camera', new Float32Array([...eye, ...target, ...up, fov])); }
  async scene() { return this.json('rtw_scene_json'); }
  // `tonemap`: none, reinhard, aces or agx (as --tonemap takes them; 0-3 also work).
  async setDisplay(tonemap, exposureEv = 0) { await this.invoke('rtw_set_display', tonemapIndex(tonemap), exposureEv); }
  // One of `rtwave render`'s options by its CLI name, with its value as the CLI takes it, checked as
  // the CLI checks it: setOption('--sun', 'off'), setOption('--env', '0.5,0.5,0.5'), '--exposure',
  // '--env-intensity', '--sun-angle', '--tonemap', '--max-depth', '--variant', '--aperture', '--focus-distance', '--time', '--animation', '--shutter'.
  // An empty value restores the default.
  async setOption(name, value) { await this.invoke('rtw_set_option', name.startsWith('--') ? name : `--${name}`, String(value ?? '')); }
  // Several at once: { env: '1,1,1', sun: 'off', exposure: 1 } (names with or without "--").
  // The pose of the scene's glTF animations at `seconds` (SPEC §9), as `rtwave render --time` gives
  // it; (await scene()).animations and .duration say what plays.
  async setTime(seconds) { await this.setOption('--time', seconds); }
  async setOptions(options) { for (const [name, value] of Object.entries(options)) await this.setOption(name, value); }
  // An equirectangular Radiance .hdr environment from its bytes, used as --env `name`.
  async setEnvironmentMap(bytes, name) { await this.invoke('rtw_set_env_map', bytes, bytes.byteLength, name); }
  async render(frames = 1) { return this.invoke('rtw_render', frames); }
  async renderAsync() { return this.invoke('rtw_render_async'); }
  async reset() { await this.invoke('rtw_reset'); }
  async stats() { return this.json('rtw_stats_json'); }
  async bench(warmup, frames) { return this.json('rtw_bench_json', warmup, frames); }
  async hudLine() { return await this.invokeString('rtw_hud_line'); }
  async warnings() { return (await this.invokeString('rtw_take_warnings')).split('\n').filter((l) => l); }
  // The accumulated image, RGBA8, as the CLI's PNG would hold it.
  async pixels(width, height) {
    return this.invokeThen((p) => new Uint8ClampedArray(this.exports.memory.buffer.slice(p, p + width * height * 4)), 'rtw_pixels');
  }
  // The accumulated image, linear RGBA floats (the mean over samples), as the CLI's .pfm holds it.
  async image(width, height) {
    return this.invokeThen((p) => new Float32Array(this.exports.memory.buffer.slice(p, p + width * height * 16)), 'rtw_image');
  }
  // Copies the last frame into a canvas's current texture (a GPUCanvasContext configured with
  // usage COPY_DST on this device).
  async present(context, format) {
    const texture = this.gpu.add({ texture: context.getCurrentTexture() });
    try { await this.invoke('rtw_present', texture, format === 'bgra8unorm' ? 1 : 0); } finally { this.gpu.release(texture); }
  }
  // The GPUDevice the module opened, for configuring a canvas.
  device() {
    for (const { value } of this.gpu.objects.values()) if (value.device) return value.device;
    throw new RtwaveError('no device: call open() first');
  }
}
