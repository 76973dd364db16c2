// End-to-end: the page reads what the field writes — a gzip-compressed CSV, a zip of two CSVs (one chosen from the
// archive's directory), a LAS 2.0 log — and says clearly when a file goes away while it is read.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync, unlinkSync, openSync, writeSync, closeSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { execFileSync } from 'node:child_process';
import { gzipSync } from 'node:zlib';
import { launch, openPage, analyse, exportCsv } from './browser.mjs';
import { gaussian } from './reference.mjs';

const dir = mkdtempSync(join(tmpdir(), 'davar-formats-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

function csv(samples, seed, sigma = 1) {
  const next = gaussian(seed);
  const lines = ['t_s,gx'];
  for (let j = 0; j < samples; j++) lines.push(`${(j * 0.01).toFixed(2)},${(sigma * next()).toFixed(6)}`);
  return `${lines.join('\n')}\n`;
}

const OPTIONS = { tau0: 0.01, window: 2000, step: 1000, column: 'gx', 'time-column': 't_s' };

test('a gzip-compressed CSV gives the same analysis as the CSV', async () => {
  const { page, problems } = await openPage(browser);
  const text = csv(20_000, 3);
  writeFileSync(join(dir, 'run.csv'), text);
  writeFileSync(join(dir, 'run.csv.gz'), gzipSync(text));
  assert.equal(await analyse(page, join(dir, 'run.csv'), OPTIONS), 'done');
  const plain = await exportCsv(page);
  await page.setInputFiles('[data-testid=file-input]', join(dir, 'run.csv.gz'));
  await page.waitForFunction(() => /in a gzip/.test(document.querySelector('[data-testid=detected]').textContent));
  // The preview shows the decompressed lines.
  assert.match(await page.textContent('[data-testid=preview]'), /^t_s,gx\n0\.00,/);
  assert.equal(await analyse(page, join(dir, 'run.csv.gz'), OPTIONS), 'done');
  assert.match(await page.textContent('[data-testid=status]'), /read from a gzip/);
  assert.equal(await exportCsv(page), plain);
  assert.deepEqual(problems, []);
});

test('a zip of two CSVs lists them, and the one chosen is read', async () => {
  const { page, problems } = await openPage(browser);
  const [quiet, loud] = [csv(10_000, 4, 1), csv(10_000, 5, 10)];
  writeFileSync(join(dir, 'quiet.csv'), quiet);
  writeFileSync(join(dir, 'loud.csv'), loud);
  const archive = join(dir, 'both.zip');
  execFileSync('python3', ['-c', `import zipfile, sys
with zipfile.ZipFile(sys.argv[1], 'w', zipfile.ZIP_DEFLATED) as z:
    z.write(sys.argv[2], 'quiet.csv'); z.write(sys.argv[3], 'loud.csv')`, archive, join(dir, 'quiet.csv'), join(dir, 'loud.csv')]);
  assert.equal(await analyse(page, join(dir, 'loud.csv'), OPTIONS), 'done');
  const loudCsv = await exportCsv(page);
  await page.setInputFiles('[data-testid=file-input]', archive);
  await page.waitForFunction(() => !document.getElementById('entry-box').hidden);
  assert.deepEqual(await page.$$eval('[data-testid=opt-entry] option', (o) => o.map((x) => x.value)), ['quiet.csv', 'loud.csv']);
  await page.selectOption('[data-testid=opt-entry]', 'loud.csv');
  await page.waitForFunction(() => /\(loud\.csv\)/.test(document.querySelector('[data-testid=detected]').textContent));
  assert.equal(await analyse(page, archive, OPTIONS), 'done');
  assert.match(await page.textContent('[data-testid=status]'), /read from a zip \(loud\.csv\)/);
  assert.equal(await exportCsv(page), loudCsv);
  assert.deepEqual(problems, []);
});

test('a LAS 2.0 log is read by its curve names, with units, NULL values and its time index', async () => {
  const { page, problems } = await openPage(browser);
  const next = gaussian(6);
  const rows = Array.from({ length: 8000 }, (_, j) => `${(j * 10).toFixed(0)}   ${j === 100 ? '-999.25' : next().toFixed(5)}   ${next().toFixed(5)}`);
  const las = ['~VERSION INFORMATION', ' VERS.   2.0 : CWLS LOG ASCII STANDARD - VERSION 2.0', ' WRAP.   NO  : ONE LINE PER STEP',
    '~WELL INFORMATION', ' NULL.   -999.25 : NULL VALUE', ' WELL.   MWD-7 : WELL', '~CURVE INFORMATION', ' ETIM.MS  : ELAPSED TIME',
    ' GYRX.DEG/H : GYRO X', ' GYRY.DEG/H : GYRO Y', '~A', ...rows].join('\n');
  const file = join(dir, 'mwd.las');
  writeFileSync(file, `${las}\n`);
  await page.setInputFiles('[data-testid=file-input]', file);
  await page.waitForFunction(() => /LAS 2\.0 log, curves: ETIM \(MS\), GYRX \(DEG\/H\), GYRY \(DEG\/H\)/.test(document.querySelector('[data-testid=detected]').textContent));
  assert.equal(await analyse(page, file, { tau0: 1, window: 1000, step: 500, column: 'GYRX', 'time-column': '' }), 'done');
  const status = await page.textContent('[data-testid=status]');
  assert.match(status, /LAS log/);
  // τ0 from the time index in ms: 10 ms.
  assert.match(status, /τ0 = 0\.01 s from the time column/);
  assert.match(await page.textContent('[data-testid=error]'), /1 value\(s\) equal to the LAS NULL value \(-999\.25\) taken as missing/);
  // A depth-indexed log is refused with the reason.
  const depth = join(dir, 'depth.las');
  writeFileSync(depth, `${las.replace(' ETIM.MS  : ELAPSED TIME', ' DEPT.M  : DEPTH')}\n`);
  assert.equal(await analyse(page, depth, { column: 'GYRX' }), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /indexed by depth \(DEPT, M\): a dynamic Allan variance needs samples in time/);
  assert.deepEqual(problems, []);
});

test('a file that goes away while it is read stops with a message that says so, keeping what was computed', async () => {
  const { page } = await openPage(browser);
  const file = join(dir, 'vanishing.txt');
  const fd = openSync(file, 'w');
  const block = Array.from({ length: 100_000 }, (_, j) => ((j * 7919) % 1000 / 1000).toFixed(6)).join('\n') + '\n';
  while (statSync(file).size < 120 * 1024 * 1024) writeSync(fd, block);
  closeSync(fd);
  await page.setInputFiles('[data-testid=file-input]', file);
  await page.fill('[data-testid=opt-window]', '4000');
  await page.fill('[data-testid=opt-step]', '4000');
  await page.click('[data-testid=run]');
  await page.waitForFunction(() => document.querySelector('[data-testid=progress]').value > 0.1, null, { timeout: 60_000 });
  unlinkSync(file);
  await page.waitForFunction(() => ['done', 'error'].includes(document.querySelector('[data-testid=status]').dataset.state), null, { timeout: 60_000 });
  assert.equal(await page.getAttribute('[data-testid=status]', 'data-state'), 'error');
  assert.match(await page.textContent('[data-testid=error]'), /vanishing\.txt could not be read from byte [\d,]+: it changed, moved or went away while it was being read/);
  const rows = (await exportCsv(page)).trim().split('\n').length - 1;
  assert.ok(rows > 100, `${rows} rows kept and exportable`);
});
