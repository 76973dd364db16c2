// End-to-end: the bundled FOG example through its button, and a 200 MB text file streamed with bounded memory.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, openSync, writeSync, closeSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, download, exportCsv } from './browser.mjs';

const dir = mkdtempSync(join(tmpdir(), 'davar-stream-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

const state = (page) => page.getAttribute('[data-testid=status]', 'data-state');

test('the FOG example is one click away: three gyros, τ0 from the time column, the lost telemetry seen', async () => {
  const { page, requests } = await openPage(browser);
  await page.click('[data-testid=example]');
  await page.waitForFunction(() => ['done', 'error'].includes(document.querySelector('[data-testid=status]').dataset.state), null, { timeout: 120_000 });
  const status = await page.textContent('[data-testid=status]');
  assert.equal(await state(page), 'done', `${status} ${await page.textContent('[data-testid=error]')}`);
  assert.match(status, /372,000 samples/);
  assert.match(status, /3 channels/);
  assert.match(status, /τ0 = 0\.0025 s from the time column/);
  assert.match(status, /21,600 unreadable values/); // 18 s × 400 Hz × 3 gyros of "####"
  assert.deepEqual(await page.$$eval('[data-testid=opt-channel] option', (o) => o.map((x) => x.textContent)), ['gx', 'gy', 'gz']);
  await page.selectOption('[data-testid=opt-channel]', '1');
  const rows = (await exportCsv(page)).trim().split('\n').slice(1).map((l) => l.split(','));
  // (372000 − 40000)/4000 + 1 = 84 windows of the octave grid.
  const windows = new Set(rows.map((r) => r[0]));
  assert.equal(windows.size, 84);
  // Windows overlapping 432–450 s miss terms at m = 1; the others are complete.
  for (const [, t, m, , , , valid, total] of rows.filter((r) => r[2] === '1')) {
    const overlaps = Math.abs(Number(t) - 441) < 50 + 9;
    assert.equal(Number(valid) < Number(total), overlaps, `window at ${t} s`);
  }
  // The vibration (330–630 s) raises the short-τ ADEV several times over.
  const adev1 = rows.filter((r) => r[2] === '1').map((r) => [Number(r[1]), Number(r[5])]);
  const mean = (a) => a.reduce((s, v) => s + v, 0) / a.length;
  const quiet = mean(adev1.filter(([t]) => t < 300 || t > 680).map((x) => x[1]));
  const shaking = mean(adev1.filter(([t]) => t > 380 && t < 580).map((x) => x[1]).filter(Number.isFinite));
  assert.ok(shaking > 4 * quiet, `${shaking} vs ${quiet}`);
  // The episodes: the vibration (edges within a window length, 100 s) and the lost telemetry, exactly.
  const events = await page.$$eval('[data-testid=events] li', (li) => li.map((x) => x.textContent));
  assert.ok(events.some((e) => e === 'lost data 432.00–450.00 s (7,200 samples)'), events.join(' | '));
  const vibration = events.map((e) => e.match(/^variance ([0-9.]+)–([0-9.]+) s: .*the typical variance$/)).filter(Boolean);
  assert.equal(vibration.length, 1, events.join(' | '));
  assert.ok(Math.abs(Number(vibration[0][1]) - 330) <= 100 && Math.abs(Number(vibration[0][2]) - 630) <= 100, vibration[0][0]);
  const csv = (await download(page, 'export-events')).text;
  assert.match(csv, /^channel,kind,start_s,end_s,strength\n/);
  assert.match(csv, /\ngy,lost data,432,450,7200\n/);
  assert.deepEqual(requests.filter((u) => !/^(file|blob|data):/.test(u)), []);
});

test('a 200 MB recording streams with bounded memory, a responsive page, growing plots and a prompt cancel', async () => {
  const file = join(dir, 'big.txt');
  const fd = openSync(file, 'w');
  const line = (j) => `${(15 + Math.sin(j * 0.001) + ((j * 7919) % 1000) / 1000).toFixed(6)}\n`;
  let block = '';
  for (let j = 0; j < 100_000; j++) block += line(j);
  while (statSync(file).size < 200 * 1024 * 1024) writeSync(fd, block);
  closeSync(fd);
  const { page } = await openPage(browser);
  await page.setInputFiles('[data-testid=file-input]', file);
  await page.fill('[data-testid=opt-window]', '4000');
  await page.fill('[data-testid=opt-step]', '4000');
  // Every main-thread task over 50 ms is a long task; count redraws (the page's "davar draw" measures); fingerprint
  // the surface as it grows.
  await page.evaluate(() => {
    window.longTasks = [];
    new PerformanceObserver((list) => window.longTasks.push(...list.getEntries().map((e) => e.duration))).observe({ type: 'longtask' });
    window.drawsBefore = performance.getEntriesByName('davar draw').length;
  });
  // The surface shrunk to 64 × 42 pixels (reading the whole canvas back would itself be a long task).
  const fingerprint = () => page.$eval('[data-testid=plot-surface]', (c) => {
    const small = Object.assign(document.createElement('canvas'), { width: 64, height: 42 });
    small.getContext('2d').drawImage(c, 0, 0, 64, 42);
    const { data } = small.getContext('2d').getImageData(0, 0, 64, 42);
    let h = 0;
    for (let i = 0; i < data.length; i++) h = (h * 31 + data[i]) >>> 0;
    return h;
  });
  const states = new Set();
  await page.click('[data-testid=run]');
  const started = Date.now();
  const progress = () => page.$eval('[data-testid=progress]', (p) => p.value);
  await page.waitForFunction(() => document.querySelector('[data-testid=progress]').value > 0.05, null, { timeout: 60_000 });
  const early = await progress();
  await page.waitForFunction((p) => document.querySelector('[data-testid=progress]').value > p + 0.1, early, { timeout: 60_000 });
  // The main thread answers within a frame or two while the worker streams.
  const frame = await page.evaluate(() => new Promise((resolve) => { const t = performance.now(); requestAnimationFrame(() => resolve(performance.now() - t)); }));
  assert.ok(frame < 250, `a frame took ${frame} ms`);
  while (await page.$eval('[data-testid=progress]', (p) => p.value) < 0.6) {
    states.add(await fingerprint());
    await page.waitForTimeout(250);
  }
  const seconds = (Date.now() - started) / 1000;
  const draws = await page.evaluate(() => performance.getEntriesByName('davar draw').length - window.drawsBefore);
  assert.ok(states.size >= 3, `the surface showed ${states.size} distinct states while streaming`);
  assert.ok(draws / seconds >= 4, `${draws} redraws in ${seconds.toFixed(1)} s`);
  const wasmBytes = Number(await page.getAttribute('[data-testid=memory]', 'data-bytes'));
  assert.ok(wasmBytes > 0 && wasmBytes < 96 * 1024 * 1024, `engine memory ${wasmBytes} bytes for a 200 MB file`);
  const heap = await page.evaluate(() => performance.memory ? performance.memory.usedJSHeapSize : 0);
  assert.ok(heap < 64 * 1024 * 1024, `page heap ${heap} bytes`);
  assert.equal(await state(page), 'running');
  const cancelMs = await page.evaluate(() => new Promise((resolve) => {
    const status = document.querySelector('[data-testid=status]');
    const t = performance.now();
    const seen = new MutationObserver(() => {
      if (status.dataset.state === 'cancelled') {
        seen.disconnect();
        resolve(performance.now() - t);
      }
    });
    seen.observe(status, { attributes: true });
    document.querySelector('[data-testid=cancel]').click();
  }));
  assert.ok(cancelMs < 200, `cancel took ${cancelMs} ms`);
  // Long tasks of the run, up to the cancel (the export below is a one-off task of its own).
  const longTasks = await page.evaluate(() => window.longTasks);
  // What was computed stays: drawn, and exportable.
  const rows = (await exportCsv(page)).trim().split('\n').length - 1;
  assert.ok(rows > 1000, `${rows} rows exported after the cancel`);

  // Every redraw is split into tasks of a few ms each; with both cores busy streaming, the scheduler may still
  // stretch one past 50 ms. This is a responsiveness check, not a timing target: no task may come near freezing
  // the page (the longest is printed below).
  const longest = Math.max(0, ...longTasks);
  assert.ok(longest < 150, `main-thread tasks over 50 ms: ${longTasks.map((d) => d.toFixed(0)).join(', ')} ms`);
  assert.ok(longTasks.length <= 3, `main-thread tasks over 50 ms: ${longTasks.map((d) => d.toFixed(0)).join(', ')} ms`);
  console.log(`200 MB stream: engine memory ${(wasmBytes / 1048576).toFixed(1)} MiB, page heap ${(heap / 1048576).toFixed(1)} MiB, frame ${frame.toFixed(0)} ms, ` +
    `${(draws / seconds).toFixed(1)} redraws/s, ${states.size} surface states, ${longTasks.length} task(s) over 50 ms, longest ${longest ? `${longest.toFixed(0)} ms` : 'under 50 ms'}, cancel ${cancelMs.toFixed(1)} ms`);
});

test('"Simulate a gyro" gives back its own noise terms in the fit table', async () => {
  const { page } = await openPage(browser);
  await page.click('[data-testid=simulate]');
  await page.waitForFunction(() => ['done', 'error'].includes(document.querySelector('[data-testid=status]').dataset.state), null, { timeout: 120_000 });
  assert.equal(await state(page), 'done', await page.textContent('[data-testid=error]'));
  const value = async (term) => Number(await page.$eval(`[data-testid=fit-table] tr[data-term=${term}] td:nth-child(2)`, (td) => td.textContent));
  // N 0.3 (°/h)·√s = 0.005 °/√h and B = 0.05 °/h (the floor from 80 to 800 s), from two simulated hours.
  assert.ok(Math.abs((await value('N')) / 0.005 - 1) < 0.1, `N = ${await value('N')}`);
  assert.ok(Math.abs((await value('B')) / 0.05 - 1) < 0.25, `B = ${await value('B')}`);
});
