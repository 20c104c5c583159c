// The browser tests (CTest label `browser`): serves build-web/site on 127.0.0.1, drives headless
// Chromium and Firefox through puppeteer-core, renders scenes in the page and compares each image
// with the native build's render of the same scene on the CPU adapter (lavapipe), and checks that a
// bad glTF and a bad WGSL program fail with the native build's messages. Prints "N passed, N failed".
//   node web/test/run.mjs --site build-web/site --native build/rtwave [--browser chromium|firefox|all]
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import puppeteer from 'puppeteer-core';
import { serve } from '../serve.mjs';
import { launch } from './browsers.mjs';

const args = Object.fromEntries(process.argv.slice(2).reduce((out, a, i, all) => (a.startsWith('--') ? [...out, [a.slice(2), all[i + 1]]] : out), []));
const site = path.resolve(args.site ?? 'build-web/site');
const native = path.resolve(args.native ?? 'build/rtwave');
const browsers = (args.browser ?? 'all') === 'all' ? ['chromium', 'firefox'] : [args.browser];
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'rtwave-browser-'));

// Each scene at a small size; `tolerance` bounds the mean absolute difference per channel of the
// linear images (different adapters round differently, and a path tracer's paths then part).
const scenes = [
  { scene: 'triangle', size: [96, 54], spp: 1, tolerance: 1e-3, maxBadPixels: 0.002 },
  { scene: 'cubes:8', size: [96, 54], spp: 1, tolerance: 2e-3, maxBadPixels: 0.01 },
  { scene: 'atrium', size: [96, 54], spp: 4, tolerance: 0.01, maxBadPixels: 0.02 },
];

function readPfm(file) {
  const data = fs.readFileSync(file);
  let pos = 0;
  const token = () => {
    while (/\s/.test(String.fromCharCode(data[pos]))) ++pos;
    const start = pos;
    while (!/\s/.test(String.fromCharCode(data[pos]))) ++pos;
    return data.subarray(start, pos).toString();
  };
  const kind = token(), width = Number(token()), height = Number(token()), scale = Number(token());
  ++pos;
  const channels = kind === 'PF' ? 3 : 1;
  const floats = new Float32Array(data.buffer.slice(data.byteOffset + pos, data.byteOffset + pos + width * height * channels * 4));
  if (scale >= 0) throw new Error(`${file}: big-endian PFM`);
  const rgb = new Float32Array(width * height * 3);
  for (let y = 0; y < height; ++y)  // PFM rows run bottom to top
    for (let x = 0; x < width; ++x)
      for (let c = 0; c < 3; ++c) rgb[(y * width + x) * 3 + c] = floats[((height - 1 - y) * width + x) * channels + (channels === 3 ? c : 0)];
  return { width, height, rgb };
}

function nativeRender({ scene, size, spp }) {
  const out = path.join(work, `${scene.replace(':', '_')}.pfm`);
  execFileSync(native, ['render', scene, '--size', `${size[0]}x${size[1]}`, '--spp', String(spp), '--adapter', 'cpu', '-o', out], { stdio: 'pipe' });
  return readPfm(out);
}

// The native build's one-line message for a failing render (its stderr, without "rtwave: ").
function nativeError(renderArgs) {
  const r = spawnSync(native, ['render', ...renderArgs, '--size', '32x18', '--adapter', 'cpu', '-o', path.join(work, 'unused.png')], { encoding: 'utf8' });
  if (r.status === 0) throw new Error(`native render ${renderArgs.join(' ')} succeeded; it should fail`);
  // What is left of each line after its last carriage return, less the progress lines ("[2 s] ..."):
  // an error can follow a progress line that a slow compile left on the same line.
  return r.stderr.split('\n').map((l) => l.replace(/^.*\r/, '')).filter((l) => l.trim() && !/^\[\d+ s\]/.test(l))
    .map((l) => l.replace(/^rtwave: (error: )?/, '')).join('\n');
}

