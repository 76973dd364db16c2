// End-to-end: dist/index.html opened from disk (file://) in headless Chromium, used through its controls.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, analyse, download, exportCsv, inkedFraction } from './browser.mjs';
import { gaussian, davarRows, octave, decade } from './reference.mjs';
import { WindowStore, heatmapInput } from '../../www/client/run-results.js';

const dir = mkdtempSync(join(tmpdir(), 'davar-e2e-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

/** A recording with a header, a time column, a lost stretch (NaN) and unreadable words. */
function recording(samples, seed) {
  const next = gaussian(seed);
  const w = Array.from({ length: samples }, (_, j) => 15 + (j > samples / 2 ? 3 : 1) * next());
  for (let j = 900; j < 1200 && j < samples; j++) w[j] = NaN;
  const lines = ['time_s,gyro_x'];
  w.forEach((v, j) => {
    const field = j === 2000 ? 'ERR#' : Number.isNaN(v) ? 'NaN' : String(v);
    lines.push(`${(j * 0.01).toFixed(2)},${field}`);
  });
  if (samples > 2000) w[2000] = NaN;
  return { w, text: lines.join('\n') + '\n' };
}

const HEADER = 'window,t_centre_s,m,tau_s,avar,adev,terms_valid,terms_total';

function compareCsv(csv, expected) {
  const lines = csv.trim().split('\n');
  assert.equal(lines[0], HEADER);
  assert.equal(lines.length - 1, expected.length, 'one row per (window, τ)');
  let nan = 0;
  expected.forEach((want, i) => {
    const [k, t, m, tau, avar, adev, valid, total] = lines[i + 1].split(',');
    const where = `row ${i + 1} (window ${want.window}, m ${want.m})`;
    assert.equal(Number(k), want.window, where);
    assert.ok(Math.abs(Number(t) - want.tCentre) < 1e-9, where);
    assert.equal(Number(m), want.m, where);
    assert.ok(Math.abs(Number(tau) - want.tau) < 1e-12, where);
    assert.equal(Number(valid), want.termsValid, where);
    assert.equal(Number(total), want.termsTotal, where);
    if (Number.isNaN(want.avar)) {
      assert.equal(avar, 'NaN', `${where}: NaN written as NaN`);
      assert.equal(adev, 'NaN', where);
      nan++;
    } else {
      assert.ok(Math.abs(Number(avar) - want.avar) <= 1e-9 * want.avar, `${where}: ${avar} vs ${want.avar}`);
      assert.ok(Math.abs(Number(adev) - Math.sqrt(want.avar)) <= 1e-9 * Math.sqrt(want.avar), where);
    }
  });
  return nan;
}

test('analyse a recording from file://, draw, export the CSV, run again, with no network request', async () => {
  const { page, requests, problems } = await openPage(browser);
  const { w, text } = recording(6000, 7);
  const file = join(dir, 'gyro.csv');
  writeFileSync(file, text);

  const first = { tau0: 0.01, window: 500, step: 37, taus: 'octave', gaps: 'omit', column: 'gyro_x' };
  assert.equal(await analyse(page, file, first), 'done', await page.textContent('[data-testid=error]'));
  assert.match(await page.textContent('[data-testid=status]'), /6,000 samples/);
  assert.match(await page.textContent('[data-testid=status]'), /301 unreadable values/);
  assert.match(await page.textContent('[data-testid=error]'), /^line 902: unreadable value "NaN" taken as missing/);
  // The surface fills its canvas; the curve and the coefficient traces are lines on white.
  for (const [canvas, share] of [['plot-adev', 0.05], ['plot-surface', 0.3], ['plot-coeffs', 0.01]]) {
    const inked = await inkedFraction(page, canvas);
    assert.ok(inked > share, `${canvas} has drawn (${(100 * inked).toFixed(1)} % inked)`);
  }
  const nan = compareCsv(await exportCsv(page), davarRows(w, { ...first, grid: octave }));
  // The lower and upper confidence surfaces can be drawn in place of the ADEV surface.
  const surfaceImage = () => page.$eval('[data-testid=plot-surface]', (c) => c.toDataURL());
  // The bounds come from the run's worker: the surface is redrawn once they arrive.
  const redrawnFrom = async (before) => {
    for (let tries = 0; tries < 50; tries++) {
      const now = await surfaceImage();
      if (now !== before) return now;
      await page.waitForTimeout(100);
    }
    return before;
  };
  const adevImage = await surfaceImage();
  await page.selectOption('[data-testid=opt-surface]', 'lo');
  const lowImage = await redrawnFrom(adevImage);
  await page.selectOption('[data-testid=opt-surface]', 'hi');
  assert.ok(lowImage !== adevImage && (await redrawnFrom(lowImage)) !== lowImage, 'the confidence surfaces are drawn');
  await page.selectOption('[data-testid=opt-surface]', 'adev');
  // The confidence surfaces bracket every finite ADEV; the coefficients have a row per window.
  const ciRows = (await download(page, 'export-ci')).text.trim().split('\n');
  assert.equal(ciRows[0], 'channel,window,t_centre_s,m,tau_s,adev,adev_lo,adev_hi,edf');
  for (const row of ciRows.slice(1)) {
    assert.equal(row.split(',')[0], 'gyro_x');
    const [, , , , , adev, lo, hi] = row.split(',').map(Number);
    if (Number.isFinite(adev)) assert.ok(lo <= adev && adev <= hi, row);
  }
  const coeffRows = (await download(page, 'export-coeffs')).text.trim().split('\n');
  assert.equal(coeffRows[0], 'channel,window,t_centre_s,Q,N,B,K,R,Q_err,N_err,B_err,K_err,R_err');
  assert.equal(coeffRows.length - 1, new Set(ciRows.slice(1).map((r) => r.split(',')[1])).size);
  assert.ok(nan > 0, 'windows inside the lost stretch are NaN under "omit"');

  // A second run in the same page, other options.
  const second = { tau0: 0.5, window: 300, step: 100, taus: 'decade', gaps: 'zero', column: '1' };
  assert.equal(await analyse(page, file, second), 'done');
  assert.equal(compareCsv(await exportCsv(page), davarRows(w, { ...second, grid: decade })), 0, '"zero" never gives NaN');
  // Every m of the window: enough τ for the page's DAVAR to be split in bands across its workers, joined again.
  const third = { tau0: 0.01, window: 400, step: 50, taus: 'all', gaps: 'omit', column: '1' };
  assert.equal(await analyse(page, file, third), 'done');
  compareCsv(await exportCsv(page), davarRows(w, { ...third, grid: (maxM) => Array.from({ length: maxM }, (_, i) => i + 1) }));

  const external = requests.filter((u) => !/^(file|blob|data):/.test(u));
  assert.deepEqual(external, [], 'the page asks for nothing outside the disk');
  assert.deepEqual(problems, []);
});

test('bad options and a malformed file give a clear error and the page keeps working', async () => {
  const { page } = await openPage(browser);
  const file = join(dir, 'small.txt');
  writeFileSync(file, Array.from({ length: 400 }, (_, j) => String(Math.sin(j))).join('\n'));
  assert.equal(await analyse(page, file, { window: 2, step: 1 }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /window/);
  assert.equal(await analyse(page, file, { window: 100, step: 1.5 }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /step/);
  const utf16 = join(dir, 'utf16.txt');
  writeFileSync(utf16, Buffer.from('rate\n1.5\n2.5\n'.repeat(200), 'utf16le'));
  assert.equal(await analyse(page, utf16, { window: 100, step: 10 }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /UTF-16/);
  const binary = join(dir, 'binary.bin');
  writeFileSync(binary, Buffer.from(new Float32Array(Array.from({ length: 500 }, (_, j) => 15 + Math.sin(j))).buffer));
  assert.equal(await analyse(page, binary, { window: 100, step: 10 }), 'done');
  assert.match(await page.textContent('[data-testid=error]'), /read as f32le/);
  assert.equal(await analyse(page, binary, { window: 100, step: 10, format: 'i16le', channels: 2, column: '1' }), 'done');
  assert.match(await page.textContent('[data-testid=status]'), /500 samples/);
  assert.equal(await analyse(page, binary, { window: 100, step: 10, format: 'f32le', channels: 2, column: '2' }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /channel 2 does not exist/);
  assert.equal(await analyse(page, file, { window: 100, step: 10, column: 'gz' }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /"gz"/);
  assert.equal(await analyse(page, file, { window: 100, step: 10, column: '0', format: 'auto', channels: 1 }), 'done');
});

/** A white f32 record of `length` samples about `bias` (seed `seed`), NaN over samples `lost` = [from, to),
 * written to `name` in the test directory. */
function lossyF32Record(name, length, bias, seed, [from, to]) {
  const next = gaussian(seed);
  const w = Float32Array.from({ length }, () => bias + next());
  w.fill(NaN, from, to);
  const file = join(dir, name);
  writeFileSync(file, new Uint8Array(w.buffer));
  return { w, file };
}

/** `file` analysed with `options` on each number of workers of `workerCounts`: per run, the status line and the
 * exports `ids`. */
async function exportsOnWorkers(workerCounts, file, options, ids) {
  const runs = [];
  for (const cores of workerCounts) {
    const { page, problems } = await openPage(browser, { cores });
    assert.equal(await analyse(page, file, options), 'done', await page.textContent('[data-testid=error]'));
    const status = await page.textContent('[data-testid=status]');
    const texts = [];
    for (const id of ids) texts.push((await download(page, id)).text);
    runs.push({ status, texts });
    assert.deepEqual(problems, []);
    await page.context().close();
  }
  return runs;
}

test('three workers share one read of a file of many pieces: the exports of one worker, and the classical DAVAR', async () => {
  // 5 M samples as f32 (20 MB: five of the pieces a file is read in), 10 s of them lost.
  const { w, file } = lossyF32Record('pieces.f32', 5_000_000, 15, 23, [3_000_000, 3_001_000]);
  const options = { format: 'f32le', channels: '1', column: '0', tau0: 0.01, window: 200, step: 50_000, taus: 'all', gaps: 'omit' };
  const runs = await exportsOnWorkers([1, 3], file, options, ['export-csv', 'export-overall', 'export-coeffs', 'export-events']);
  for (const { status } of runs) assert.match(status, /5,000,000 samples/);
  const exported = runs.map((r) => r.texts);
  assert.deepEqual(exported[1], exported[0], 'the same exports, byte for byte');
  assert.match(exported[0][3], /\n0,lost data,30000,30010,1000\n/);
  const all = (maxM) => Array.from({ length: maxM }, (_, i) => i + 1);
  assert.equal(compareCsv(exported[0][0], davarRows(Array.from(w), { ...options, grid: all })), 99, 'the window over the loss is NaN at every m');
});

test('the whole-record curve takes its short τ from the DAVAR of whichever worker has them: the same bytes on 1, 2 and 3 workers, and the classical whole-record OADEV', async () => {
  // Overlapping windows (4000 samples, step 1000): every octave m up to 1024 on the curve is summed from the
  // DAVAR's segments, in band 0, a middle band or the curves' own; 2 s of the record lost.
  const { w, file } = lossyF32Record('shared-sums.f32', 300_000, 3, 31, [100_000, 100_200]);
  const options = { format: 'f32le', channels: '1', column: '0', tau0: 0.01, window: 4000, step: 1000, taus: 'octave', gaps: 'omit' };
  const exported = (await exportsOnWorkers([1, 2, 3], file, options, ['export-overall'])).map((r) => r.texts[0]);
  assert.equal(exported[1], exported[0], '2 workers: the same curve, byte for byte');
  assert.equal(exported[2], exported[0], '3 workers: the same curve, byte for byte');
  // The record as one window is the classical whole-record OADEV (at the m the DAVAR gives).
  const whole = davarRows(Array.from(w), { ...options, window: w.length, step: w.length, grid: () => octave(1024) });
  const rows = exported[0].trim().split('\n').slice(1).map((line) => line.split(',')).filter((r) => r[1] === 'oadev');
  let compared = 0;
  for (const want of whole) {
    const row = rows.find((r) => Number(r[2]) === want.m);
    if (!row) continue;
    assert.ok(Math.abs(Number(row[4]) / want.avar - 1) < 1e-9, `m ${want.m}: ${row[4]} vs ${want.avar}`);
    compared++;
  }
  assert.equal(compared, 11);
});

test('a surface of more windows than pixel columns draws one a column, coloured over every window', () => {
  const input = (() => {
    // 10 windows of 2 τ; window 4 (not drawn at 4 columns) holds the smallest and the largest value.
    const values = Float64Array.from({ length: 20 }, (_, i) => 1 + (i % 5) / 10);
    values[8] = 0.01;
    values[9] = 100;
    values[6] = NaN;
    const store = new WindowStore();
    const windows = { k: Uint32Array.from({ length: 10 }, (_, i) => i), tCentre: Float64Array.from({ length: 10 }, (_, i) => 5 + 10 * i), adev: values };
    // Each window's extremes, as the engine's takeWindows gives them.
    const row = (r) => [values[2 * r], values[2 * r + 1]].filter((v) => v > 0 && v < Infinity);
    const adevMin = Float64Array.from({ length: 10 }, (_, r) => Math.min(...row(r)));
    const adevMax = Float64Array.from({ length: 10 }, (_, r) => Math.max(...row(r)));
    store.add({ ...windows, adevMin, adevMax, avar: values, termsValid: new Uint32Array(20), coefficients: new Float64Array(50), errors: new Float64Array(50) });
    const w = store.view();
    const shown = (columns, extremes) => {
      const h = heatmapInput({ tCentre: w.tCentre, k: w.k, values: w.adev, width: 2 }, columns, extremes);
      return { k: Array.from(h.k), scale: Array.from(h.scale), values: Array.from(h.values).slice(0, 4) };
    };
    return { fromStore: shown(4, [w.adevMin, w.adevMax]), fromCells: shown(4, null), all: shown(10, null) };
  })();
  assert.deepEqual(input.fromStore, { k: [0, 3, 6, 9], scale: [0.01, 100], values: [1, 1.1, NaN, 1.2] });
  assert.deepEqual(input.fromCells, input.fromStore);
  assert.deepEqual(input.all.k, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
});

test('cancel stops a long run promptly and the next run works', async () => {
  const { page } = await openPage(browser);
  const next = gaussian(3);
  const big = join(dir, 'long.txt');
  writeFileSync(big, Array.from({ length: 3_000_000 }, () => next().toFixed(6)).join('\n'));
  await page.setInputFiles('[data-testid=file-input]', big);
  // Every m of a long window: slow per sample, yet few windows to hold.
  await page.fill('[data-testid=opt-window]', '20000');
  await page.fill('[data-testid=opt-step]', '5000');
  await page.selectOption('[data-testid=opt-taus]', 'all');
  await page.click('[data-testid=run]');
  await page.waitForFunction(() => document.querySelector('[data-testid=progress]').value > 0, null, { timeout: 60_000 });
  await page.waitForTimeout(500);
  assert.equal(await page.getAttribute('[data-testid=status]', 'data-state'), 'running');
  const t0 = Date.now();
  await page.click('[data-testid=cancel]');
  await page.waitForFunction(() => document.querySelector('[data-testid=status]').dataset.state === 'cancelled', null, { timeout: 5_000 });
  assert.ok(Date.now() - t0 < 2_000, 'cancelled within 2 s');
  const small = join(dir, 'after-cancel.txt');
  writeFileSync(small, Array.from({ length: 2000 }, () => next().toFixed(6)).join('\n'));
  assert.equal(await analyse(page, small, { window: 200, step: 20, taus: 'octave' }), 'done');
});

test('the fit table reads the angle random walk of white noise off the whole-record curve', async () => {
  const { page } = await openPage(browser);
  const next = gaussian(11);
  // σ = 1 °/h at τ0 = 0.01 s: N = σ·√τ0 = 0.1 (°/h)·√s = 0.1/60 °/√h.
  const file = join(dir, 'white.txt');
  writeFileSync(file, Array.from({ length: 200_000 }, () => next().toFixed(6)).join('\n'));
  assert.equal(await analyse(page, file, { tau0: 0.01, window: 20000, step: 5000, taus: 'octave', gaps: 'omit', column: '0' }), 'done');
  const rows = await page.$$eval('[data-testid=fit-table] tbody tr', (r) => r.map((tr) => [tr.dataset.term, ...[...tr.cells].map((c) => c.textContent)]));
  assert.deepEqual(rows.map((r) => r[0]), ['Q', 'N', 'B', 'K', 'R']);
  const n = Number(rows[1][2]);
  assert.ok(Math.abs(n / (0.1 / 60) - 1) < 0.05, `N = ${n} °/√h`);
  assert.equal(rows[1].at(-1), '°/√h');
  // Read at τ = 1 s the curve gives the same ARW.
  const readings = await page.textContent('[data-testid=line-readings]');
  const read = Number(readings.match(/angle random walk at τ = 1 s ([0-9.e-]+) °\/√h/)[1]);
  assert.ok(Math.abs(read / (0.1 / 60) - 1) < 0.05, readings);
});

test('an explicit m list is the τ grid, clipped to the window; a bad list is refused', async () => {
  const { page } = await openPage(browser);
  const next = gaussian(17);
  const file = join(dir, 'm-list.txt');
  writeFileSync(file, Array.from({ length: 5000 }, () => next().toFixed(6)).join('\n'));
  const options = { tau0: 0.01, window: 1000, step: 250, taus: 'list', 'm-list': '3, 1 10;700', column: '0' };
  assert.equal(await analyse(page, file, options), 'done');
  const rows = (await exportCsv(page)).trim().split('\n').slice(1).map((l) => l.split(','));
  // Window 0 holds the allowed m (≤ W/2 − 1 = 499) in increasing order.
  assert.deepEqual(rows.filter((r) => r[0] === '0').map((r) => Number(r[2])), [1, 3, 10]);
  assert.equal(rows.length, 17 * 3);
  assert.equal(await analyse(page, file, { ...options, 'm-list': '1, 0.5' }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /option m list: "0\.5" is not a whole number ≥ 1/);
  assert.equal(await analyse(page, file, { ...options, 'm-list': '2' }), 'done');
});
