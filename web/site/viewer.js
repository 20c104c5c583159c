// The web viewer: rtwave renders into a WebGPU canvas, accumulating samples while the view is still;
// the HUD shows the per-pass GPU times (timestamp queries) as `rtwave view` prints them. The fly
// camera moves like the CLI's (apps/rtwave/view_command.cpp): drag looks, WASD/QE move.
// URL parameters: ?scene=atrium&program=pathtracer&size=320x180&spp=256&tonemap=agx (the tests set
// them), and `rtwave render`'s lighting and display options by their CLI names: env, env-intensity,
// sun, sun-angle, exposure, max-depth, variant, aperture, focus-distance, time, sampler, light-sampler,
// denoise (1: on), temporal (0: off; on by default, as in `rtwave view`)
// (?sun=off&env=0.5,0.5,0.5&exposure=1); a scene's animations play from ?time= (?play=0: paused), space
// pauses and resumes them.
import { Rtwave, missingWebGpu } from './rtwave.js';

const $ = (id) => document.getElementById(id);
const canvas = $('canvas'), hud = $('hud'), message = $('message');
const params = new URLSearchParams(location.search);
const TONE_NAMES = ['none', 'reinhard', 'aces', 'agx'];  // ?tonemap=3 as well as ?tonemap=agx
if (/^[0-3]$/.test(params.get('tonemap') ?? '')) params.set('tonemap', TONE_NAMES[Number(params.get('tonemap'))]);
const OPTIONS = ['env', 'env-intensity', 'sun', 'sun-angle', 'exposure', 'max-depth', 'variant', 'aperture', 'focus-distance', 'time',
                 'sampler', 'light-sampler', 'denoise'];
for (const id of ['scene', 'program', 'size', 'spp', 'tonemap'])
  if (params.has(id)) {
    const el = $(id);
    if (el.tagName === 'SELECT' && ![...el.options].some((o) => (o.value || o.text) === params.get(id))) el.add(new Option(params.get(id)));
    el.value = params.get(id);
  }

// What the tests and the screenshot read: samples so far, the HUD line, the last error.
window.viewer = { samples: 0, hud: '', error: null, ready: false, display: null, scene: null, moved: 0, time: 0, duration: 0, playing: false };

function fail(text) {
  message.textContent = text;
  window.viewer.error = text;
}

class FlyCamera {
  constructor(scene) {
    this.eye = [...scene.eye];
    this.up = scene.up;
    this.fov = scene.fov;
    const f = normalize(sub(scene.target, scene.eye));
    this.yaw = Math.atan2(f[0], -f[2]);
    this.pitch = Math.asin(Math.max(-1, Math.min(1, f[1])));
    const b = [0, 1, 2].map((i) => scene.boundsMax[i] - scene.boundsMin[i]);
    this.speed = Math.max(0.5, Math.hypot(...b.map((x) => (Number.isFinite(x) ? x : 0))) * 0.15);  // per second
  }
  forward() { return [Math.cos(this.pitch) * Math.sin(this.yaw), Math.sin(this.pitch), -Math.cos(this.pitch) * Math.cos(this.yaw)]; }
  target() { return this.eye.map((e, i) => e + this.forward()[i]); }
}
const sub = (a, b) => a.map((x, i) => x - b[i]);
const normalize = (v) => { const l = Math.hypot(...v) || 1; return v.map((x) => x / l); };
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