// How much an RGBA image `width` wide changes from each pixel to the next along its rows (noise makes
// it large), and whether every value is finite.
function roughness(v, width) {
  let rough = 0, finite = true;
  for (let i = 0; i < v.length; ++i) {
    finite &&= Number.isFinite(v[i]);
    if (i % 4 !== 3 && (i / 4) % width >= 1) rough += Math.abs(v[i] - v[i - 4]);
  }
  return { rough, finite };
}

function compare(browser, ref, { tolerance, maxBadPixels }) {
  let sum = 0, bad = 0, nonFinite = 0;
  const pixels = ref.width * ref.height;
  for (let i = 0; i < pixels; ++i) {
    let worst = 0;
    for (let c = 0; c < 3; ++c) {
      const b = browser[i * 4 + c], r = ref.rgb[i * 3 + c];
      if (!Number.isFinite(r) || !Number.isFinite(b)) { ++nonFinite; continue; }
      const d = Math.abs(b - r);
      sum += d;
      worst = Math.max(worst, d);
    }
    if (worst > 0.05) ++bad;
  }
  const mean = sum / (pixels * 3);
  const ok = nonFinite === 0 && mean <= tolerance && bad / pixels <= maxBadPixels;
  return { ok, text: `mean |difference| ${mean.toExponential(2)} (at most ${tolerance}), ${(100 * bad / pixels).toFixed(2)}% of pixels off by > 0.05 (at most ${100 * maxBadPixels}%), ${nonFinite} channels non-finite in either image (must be none)` };
}


// The viewer page: it renders the atrium to the asked samples with the HUD's pass times, loads a glTF from
// the file picker, and the fly camera's W key moves the eye (which restarts accumulation).
async function viewerChecks(name, browser) {
  const page = await browser.newPage();
  // Paused (the atrium moves, and a playing scene starts over every frame); space plays it below.
  await page.goto(`${url}/?scene=atrium&size=64x36&spp=2&play=0`);
  const settle = (samples) => page.waitForFunction((n) => window.viewer.error || (window.viewer.samples >= n && window.viewer.hud), { timeout: 300000, polling: 200 }, samples);
  await settle(2);
  let v = await page.evaluate(() => window.viewer);
  report(!v.error && v.samples === 2 && /TRACE [0-9.]+ ms/.test(v.hud), `${name}: the viewer renders the atrium, 2 samples, with pass times on the HUD`,
         v.error ?? `${v.display} canvas, HUD "${v.hud}"`);
  await page.focus('body');
  await page.keyboard.down('w');
  await page.waitForFunction(() => window.viewer.moved > 0, { timeout: 60000, polling: 100 });
  await page.keyboard.up('w');
  await settle(2);
  v = await page.evaluate(() => window.viewer);
  report(!v.error && v.moved > 0 && v.samples === 2, `${name}: W moves the fly camera and accumulation starts over`, v.error ?? `moved ${v.moved} frames`);
  await page.keyboard.press(' ');
  await page.waitForFunction(() => window.viewer.error || window.viewer.time > 0.2, { timeout: 120000, polling: 100 });
  await page.keyboard.press(' ');
  v = await page.evaluate(() => window.viewer);
  report(!v.error && v.time > 0.2 && !v.playing && v.duration === 10, `${name}: space plays the atrium's animation and pauses it`,
         v.error ?? `time ${v.time.toFixed(2)} of ${v.duration} s`);
  const input = await page.$('#file');
  await input.uploadFile(box);
  await page.waitForFunction(() => window.viewer.error || window.viewer.scene === 'BoxTextured.glb', { timeout: 120000, polling: 200 });
  await settle(2);
  v = await page.evaluate(() => window.viewer);
  report(!v.error && v.scene === 'BoxTextured.glb', `${name}: the viewer loads a glTF from the file picker`, v.error ?? `${v.scene}, ${v.samples} spp`);
  await page.close();
}

