// End-to-end robustness: file content reaches the DOM only as text, an engine panic is reported and survived,
// and nothing is requested from outside the disk through errors and exports.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, analyse, exportCsv } from './browser.mjs';

const dir = mkdtempSync(join(tmpdir(), 'davar-robust-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

const HTML = '<img src=x onerror=alert(1)>';

test('an HTML column name is shown literally and runs nothing', async () => {
  const { page, requests, problems } = await openPage(browser);
  const dialogs = [];
  page.on('dialog', (d) => { dialogs.push(d.message()); d.dismiss(); });
  const file = join(dir, 'html.csv');
  writeFileSync(file, `${HTML},b\n` + Array.from({ length: 500 }, (_, j) => `${Math.sin(j)},${j}`).join('\n'));
  assert.equal(await analyse(page, file, { window: 100, step: 10, column: `${HTML},b` }), 'done');
  assert.deepEqual(await page.$$eval('[data-testid=opt-channel] option', (o) => o.map((x) => x.textContent)), [HTML, 'b']);
  await exportCsv(page);
  assert.equal(await analyse(page, file, { window: 100, step: 10, column: 'zz' }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /"zz" is not in the header on line 1: <img src=x onerror=alert\(1\)>, b/);
  assert.equal(await page.$$eval('img', (imgs) => imgs.length), 0, 'no element was made from file content');
  assert.deepEqual(dialogs, []);
  assert.deepEqual(requests.filter((u) => !/^(file|blob|data):/.test(u)), []);
  assert.deepEqual(problems, []);
});

test('an engine panic is reported with its message and the next run works', async () => {
  const { page } = await openPage(browser);
  const long = join(dir, 'long.txt');
  writeFileSync(long, Array.from({ length: 2_000_000 }, (_, j) => ((j * 7919) % 1000 / 100).toFixed(2)).join('\n'));
  await page.setInputFiles('[data-testid=file-input]', long);
  await page.fill('[data-testid=opt-window]', '20000');
  await page.fill('[data-testid=opt-step]', '5000');
  await page.selectOption('[data-testid=opt-taus]', 'all');
  await page.click('[data-testid=run]');
  // Mid-run: the worker hands its event loop back often enough to take the message within its 50 ms.
  await page.waitForFunction(() => document.querySelector('[data-testid=progress]').value > 0, null, { timeout: 60_000 });
  await page.evaluate(() => davarPage.run.worker.post({ type: davarPage.MSG.DEBUG_PANIC }));
  await page.waitForFunction(() => document.querySelector('[data-testid=status]').dataset.state === 'error', null, { timeout: 30_000 });
  assert.match(await page.textContent('[data-testid=error]'), /internal error in the davar engine: .*debugPanic\(\) was called.*restarted/s);
  const small = join(dir, 'small.txt');
  writeFileSync(small, Array.from({ length: 3000 }, (_, j) => String(Math.cos(j))).join('\n'));
  assert.equal(await analyse(page, small, { window: 300, step: 30, taus: 'octave' }), 'done');
});

test('impossible options and a record shorter than the window, through the page', async () => {
  const { page } = await openPage(browser);
  const file = join(dir, 'short.txt');
  writeFileSync(file, Array.from({ length: 50 }, (_, j) => String(Math.sin(j))).join('\n'));
  for (const [options, message] of [
    [{ tau0: 0, window: 10, step: 1 }, /option `tau0`: must be a positive/],
    [{ tau0: -1, window: 10, step: 1 }, /option `tau0`/],
    [{ tau0: 0.01, window: 10, step: -1 }, /option `step`/],
    [{ tau0: 0.01, window: 3, step: 1 }, /option `window`: must be between 4/],
  ]) {
    assert.equal(await analyse(page, file, options), 'error', JSON.stringify(options));
    assert.match(await page.textContent('[data-testid=error]'), message);
  }
  assert.equal(await analyse(page, file, { tau0: 0.01, window: 100, step: 10 }), 'done');
  assert.match(await page.textContent('[data-testid=error]'), /the recording has 50 samples, fewer than one window of 100: no DAVAR window/);
});
