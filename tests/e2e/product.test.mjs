// End-to-end: the page as a product — its contract test ids, every bundled example run to the end (screenshots
// saved to target/e2e-artifacts/), settings saved and loaded back to the same result, JSON and PNG exports.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, analyse, download, exportCsv, inkedFraction, root, pageUrl } from './browser.mjs';
import { gaussian } from './reference.mjs';

const artifacts = join(root, 'target', 'e2e-artifacts');
const dir = mkdtempSync(join(tmpdir(), 'davar-product-'));
let browser;
before(async () => {
  mkdirSync(artifacts, { recursive: true });
  browser = await launch();
});
after(async () => { await browser.close(); });

const finished = (page) => page.waitForFunction(
  () => ['done', 'error', 'cancelled'].includes(document.querySelector('[data-testid=status]').dataset.state), null, { timeout: 120_000 },
).then(() => page.getAttribute('[data-testid=status]', 'data-state'));

test('every test id of the page contract is present', async () => {
  const { page } = await openPage(browser);
  const ids = ['file-input', 'opt-tau0', 'opt-window', 'opt-step', 'opt-taus', 'opt-gaps', 'opt-column', 'run', 'cancel',
    'progress', 'status', 'error', 'plot-adev', 'plot-surface', 'plot-coeffs', 'export-csv'];
  for (const id of ids) assert.equal(await page.locator(`[data-testid=${id}]`).count(), 1, id);
  assert.equal(await page.$eval('[data-testid=file-input]', (e) => e.type), 'file');
  assert.equal(await page.$eval('[data-testid=progress]', (e) => e.tagName), 'PROGRESS');
  assert.equal(await page.getAttribute('[data-testid=status]', 'data-state'), 'idle');
});

// The paper's signals with its windows: window counts by DESIGN §1, (M − W)/step + 1.
const PAPER = [
  { signal: 'x1', windows: 167 }, { signal: 'x2', windows: 1994 }, { signal: 'x3', windows: 591 },
];

for (const { signal, windows } of PAPER) {
  test(`the paper's ${signal} is one click away and runs to the end`, async () => {
    const { page, requests } = await openPage(browser);
    await page.click(`[data-testid=example-${signal}]`);
    assert.equal(await finished(page), 'done', await page.textContent('[data-testid=error]'));
    assert.match(await page.textContent('[data-testid=status]'), new RegExp(`${windows.toLocaleString('en-US')} windows`));
    for (const id of ['plot-adev', 'plot-surface', 'plot-coeffs']) assert.ok(await inkedFraction(page, id) > 0.02, id);
    const rows = (await exportCsv(page)).trim().split('\n').slice(1).map((l) => l.split(','));
    assert.equal(new Set(rows.map((r) => r[0])).size, windows);
    const adev = (k, m) => Number(rows.find((r) => Number(r[0]) === k && Number(r[2]) === m)[5]);
    if (signal === 'x1') assert.ok(Math.abs(adev(0, 1) - 1) < 0.1, `x1 ADEV(τ0) = ${adev(0, 1)}, σ = 1`);
    // σ grows from 1 to 10 over the record.
    if (signal === 'x2') assert.ok(adev(windows - 1, 1) / adev(0, 1) > 7, 'x2 ADEV(τ0) grows about tenfold');
    // Windows inside the 400–500 s loss have no valid term: NaN under "omit".
    if (signal === 'x3') assert.equal(rows.find((r) => Number(r[1]) === 450 && r[2] === '1')[4], 'NaN');
    assert.deepEqual(requests.filter((u) => !/^(file|blob|data):/.test(u)), []);
    await page.screenshot({ path: join(artifacts, `example-${signal}.png`), fullPage: true });
  });
}

test('the FOG example finishes with its episodes, screenshot saved', async () => {
  const { page } = await openPage(browser);
  await page.click('[data-testid=example]');
  assert.equal(await finished(page), 'done', await page.textContent('[data-testid=error]'));
  assert.ok((await page.locator('[data-testid=events] li').count()) >= 2);
  await page.screenshot({ path: join(artifacts, 'example-fog.png'), fullPage: true });
  // The 3-D surface is drawn, and turns with the arrow keys (or a mouse drag).
  assert.ok(await inkedFraction(page, 'plot-surface-3d') > 0.1);
  const pixels = () => page.$eval('[data-testid=plot-surface-3d]', (c) => c.toDataURL());
  const before = await pixels();
  await page.focus('[data-testid=plot-surface-3d]');
  await page.keyboard.press('ArrowRight');
  await page.waitForFunction((b) => document.querySelector('[data-testid=plot-surface-3d]').toDataURL() !== b, before);
  const box = await page.locator('[data-testid=plot-surface-3d]').boundingBox();
  const turned = await pixels();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 80, box.y + box.height / 2 + 20);
  await page.mouse.up();
  await page.waitForFunction((b) => document.querySelector('[data-testid=plot-surface-3d]').toDataURL() !== b, turned);
  await page.locator('[data-testid=plot-surface-3d]').screenshot({ path: join(artifacts, 'example-fog-3d.png') });
});