let passed = 0, failed = 0;
function report(ok, what, detail) {
  console.log(`${ok ? 'PASS' : 'FAIL'} ${what}${detail ? `: ${detail}` : ''}`);
  if (ok) ++passed; else ++failed;
}

const { server, url } = await serve(site);
const box = '/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb';
const references = new Map(scenes.map((s) => [s.scene, nativeRender(s)]));
// One triangle whose material has two KHR_materials_variants ("plain" keeps it, "ocean" swaps it).
const variantsGltf = JSON.stringify({
  asset: { version: '2.0' }, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
  extensions: { KHR_materials_variants: { variants: [{ name: 'plain' }, { name: 'ocean' }] } },
  meshes: [{ primitives: [{ attributes: { POSITION: 0 }, material: 0,
                            extensions: { KHR_materials_variants: { mappings: [{ material: 1, variants: [1] }] } } }] }],
  materials: [{ name: 'sand' }, { name: 'sea', pbrMetallicRoughness: { baseColorFactor: [0, 0.2, 0.6, 1] } }],
  buffers: [{ byteLength: 36, uri: 'data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA' }],
  bufferViews: [{ buffer: 0, byteLength: 36 }],
  accessors: [{ bufferView: 0, componentType: 5126, count: 3, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] }],
});
const badGltf = '{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}], "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]';
fs.writeFileSync(path.join(work, 'bad.gltf'), badGltf);
const badWgsl = fs.readFileSync(new URL('./bad_program.wgsl', import.meta.url), 'utf8');
fs.writeFileSync(path.join(work, 'bad_program.wgsl'), badWgsl);
const nativeGltfError = nativeError([path.join(work, 'bad.gltf')]).replaceAll(path.join(work, 'bad.gltf'), 'bad.gltf');
// A hostile file (a 32 kB PNG declaring 16384x16384 texels, in a glTF): refused before decoding, with
// the native words, and the page keeps working.
const bombFile = new URL('../../fuzz/seeds/texture_bomb.gltf', import.meta.url).pathname;
const bombGltf = fs.readFileSync(bombFile, 'utf8');
const nativeBombError = nativeError([bombFile]).replaceAll(bombFile, 'texture_bomb.gltf');
// Lighting by the CLI's options, in the browser as natively.
const lit = { scene: 'cubes:2', size: [48, 27], spp: 2, tolerance: 0.01, maxBadPixels: 0.03,
              options: { '--env': '0.5,0.4,0.3', '--sun': 'off' } };
const litReference = (() => {
  const out = path.join(work, 'lit.pfm');
  execFileSync(native, ['render', lit.scene, '--program', 'pathtracer', '--size', `${lit.size[0]}x${lit.size[1]}`, '--spp', String(lit.spp),
                        ...Object.entries(lit.options).flat(), '--adapter', 'cpu', '-o', out], { stdio: 'pipe' });
  return readPfm(out);
})();
const nativeOptionError = nativeError(['triangle', '--exposure', 'nan']).replace(/ \(see rtwave render --help\)$/, '');
const nativeWgslError = nativeError(['triangle', '--program', path.join(work, 'bad_program.wgsl')]).replaceAll(path.join(work, 'bad_program.wgsl'), 'bad_program.wgsl');

