// The embedding examples in headless Chromium, served over http from the repository (module workers and
// import maps need http): examples/element.html (<davar-surface>) and examples/module.html (the API).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, root, serve } from './browser.mjs';

let server;
let origin;
let browser;

before(async () => {
  ({ server, origin } = await serve(root, /^\/(examples|pkg\/npm)\//));
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.close();
});

async function open(path) {
  const page = await browser.newPage();
  const requests = [];
  const problems = [];
  page.on('request', (r) => requests.push(r.url()));
  page.on('pageerror', (e) => problems.push(e.message));
  await page.goto(`${origin}${path}`);
  return { page, requests, problems };
}

test('<davar-surface> analyses a picked file, draws its plots and reports through events', async () => {
  const davar = createRequire(import.meta.url)(join(root, 'pkg', 'npm', 'node', 'davar.js'));
  const rate = davar.simulateGyro({ samples: 100_000, tau0: 0.0025, N: 0.05, seed: 2 });
  const file = join(mkdtempSync(join(tmpdir(), 'davar-element-')), 'gyro.txt');
  writeFileSync(file, `rate\n${Array.from(rate, (v) => v.toFixed(6)).join('\n')}\n`);
  const { page, requests, problems } = await open('/examples/element.html');
  await page.setInputFiles('#file', file);
  await page.waitForSelector('#summary[data-state=done]', { timeout: 60_000 });
  // (100,000 − 4,000) / 1,000 + 1 windows.
  assert.equal(await page.textContent('#summary'), '100000 samples, 97 windows');
  for (const part of ['adev', 'surface', 'coefficients']) {
    const inked = await page.$eval('#view', (el, p) => {
      const canvas = el.shadowRoot.querySelector(`[part=${p}]`);
      const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
      let n = 0;
      for (let i = 0; i < data.length; i += 4) if (data[i] < 200 || data[i + 1] < 200 || data[i + 2] < 200) n++;
      return n / (data.length / 4);
    }, part);
    assert.ok(inked > 0.02, `${part} canvas ${(100 * inked).toFixed(1)} % inked`);
  }
  const state = await page.$eval('#view', (el) => el.shadowRoot.querySelector('[part=status]').dataset.state);
  assert.equal(state, 'done');
  // A bad option is reported as an event and in the element's status; the next run works.
  await page.$eval('#view', (el) => el.setAttribute('window', '2'));
  await page.setInputFiles('#file', []);
  await page.setInputFiles('#file', file);
  await page.waitForSelector('#summary[data-state=error]');
  assert.match(await page.textContent('#summary'), /window/);
  await page.$eval('#view', (el) => el.setAttribute('window', '4000'));
  await page.setInputFiles('#file', []);
  await page.setInputFiles('#file', file);
  await page.waitForSelector('#summary[data-state=done]');
  assert.deepEqual(requests.filter((u) => !u.startsWith(origin)), []);
  assert.deepEqual(problems, []);
  await page.close();
});

test('the ES module example computes an ADEV table and the fitted N', async () => {
  const { page, problems } = await open('/examples/module.html');
  await page.waitForSelector('#out[data-state=done]', { timeout: 30_000 });
  const text = await page.textContent('#out');
  const n = Number(text.match(/^N = (\S+)/m)[1]);
  assert.ok(Math.abs(n / 0.3 - 1) < 0.05, `N = ${n}`);
  assert.match(text, /^DAVAR: 37 windows of 14 τ$/m);
  assert.deepEqual(problems, []);
  await page.close();
});