test('settings saved and loaded back into a fresh page reproduce the analysis exactly', async () => {
  const next = gaussian(23);
  const file = join(dir, 'gyro.txt');
  writeFileSync(file, `t,gx\n${Array.from({ length: 30_000 }, (_, j) => `${(j * 0.005).toFixed(3)},${j % 997 === 0 ? '####' : next().toFixed(5)}`).join('\n')}\n`);
  const first = await openPage(browser);
  const options = { column: 'gx', 'time-column': 't', window: '3000', step: '700', taus: 'list', 'm-list': '1, 2, 5, 50, 300', gaps: 'zero' };
  assert.equal(await analyse(first.page, file, options), 'done');
  const csv = await exportCsv(first.page);
  const settings = await download(first.page, 'export-settings');
  assert.equal(settings.name, 'davar-settings.json');
  assert.equal(JSON.parse(settings.text).gaps, 'zero');

  const second = await openPage(browser);
  await second.page.setInputFiles('[data-testid=settings-input]', settings.path);
  await second.page.waitForFunction(() => /Settings loaded/.test(document.querySelector('[data-testid=status]').textContent));
  assert.equal(await second.page.inputValue('[data-testid=opt-m-list]'), '1, 2, 5, 50, 300');
  await second.page.setInputFiles('[data-testid=file-input]', file);
  await second.page.click('[data-testid=run]');
  assert.equal(await finished(second.page), 'done');
  assert.equal(await exportCsv(second.page), csv);

  // JSON of every result: the same numbers as the CSV (NaN as null), plus the fits and the whole-record curve.
  const json = JSON.parse((await download(second.page, 'export-json')).text);
  const rows = csv.trim().split('\n').slice(1).map((l) => l.split(','));
  const channel = json.channels[0];
  assert.equal(channel.name, 'gx');
  assert.deepEqual(json.m, [1, 2, 5, 50, 300]);
  rows.forEach((r, i) => assert.equal(channel.windows.avar[i], r[4] === 'NaN' ? null : Number(r[4])));
  assert.equal(channel.windows.coefficients.length, 5 * new Set(rows.map((r) => r[0])).size);
  assert.ok(channel.overall.adev.length > 5);
  assert.equal(json.report.unreadable, 31);

  // Every plot as PNG.
  for (const plot of ['adev', 'surface', 'coeffs']) {
    const png = await download(second.page, `export-png-${plot}`);
    assert.equal(png.name, `gyro-${plot}.png`);
    assert.equal(png.text.slice(1, 4), 'PNG');
  }

  // A file that is not davar settings is refused with what is wrong, and the options stay as they were.
  const bad = join(dir, 'bad-settings.json');
  writeFileSync(bad, JSON.stringify({ davarSettings: 1, gaps: 'sometimes' }));
  await second.page.setInputFiles('[data-testid=settings-input]', bad);
  await second.page.waitForFunction(() => document.querySelector('[data-testid=status]').dataset.state === 'error');
  assert.match(await second.page.textContent('[data-testid=error]'), /"gaps" is "sometimes", which is not one of omit, zero/);
  assert.equal(await second.page.inputValue('[data-testid=opt-gaps]'), 'zero');
});

test('the surface reads out the value under the mouse, and a drag zooms both time plots', async () => {
  const { page } = await openPage(browser);
  await page.click('[data-testid=example-x2]');
  assert.equal(await finished(page), 'done');
  const box = await page.locator('[data-testid=plot-surface]').boundingBox();
  const frame = await page.evaluate(() => davarPage.surfaceShown.frame);
  const scale = box.width / ((await page.$eval('[data-testid=plot-surface]', (c) => c.width)) / frame.scale);
  // Canvas pixel (x, y) of the plotting area → page coordinates.
  const at = (fx, fy) => [box.x + (frame.x + fx * frame.width) * scale, box.y + (frame.y + fy * frame.height) * scale];
  await page.mouse.move(...at(0.5, 0.99));
  const readout = await page.textContent('[data-testid=readout]');
  const match = readout.match(/^window (\d+) \(centre ([\d.]+) s\), τ = ([\d.e-]+) s: ADEV ([\d.e-]+)$/);
  assert.ok(match, readout);
  // The lowest row is τ0 = 0.01 s; the window under the middle is near the record's middle; σ there is about 5.5.
  assert.equal(Number(match[3]), 0.01);
  assert.ok(Math.abs(Number(match[1]) - 997) < 20, readout);
  assert.ok(Math.abs(Number(match[4]) - 5.5) < 1, readout);

  await page.mouse.move(...at(0.25, 0.5));
  await page.mouse.down();
  await page.mouse.move(...at(0.5, 0.5));
  await page.mouse.up();
  await page.waitForFunction(() => !document.querySelector('[data-testid=zoom-reset]').disabled);
  await page.waitForFunction(() => davarPage.surfaceShown.tCentre.length < 1000);
  const zoomed = await page.evaluate(() => [davarPage.surfaceShown.tCentre[0], davarPage.surfaceShown.tCentre[davarPage.surfaceShown.tCentre.length - 1], davarPage.surfaceShown.tCentre.length]);
  const span = frame.t1 - frame.t0;
  assert.ok(Math.abs(zoomed[0] - (frame.t0 + 0.25 * span)) < 0.01 * span, `zoom starts at ${zoomed[0]}`);
  assert.ok(Math.abs(zoomed[1] - (frame.t0 + 0.5 * span)) < 0.01 * span, `zoom ends at ${zoomed[1]}`);
  await page.click('[data-testid=zoom-reset]');
  await page.waitForFunction(() => davarPage.surfaceShown.tCentre.length === 1994);
  // From the keyboard: + shows the middle half, 0 the whole record again.
  await page.focus('[data-testid=plot-surface]');
  await page.keyboard.press('+');
  await page.waitForFunction(() => davarPage.surfaceShown.tCentre.length < 1100 && davarPage.surfaceShown.tCentre.length > 900);
  await page.keyboard.press('0');
  await page.waitForFunction(() => davarPage.surfaceShown.tCentre.length === 1994);
  // Exports stay whole whatever the zoom.
  assert.equal(new Set((await exportCsv(page)).trim().split('\n').slice(1).map((l) => l.split(',')[0])).size, 1994);
});

