// Launches the headless browsers the tests and benchmarks drive (Debian's packages), with WebGPU on.
// Firefox can take a minute to start on 2 cores: launch it once per run. `webgpu: false` starts
// Chromium as it comes on Linux, without WebGPU's flag (for the no-WebGPU message).
export function launch(puppeteer, name, { webgpu = true } = {}) {
  if (name === 'chromium')
    return puppeteer.launch({ executablePath: '/usr/bin/chromium', headless: true,
                              args: ['--headless=new', '--no-sandbox', ...(webgpu ? ['--enable-unsafe-webgpu'] : [])] });
  if (name === 'firefox')
    return puppeteer.launch({ browser: 'firefox', executablePath: '/usr/bin/firefox-esr', headless: true, protocolTimeout: 600000,
                              extraPrefsFirefox: { 'dom.webgpu.enabled': true, 'gfx.webgpu.ignore-blocklist': true } });
  throw new Error(`unknown browser ${name}: chromium or firefox`);
}
