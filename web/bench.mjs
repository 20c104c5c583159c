// Per-pass GPU times of one scene natively (`rtwave bench`, Dawn on the CPU adapter) and in headless
// Chromium and Firefox (the same measurement, measureFrames, in the browser build), as Markdown.
//   node web/bench.mjs [--scene atrium] [--size 160x90] [--frames 5] [--warmup 1]
//                      [--site build-web/site] [--native build/rtwave] [--browser chromium|firefox|all]
// The last row is each column's wall clock per frame over the native one, from the same run: the
// browser build's goal is at most 1.2 in Firefox (whose adapter is lavapipe, as natively).
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import puppeteer from 'puppeteer-core';
import { serve } from './serve.mjs';
import { launch } from './test/browsers.mjs';

const args = Object.fromEntries(process.argv.slice(2).reduce((out, a, i, all) => (a.startsWith('--') ? [...out, [a.slice(2), all[i + 1]]] : out), []));
const scene = args.scene ?? 'atrium', size = args.size ?? '160x90';
const frames = Number(args.frames ?? 5), warmup = Number(args.warmup ?? 1);
const [width, height] = size.split('x').map(Number);

// name -> median ms, with the rounds' passes summed as the HUD sums them.
function grouped(passes) {
  const out = new Map();
  for (const p of passes) {
    const group = p.name.replace(/ \d+$/, '');
    out.set(group, (out.get(group) ?? 0) + p.medianMs);
  }
  return out;
}

const columns = [];
const json = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'rtwave-bench-')), 'native.json');
execFileSync(path.resolve(args.native ?? 'build/rtwave'),
             ['bench', scene, '--size', size, '--frames', String(frames), '--warmup', String(warmup), '--adapter', 'cpu', '--json', json], { stdio: 'pipe' });
const native = JSON.parse(fs.readFileSync(json, 'utf8'));
columns.push({ title: `native (Dawn, ${native.adapter.name.split(':')[0]})`, passes: grouped(native.passes.map((p) => ({ name: p.name, medianMs: p.median_us / 1000 }))),
               wallMs: native.wall_ms_per_frame, rays: native.rays.traced });

const { server, url } = await serve(path.resolve(args.site ?? 'build-web/site'));
for (const name of (args.browser ?? 'all') === 'all' ? ['chromium', 'firefox'] : [args.browser]) {
  const browser = await launch(puppeteer, name);
  try {
    const page = await browser.newPage();
    await page.goto(`${url}/test.html`);
    const ready = await page.evaluate(() => window.rtwaveReady);
    if (ready.error) throw new Error(`${name}: ${ready.error}`);
    const r = await page.evaluate(async (o) => {
      const rt = window.rtwave;
      await rt.loadBuiltin(o.scene);
      await rt.setProgram(await rt.defaultProgram(o.scene));
      await rt.setSize(o.width, o.height);
      return { bench: await rt.bench(o.warmup, o.frames), adapter: await rt.adapter() };
    }, { scene, width, height, warmup, frames });
    if (!r.bench.timestamps) throw new Error(`${name}: the adapter has no timestamp-query`);
    columns.push({ title: `${name} (${name === 'chromium' ? 'SwiftShader' : 'lavapipe'})`, passes: grouped(r.bench.passes), wallMs: r.bench.wallMs, rays: r.bench.rays });
  } finally {
    await browser.close();
  }
}
server.close();

const rows = [...columns[0].passes.keys()];
console.log(`${scene} ${size}, ${frames} frames after ${warmup} warm-up, median GPU ms per pass (rounds summed):\n`);
console.log(`| pass | ${columns.map((c) => c.title).join(' | ')} |`);
console.log(`|---|${columns.map(() => '---:').join('|')}|`);
for (const row of [...rows, 'total']) {
  const cell = (c) => {
    const v = row === 'total' ? [...c.passes.values()].reduce((a, b) => a + b, 0) : c.passes.get(row);
    return v === undefined ? '–' : v.toFixed(2);
  };
  console.log(`| ${row} | ${columns.map(cell).join(' | ')} |`);
}
// The CPU's clock around each frame (submit to readback), which backs the timestamps.
console.log(`| wall clock per frame | ${columns.map((c) => c.wallMs.toFixed(2)).join(' | ')} |`);
console.log(`| rays traced per frame | ${columns.map((c) => c.rays).join(' | ')} |`);
console.log(`| wall clock / native | ${columns.map((c) => (c.wallMs / columns[0].wallMs).toFixed(2)).join(' | ')} |`);
