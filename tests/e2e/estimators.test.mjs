// End-to-end: the Stable32-family estimators on the page's whole-record plots — another deviation over the ADEV
// curves and the time-error plot with an ITU-T mask's verdict — equal to the engine's stability() and maskCheck()
// on the same samples.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, analyse, inkedFraction } from './browser.mjs';
import { gaussian } from './reference.mjs';

const dir = mkdtempSync(join(tmpdir(), 'davar-estimators-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

// A clock: white frequency noise of 1e-11 at τ0 = 1 s, as fractional frequency (unit none).
const next = gaussian(8);
const text = Array.from({ length: 20_000 }, () => (1e-11 * next()).toExponential(6));
const file = join(dir, 'clock.txt');
writeFileSync(file, `${text.join('\n')}\n`);

test('another estimator over the ADEV, and TDEV and MTIE against a mask, as stability() and maskCheck() give them', async () => {
  const { page, problems } = await openPage(browser);
  assert.equal(await analyse(page, file, { tau0: 1, window: 2000, step: 1000, units: 'none' }), 'done');
  const before = await inkedFraction(page, 'plot-adev');
  await page.selectOption('[data-testid=opt-estimators]', 'theoh');
  await page.waitForFunction(() => document.querySelector('[data-testid=estimators-note]').textContent === '');
  // The curve the page draws is the engine's TheoH of the same samples.
  const [drawn, direct] = await page.evaluate(async (t) => {
    const { run, drawAll } = davarPage;
    const c = run.channels[0];
    await drawAll(run);
    const drawnCurve = c.stability.get('theoh');
    const data = Float64Array.from(t, Number);
    return [Array.from(drawnCurve.dev), Array.from(wasm_bindgen.stability(data, { tau0: 1, estimator: 'theoh' }).dev)];
  }, text);
  assert.deepEqual(drawn, direct);
  assert.ok(await inkedFraction(page, 'plot-adev') > before, 'the further curve is drawn');

  // TDEV against G.811: a 1e-11 white FM clock passes it; MTIE of a record of 5e-9 white FM fails it at short τ.
  assert.ok(await inkedFraction(page, 'plot-time-error') > 0.01, 'TDEV drawn');
  await page.selectOption('[data-testid=opt-mask]', 'G.811 PRC');
  await page.waitForFunction(() => /Passes|Fails/.test(document.querySelector('[data-testid=mask-result]').textContent));
  assert.match(await page.textContent('[data-testid=mask-result]'), /^Passes G\.811 PRC at all \d+ τ/);
  await page.selectOption('[data-testid=opt-time-error]', 'tierms');
  await page.waitForFunction(() => /no ITU-T mask/.test(document.querySelector('[data-testid=mask-result]').textContent));
  assert.deepEqual(problems, []);
  await page.close();
});

test('MTIE of a noisy clock fails the mask at the τ maskCheck() names', async () => {
  const noisy = join(dir, 'noisy.txt');
  const n2 = gaussian(9);
  const values = Array.from({ length: 5000 }, () => (5e-8 * n2()).toExponential(6));
  writeFileSync(noisy, `${values.join('\n')}\n`);
  const { page, problems } = await openPage(browser);
  assert.equal(await analyse(page, noisy, { tau0: 1, window: 1000, step: 500, units: 'none' }), 'done');
  await page.selectOption('[data-testid=opt-time-error]', 'mtie');
  await page.selectOption('[data-testid=opt-mask]', 'G.811 PRC');
  await page.waitForFunction(() => /Passes|Fails/.test(document.querySelector('[data-testid=mask-result]').textContent));
  const verdict = await page.textContent('[data-testid=mask-result]');
  const failed = await page.evaluate((t) => {
    const r = wasm_bindgen.stability(Float64Array.from(t, Number), { tau0: 1, estimator: 'mtie' });
    const { pass } = wasm_bindgen.maskCheck('G.811 PRC', 'mtie', r.tau, r.dev);
    return pass.filter((p) => p === false).length;
  }, values);
  assert.ok(failed > 0);
  assert.match(verdict, new RegExp(`^Fails G\\.811 PRC at ${failed} of \\d+ τ`));
  assert.deepEqual(problems, []);
  await page.close();
});
