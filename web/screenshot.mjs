// A screenshot of the web viewer in a headless browser, once it has accumulated the asked samples
// (README's gallery picture):
//   node web/screenshot.mjs --browser firefox --query "scene=atrium&spp=48&size=320x180&tonemap=3" -o docs/gallery/web_viewer.png
import path from 'node:path';
import puppeteer from 'puppeteer-core';
import { serve } from './serve.mjs';
import { launch } from './test/browsers.mjs';

const args = Object.fromEntries(process.argv.slice(2).reduce((out, a, i, all) => (a.startsWith('-') ? [...out, [a.replace(/^-+/, ''), all[i + 1]]] : out), []));
const { server, url } = await serve(path.resolve(args.site ?? 'build-web/site'));
const browser = await launch(puppeteer, args.browser ?? 'firefox');
try {
  const page = await browser.newPage();
  await page.setViewport({ width: Number(args.width ?? 720), height: Number(args.height ?? 300) });
  await page.goto(`${url}/?${args.query ?? 'scene=atrium&spp=48&size=320x180&tonemap=3'}`);
  await page.waitForFunction(() => window.viewer.error || (window.viewer.ready && window.viewer.hud &&
                                   window.viewer.samples >= Number(document.getElementById('spp').value)), { timeout: 600000, polling: 500 });
  const viewer = await page.evaluate(() => window.viewer);
  if (viewer.error) throw new Error(viewer.error);
  await page.screenshot({ path: args.o ?? 'web_viewer.png' });
  console.log(`wrote ${args.o ?? 'web_viewer.png'}: ${viewer.scene}, ${viewer.samples} spp, ${viewer.display} canvas; ${viewer.hud}`);
} finally {
  await browser.close();
  server.close();
}
