// Launches the headless browsers the tests and benchmarks drive (Debian's packages), with WebGPU on.
// Firefox takes 40-80 s to start on 2 cores: launch it once per run.
export function launch(puppeteer, name) {
  if (name === 'chromium')
    return puppeteer.launch({ executablePath: '/usr/bin/chromium', headless: true, args: ['--headless=new', '--no-sandbox', '--enable-unsafe-webgpu'] });
  if (name === 'firefox')
    return puppeteer.launch({ browser: 'firefox', executablePath: '/usr/bin/firefox-esr', headless: true, protocolTimeout: 600000,
                              extraPrefsFirefox: { 'dom.webgpu.enabled': true, 'gfx.webgpu.ignore-blocklist': true } });
  throw new Error(`unknown browser ${name}: chromium or firefox`);
}