test('a chosen file is previewed with what the reader detects, and a time column is offered', async () => {
  const file = join(dir, 'with-time.csv');
  writeFileSync(file, `t_s,gx,gy\n${Array.from({ length: 500 }, (_, j) => `${(j * 0.0025).toFixed(4)},${(j % 7) / 10},${(j % 5) / 10}`).join('\n')}\n`);
  const { page } = await openPage(browser);
  await page.setInputFiles('[data-testid=file-input]', file);
  await page.waitForFunction(() => document.querySelector('[data-testid=detected]').textContent !== '');
  assert.match(await page.textContent('[data-testid=detected]'), /^with-time\.csv: text, header: t_s, gx, gy; the first column looks like time stamps$/);
  assert.match(await page.textContent('[data-testid=preview]'), /^t_s,gx,gy\n0\.0000,0,0\n0\.0025,0\.1,0\.1\n/);
  await page.click('[data-testid=apply-detected]');
  assert.equal(await page.inputValue('[data-testid=opt-time-column]'), 't_s');
  assert.equal(await page.inputValue('[data-testid=opt-column]'), 'gx,gy');
  await page.fill('[data-testid=opt-window]', '100');
  await page.fill('[data-testid=opt-step]', '50');
  await page.click('[data-testid=run]');
  assert.equal(await finished(page), 'done');
  assert.match(await page.textContent('[data-testid=status]'), /2 channels, τ0 = 0\.0025 s from the time column/);
});

test('an impossible option is marked next to its field, and the mark goes with the next run', async () => {
  const { page } = await openPage(browser);
  const file = join(dir, 'marks.txt');
  writeFileSync(file, Array.from({ length: 3000 }, (_, j) => String((j * 7) % 11)).join('\n'));
  assert.equal(await analyse(page, file, { window: '2', step: '10' }), 'error');
  assert.equal(await page.getAttribute('[data-testid=opt-window]', 'aria-invalid'), 'true');
  assert.match(await page.textContent('#opt-window-error'), /window/);
  assert.equal(await page.getAttribute('[data-testid=opt-step]', 'aria-invalid'), null);
  assert.equal(await analyse(page, file, { window: '300', step: '10' }), 'done');
  assert.equal(await page.getAttribute('[data-testid=opt-window]', 'aria-invalid'), null);
  assert.equal(await page.locator('.field-error').count(), 0);
});

test('on a high-DPI screen the plots draw at device resolution and the readout still finds its cell', async () => {
  const context = await browser.newContext({ deviceScaleFactor: 2, viewport: { width: 1360, height: 1280 } });
  const page = await context.newPage();
  await page.goto(pageUrl);
  await page.waitForFunction(() => !document.getElementById('run').disabled);
  await page.click('[data-testid=example-x1]');
  assert.equal(await finished(page), 'done');
  const sizes = await page.$eval('[data-testid=plot-surface]', (c) => [c.width, c.height, c.getBoundingClientRect().width]);
  assert.deepEqual(sizes, [1280, 840, 640]);
  const frame = await page.evaluate(() => davarPage.surfaceShown.frame);
  assert.equal(frame.scale, 2);
  assert.ok(frame.width < 640, 'the frame is in CSS pixels');
  assert.ok(await inkedFraction(page, 'plot-surface') > 0.3);
  const box = await page.locator('[data-testid=plot-surface]').boundingBox();
  await page.mouse.move(box.x + frame.x + 0.5 * frame.width, box.y + frame.y + 0.99 * frame.height);
  assert.match(await page.textContent('[data-testid=readout]'), /^window 8[0-6] \(centre [\d.]+ s\), τ = 0\.0100 s: ADEV /);
  await context.close();
});
