// The long-record benchmark through the page: dist/index.html from file:// in headless Chromium, the record picked
// in the file input, the same analysis as benches/stream-node.mjs, timed from the click on Run to "done".
// Prints one JSON line. Usage: node benches/stream-chromium.mjs <file.f32> [cores], cores being the
// navigator.hardwareConcurrency the page sees (its workers: one a core, at most four; default the machine's).
import { statSync } from 'node:fs';
import { launch, openPage, analyse } from '../tests/e2e/browser.mjs';
import { streamSettings } from './settings.mjs';

const path = process.argv[2];
const cores = process.argv[3] ? Number(process.argv[3]) : undefined;
const browser = await launch();
try {
  const { page, requests } = await openPage(browser, { cores });
  const started = performance.now();
  const state = await analyse(page, path, {
    format: 'f32le', channels: 1, column: '0', tau0: streamSettings.tau0, window: streamSettings.window,
    step: streamSettings.step, taus: 'list', 'm-list': streamSettings.taus.join(', '),
  }, 600_000);
  const seconds = (performance.now() - started) / 1000;
  const status = await page.textContent('[data-testid=status]');
  if (state !== 'done') throw new Error(`the page ended in state ${state}: ${status} ${await page.textContent('[data-testid=error]')}`);
  const wasmBytes = Number(await page.getAttribute('[data-testid=memory]', 'data-bytes'));
  const samples = statSync(path).size / 4;
  const outside = requests.filter((u) => !/^(file|blob|data):/.test(u));
  const workers = await page.evaluate(() => davarPage.workers);
  console.log(JSON.stringify({ samples, seconds, status, workers, peakWasmBytes: wasmBytes, networkRequests: outside.length }));
} finally {
  await browser.close();
}