async function main() {
  const why = missingWebGpu();
  if (why) { fail(why); return; }
  const rt = await Rtwave.load(new URL('./rtwave.wasm', import.meta.url), (line) => console.log(line));
  const adapter = await rt.open();
  // Chromium's CPU adapter (SwiftShader) loses its device as soon as a WebGPU canvas hands out a
  // texture (observed with Chromium 156, headless and under Xvfb alike): there the frames are read
  // back and drawn into a 2D canvas instead. ?display=webgpu|2d chooses.
  const chromiumCpu = /Chrome\//.test(navigator.userAgent) && (await rt.adapter()).type === 'CPU';
  const display = params.get('display') ?? (chromiumCpu ? '2d' : 'webgpu');
  const format = navigator.gpu.getPreferredCanvasFormat();
  const context = canvas.getContext(display === '2d' ? '2d' : 'webgpu');
  window.viewer.display = display;
  const present = display === '2d'
    ? async () => context.putImageData(new ImageData(await rt.pixels(canvas.width, canvas.height), canvas.width, canvas.height), 0, 0)
    : () => rt.present(context, format);
  let fly = null, dirty = true, last = performance.now(), lastHud = 0, hudText = '';
  const keys = new Set();

  const configure = async () => {
    const [w, h] = $('size').value.split('x').map(Number);
    canvas.width = w;
    canvas.height = h;
    await rt.setSize(w, h);
    // Copies land in the canvas texture: rtw_present writes it with a copy, not a render pass.
    if (display !== '2d') context.configure({ device: rt.device(), format, usage: GPUTextureUsage.COPY_DST, alphaMode: 'opaque' });
    dirty = true;
  };
  const useScene = async (load, sceneName) => {
    message.textContent = '';
    await load();
    const chosen = $('program').value || await rt.defaultProgram(sceneName);
    await rt.setProgram(chosen);
    const scene = await rt.scene();
    window.viewer.scene = scene.name;
    window.viewer.duration = scene.duration;
    window.viewer.time = scene.time;
    window.viewer.playing = scene.duration > 0 && params.get('play') !== '0';  // ?play=0 starts paused
    fly = new FlyCamera(scene);
    for (const w of await rt.warnings()) console.warn(w);
    dirty = true;
  };
  const guarded = (f) => async (...a) => { try { await f(...a); } catch (e) { fail(e.message); } };
  const loadFile = guarded(async (file) => {
    const bytes = new Uint8Array(await file.arrayBuffer());
    await useScene(() => rt.loadGltf(bytes, file.name), file.name);
  });
  const loadBuiltin = guarded(() => useScene(() => rt.loadBuiltin($('scene').value), $('scene').value));

  $('scene').onchange = loadBuiltin;
  $('program').onchange = guarded(async () => {
    await rt.setProgram($('program').value || await rt.defaultProgram((await rt.scene()).name));
    dirty = true;
  });
  $('size').onchange = guarded(configure);
  $('tonemap').onchange = guarded(async () => { await rt.setOption('--tonemap', $('tonemap').value); });
  $('file').onchange = () => $('file').files[0] && loadFile($('file').files[0]);
  canvas.ondragover = (e) => { e.preventDefault(); canvas.classList.add('drop'); };
  canvas.ondragleave = () => canvas.classList.remove('drop');
  canvas.ondrop = (e) => { e.preventDefault(); canvas.classList.remove('drop'); if (e.dataTransfer.files[0]) loadFile(e.dataTransfer.files[0]); };
  canvas.onpointerdown = (e) => { canvas.setPointerCapture(e.pointerId); canvas.classList.add('dragging'); };
  canvas.onpointerup = () => canvas.classList.remove('dragging');
  canvas.onpointermove = (e) => {
    if (!fly || !canvas.classList.contains('dragging')) return;
    fly.yaw += e.movementX * 0.004;
    fly.pitch = Math.max(-1.5, Math.min(1.5, fly.pitch - e.movementY * 0.004));
    dirty = true;
  };
  addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement) return;
    if (e.key === ' ') { window.viewer.playing = !window.viewer.playing; e.preventDefault(); return; }  // space: pause / play
    keys.add(e.key.toLowerCase());
  });
  addEventListener('keyup', (e) => keys.delete(e.key.toLowerCase()));

  await configure();
  await rt.setOption('--tonemap', $('tonemap').value);
  for (const name of OPTIONS) if (params.has(name)) await rt.setOption(`--${name}`, params.get(name));
  // As `rtwave view`: a moving view's frames are blended (?temporal=0: raw samples).
  await rt.setOption('--temporal', params.get('temporal') ?? '1');
  await loadBuiltin();
  window.viewer.ready = true;

  const frame = async () => {
    const now = performance.now(), dt = Math.min(0.1, (now - last) / 1000);
    last = now;
    try {
      if (fly && keys.size > 0) {
        const f = fly.forward(), r = normalize(cross(f, fly.up));
        const step = fly.speed * dt * (keys.has('shift') ? 4 : 1);
        for (const [key, dir] of [['w', f], ['s', f.map((x) => -x)], ['d', r], ['a', r.map((x) => -x)], ['e', fly.up], ['q', fly.up.map((x) => -x)]])
          if (keys.has(key)) { fly.eye = fly.eye.map((x, i) => x + dir[i] * step); dirty = true; }
        if (dirty) ++window.viewer.moved;
      }
      // The scene's animations play from ?time=, looping over their span (space pauses).
      if (fly && window.viewer.playing && window.viewer.duration > 0) {
        window.viewer.time = (window.viewer.time + dt) % window.viewer.duration;
        await rt.setTime(window.viewer.time);  // restarts accumulation
        window.viewer.samples = 0;
      }
      if (fly && dirty) {
        await rt.setCamera(fly.eye, fly.target(), fly.up, fly.fov);  // restarts accumulation
        dirty = false;
        window.viewer.samples = 0;
      }
      if (fly && window.viewer.samples < Number($('spp').value)) {
        window.viewer.samples = await rt.render(1);
        await present();
      }
      if (now - lastHud > 500) {
        lastHud = now;
        const line = await rt.hudLine();
        if (line) hudText = line;
        window.viewer.hud = hudText;
      }
      hud.textContent = `${adapter} | ${window.viewer.scene} | ${window.viewer.samples} spp | ${display} canvas\n${hudText || 'pass times: waiting for timestamps'}`;
    } catch (e) {
      fail(e.message);
    }
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

main().catch((e) => fail(e.message));