for (const name of browsers) {
  let browser;
  try {
    const start = Date.now();
    browser = await launch(puppeteer, name);
    const page = await browser.newPage();
    const log = [];
    page.on('console', (m) => log.push(m.text()));
    await page.goto(`${url}/test.html`);
    const ready = await page.evaluate(() => window.rtwaveReady);
    report(!ready.error, `${name}: rtwave loads and opens a device`, ready.error ?? `${ready.adapter}, ${((Date.now() - start) / 1000).toFixed(0)} s`);
    if (ready.error) continue;
    // webgpu.js implements exactly what the module imports: nothing missing, nothing no one calls.
    const imports = await page.evaluate(async () => {
      const { WebGpuImports } = await import('./webgpu.js');
      const implemented = Object.keys(new WebGpuImports().functions());
      const wanted = WebAssembly.Module.imports(await WebAssembly.compileStreaming(fetch('./rtwave.wasm')))
        .filter((i) => i.module === 'env').map((i) => i.name);
      return { missing: wanted.filter((n) => !implemented.includes(n)), unused: implemented.filter((n) => !wanted.includes(n)), count: wanted.length };
    });
    report(imports.missing.length === 0 && imports.unused.length === 0, `${name}: webgpu.js implements exactly the module's ${imports.count} wgpu imports`,
           `missing [${imports.missing.join(', ')}], not imported [${imports.unused.join(', ')}]`);
    for (const s of scenes) {
      const result = await page.evaluate(async ({ scene, size, spp }) => {
        try {
          const rt = window.rtwave;
          await rt.loadBuiltin(scene);
          await rt.setProgram(await rt.defaultProgram(scene));
          await rt.setSize(size[0], size[1]);
          await rt.reset();
          const t0 = performance.now();
          await rt.render(spp);
          const ms = performance.now() - t0;
          return { image: Array.from(await rt.image(size[0], size[1])), ms };
        } catch (e) { return { error: e.message }; }
      }, s);
      if (result.error) { report(false, `${name}: ${s.scene}`, result.error); continue; }
      const c = compare(result.image, references.get(s.scene), s);
      report(c.ok, `${name}: ${s.scene} ${s.size.join('x')} ${s.spp} spp matches the native CPU render`, `${c.text}; ${result.ms.toFixed(0)} ms`);
    }
    const gltf = await page.evaluate(async (text) => {
      try { await window.rtwave.loadGltf(new TextEncoder().encode(text), 'bad.gltf'); return 'loaded'; } catch (e) { return e.message; }
    }, badGltf);
    report(gltf === nativeGltfError, `${name}: a bad glTF fails with the native message`, gltf === nativeGltfError ? gltf : `browser "${gltf}", native "${nativeGltfError}"`);
    const wgsl = await page.evaluate(async (source) => {
      try { await window.rtwave.loadBuiltin('triangle'); await window.rtwave.setProgramSource(source, 'bad_program.wgsl'); return 'compiled'; } catch (e) { return e.message; }
    }, badWgsl);
    // Chromium compiles with Tint, as Dawn does natively: the same message, word for word. Firefox
    // compiles with Naga, whose words differ; where it points must not: the user's file, line and
    // column, as natively, with a message after it.
    const first = (m) => m.split('\n')[0];
    const where = (m) => (m.match(/bad_program\.wgsl:\d+:\d+: error: (?=\S)/) ?? [''])[0];
    const sameWgsl = name === 'chromium' ? first(wgsl) === first(nativeWgslError) : where(wgsl) !== '' && where(wgsl) === where(nativeWgslError);
    report(sameWgsl, `${name}: a bad WGSL program is reported ${name === 'chromium' ? 'as natively' : 'at the native line and column'}`,
           `browser "${first(wgsl)}", native "${first(nativeWgslError)}"`);
    const bomb = await page.evaluate(async (text) => {
      const rt = window.rtwave;
      let error = 'loaded';
      try { await rt.loadGltf(new TextEncoder().encode(text), 'texture_bomb.gltf'); } catch (e) { error = e.message; }
      try {  // the page still works after it
        await rt.loadBuiltin('triangle');
        await rt.setProgram('triangle');
        await rt.setSize(16, 16);
        await rt.reset();
        return { error, samples: await rt.render(1) };
      } catch (e) { return { error, after: e.message }; }
    }, bombGltf);
    report(bomb.error === nativeBombError && bomb.samples === 1, `${name}: a hostile texture is refused as natively and the page still renders`,
           `browser "${bomb.error}", native "${nativeBombError}"${bomb.after ? `; then: ${bomb.after}` : ''}`);
    // The browser build decodes neither Draco nor meshopt: it says so, starting with the file's name
    // as native messages do.
    for (const seed of ['draco_grid.gltf', 'meshopt_grid.gltf']) {
      const text = fs.readFileSync(new URL(`../../fuzz/seeds/${seed}`, import.meta.url), 'utf8');
      const message = await page.evaluate(async ({ text, seed }) => {
        try { await window.rtwave.loadGltf(new TextEncoder().encode(text), seed); return 'loaded'; } catch (e) { return e.message; }
      }, { text, seed });
      report(message.startsWith(`${seed}: `) && /not decoded by the browser build|does not decode/.test(message),
             `${name}: ${seed} is refused naming the file and the reason`, message);
    }
    const variants = await page.evaluate(async (text) => {
      const rt = window.rtwave;
      try {
        await rt.loadGltf(new TextEncoder().encode(text), 'variants.gltf');
        const names = (await rt.scene()).variants;
        await rt.setOption('--variant', 'ocean');
        let refused = 'accepted';
        try { await rt.setOption('--variant', 'desert'); } catch (e) { refused = e.message; }
        await rt.setOption('--variant', '');
        return { names, refused };
      } catch (e) { return { error: e.message }; }
    }, variantsGltf);
    report(!variants.error && variants.names?.join(',') === 'plain,ocean' && /no material variant "desert"/.test(variants.refused ?? ''),
           `${name}: KHR_materials_variants are listed and --variant selects them`, JSON.stringify(variants));
    // SPEC §9 in the browser: setTime poses the scene's animations; back at a time, the same image.
    const animatedText = fs.readFileSync(new URL('../../tests/data/khronos/AnimatedTriangle.gltf', import.meta.url), 'utf8');
    const timed = await page.evaluate(async (text) => {
      const rt = window.rtwave;
      try {
        await rt.loadGltf(new TextEncoder().encode(text), 'AnimatedTriangle.gltf');
        await rt.setProgram('triangle');
        await rt.setSize(24, 24);
        const at = async (t) => { await rt.setTime(t); await rt.reset(); await rt.render(1); return Array.from(await rt.image(24, 24)).join(','); };
        const start = await at(0), quarter = await at(0.25), again = await at(0);
        // Motion blur: the quarter turn blurred over the quarter second before it.
        await rt.setOption('--shutter', '-0.25:0');
        await rt.setTime(0.25);
        await rt.reset();
        await rt.render(16);
        const blurred = Array.from(await rt.image(24, 24)).join(',');
        let refused = 'accepted';
        try { await rt.setOption('--shutter', '1:0'); } catch (e) { refused = e.message; }
        await rt.setOption('--shutter', '');
        const scene = await rt.scene();
        await rt.setTime(0);
        return { moved: start !== quarter, same: start === again, blurred: blurred !== quarter && blurred !== start, refused,
                 duration: scene.duration, animations: scene.animations.length };
      } catch (e) { return { error: e.message }; }
    }, animatedText);
    report(!timed.error && timed.moved && timed.same && timed.blurred && /is not OPEN:CLOSE/.test(timed.refused ?? '') &&
           timed.duration === 1 && timed.animations === 1,
           `${name}: setTime poses the glTF animation (a time gives the same image again) and --shutter blurs it`, JSON.stringify(timed));
    // SPEC §10 in the browser: --denoise smooths the path-traced image as natively (AOV guides, in place).
    const denoised = await page.evaluate(async () => {
      const rt = window.rtwave;
      try {
        await rt.loadBuiltin('materials');
        await rt.setProgram('pathtracer');
        await rt.setSize(48, 27);
        const twoSamples = async () => { await rt.reset(); await rt.render(2); return Array.from(await rt.image(48, 27)); };
        const raw = await twoSamples();
        await rt.setOption('--denoise', '1');
        const smooth = await twoSamples();
        let refused = 'accepted';
        try { await rt.setOption('--denoise', 'maybe'); } catch (e) { refused = e.message; }
        await rt.setOption('--denoise', '');
        return { raw, smooth, refused };
      } catch (e) { return { error: e.message }; }
    });
    const denoiseFigures = denoised.error ? denoised : { raw: roughness(denoised.raw, 48), denoised: roughness(denoised.smooth, 48), refused: denoised.refused };
    report(!denoised.error && denoiseFigures.raw.finite && denoiseFigures.denoised.finite &&
           denoiseFigures.denoised.rough * 1.5 < denoiseFigures.raw.rough && /--denoise maybe/.test(denoised.refused ?? ''),
           `${name}: --denoise smooths the path-traced image`, JSON.stringify(denoiseFigures));
    // As `rtwave view`: --temporal blends a moving camera's frames, so a frame after a few small moves
    // is smoother than one without it.
    const temporal = await page.evaluate(async () => {
      const rt = window.rtwave;
      try {
        await rt.loadBuiltin('materials');
        await rt.setProgram('pathtracer');
        await rt.setSize(48, 27);
        const moving = async () => {
          for (let k = 0; k < 8; ++k) {
            await rt.setCamera([0.02 * k, 2.6, 8.0], [0, 0.9, 0], [0, 1, 0], 42);
            await rt.render(1);
          }
          return Array.from(await rt.image(48, 27));
        };
        const raw = await moving();
        await rt.setOption('--temporal', '1');
        const blended = await moving();
        await rt.setOption('--temporal', '');
        return { raw, blended };
      } catch (e) { return { error: e.message }; }
    });
    const temporalFigures = temporal.error ? temporal : { raw: roughness(temporal.raw, 48), temporal: roughness(temporal.blended, 48) };
    report(!temporal.error && temporalFigures.raw.finite && temporalFigures.temporal.finite &&
           temporalFigures.temporal.rough * 1.5 < temporalFigures.raw.rough,
           `${name}: --temporal blends a moving camera's frames`, JSON.stringify(temporalFigures));
    const options = await page.evaluate(async ({ scene, size, spp, options }) => {
      const rt = window.rtwave;
      try {
        await rt.loadBuiltin(scene);
        await rt.setProgram('pathtracer');
        await rt.setOptions(options);
        await rt.setSize(size[0], size[1]);
        await rt.reset();
        await rt.render(spp);
        const image = Array.from(await rt.image(size[0], size[1]));
        let refused = 'accepted';
        try { await rt.setOption('--exposure', 'nan'); } catch (e) { refused = e.message; }
        await rt.setOptions({ '--env': '', '--sun': '' });
        return { image, refused };
      } catch (e) { return { error: e.message }; }
    }, lit);
    if (options.error) {
      report(false, `${name}: lighting options`, options.error);
    } else {
      const c = compare(options.image, litReference, lit);
      report(c.ok, `${name}: --env and --sun light ${lit.scene} as natively`, c.text);
      report(options.refused === nativeOptionError, `${name}: a bad option value is refused in the native words`,
             `browser "${options.refused}", native "${nativeOptionError}"`);
    }
    await viewerChecks(name, browser);
  } catch (e) {
    report(false, `${name}: the browser run`, e.message);
  } finally {
    await browser?.close();
  }
}
// Chromium without --enable-unsafe-webgpu has navigator.gpu but no adapter on Linux: the viewer says
// what to do instead of failing silently.
if (browsers.includes('chromium')) {
  const browser = await launch(puppeteer, 'chromium', { webgpu: false });
  try {
    const page = await browser.newPage();
    await page.goto(`${url}/`);
    await page.waitForFunction(() => window.viewer.error, { timeout: 120000, polling: 200 });
    const shown = await page.evaluate(() => document.getElementById('message').textContent);
    report(/no WebGPU adapter/.test(shown) && shown.includes('--enable-unsafe-webgpu'), 'chromium without WebGPU: the viewer says why and what to do', shown);
  } catch (e) {
    report(false, 'chromium without WebGPU: the viewer says why', e.message);
  } finally {
    await browser.close();
  }
}
server.close();
fs.rmSync(work, { recursive: true, force: true });
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
