// End-to-end: the whole-record fit as a user reads it — every channel on one plot with a fit table per axis, the
// rate's unit and the input kind, the fit's τ range from its fields and from a drag across the ADEV plot.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, analyse, download } from './browser.mjs';
import { gaussian } from './reference.mjs';

const dir = mkdtempSync(join(tmpdir(), 'davar-fit-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

const TAU0 = 0.01;

/** The fit table as text: per term row its cells; the footer rows by their key. */
async function fitTable(page) {
  return page.$eval('[data-testid=fit-table]', (table) => ({
    head: [...table.tHead.rows].map((r) => [...r.cells].map((c) => c.textContent)),
    rows: Object.fromEntries([...table.tBodies[0].rows].map((r) => [r.dataset.term, [...r.cells].map((c) => c.textContent)])),
    absent: Object.fromEntries([...table.tBodies[0].rows].map((r) => [r.dataset.term, [...r.cells].map((c) => c.classList.contains('absent'))])),
    foot: Object.fromEntries([...table.tFoot.rows].map((r) => [r.dataset.row, [...r.cells].map((c) => c.textContent)])),
  }));
}

/** "0.0200–81.9 s (3.6 decades)" → [0.02, 81.9]. */
function span(text) {
  const m = text.match(/^([0-9.e+-]+)–([0-9.e+-]+) s/);
  assert.ok(m, `a τ span: "${text}"`);
  return [Number(m[1]), Number(m[2])];
}

/** The first channel's fit span once the table no longer shows `before` (it is redrawn in a task of its own). */
async function nextSpan(page, before) {
  await page.waitForFunction((text) => document.querySelector('[data-testid=fit-table] tfoot tr[data-row=span] td:nth-child(2)').textContent !== text, before);
  return page.textContent('[data-testid=fit-table] tfoot tr[data-row=span] td:nth-child(2)');
}

async function setField(page, testid, value) {
  await page.fill(`[data-testid=${testid}]`, value);
  await page.$eval(`[data-testid=${testid}]`, (el) => el.dispatchEvent(new Event('change')));
}

test('three gyros: every curve and fit on one plot, the table per axis, exports with every channel', async () => {
  const { page, problems } = await openPage(browser);
  const sigma = { gx: 1, gy: 2, gz: 4 };
  const next = gaussian(21);
  const lines = ['gx,gy,gz'];
  for (let j = 0; j < 100_000; j++) lines.push([sigma.gx * next(), sigma.gy * next(), sigma.gz * next()].map((v) => v.toFixed(5)).join(','));
  const file = join(dir, 'three.csv');
  writeFileSync(file, `${lines.join('\n')}\n`);
  assert.equal(await analyse(page, file, { tau0: TAU0, window: 10000, step: 5000, column: 'gx,gy,gz' }), 'done');
  const t = await fitTable(page);
  assert.deepEqual(t.head[0], ['term', 'gx', 'gy', 'gz', 'unit']);
  assert.deepEqual(t.head[1], ['fit', '±1σ', 'read', 'fit', '±1σ', 'read', 'fit', '±1σ', 'read']);
  assert.equal(t.rows.N.length, 11);
  // White rate noise of σ (°/h) at τ0: N = σ·√τ0 (°/h)·√s = σ·√τ0 / 60 °/√h, on each axis, fitted and read.
  ['gx', 'gy', 'gz'].forEach((name, i) => {
    const want = (sigma[name] * Math.sqrt(TAU0)) / 60;
    for (const [what, cell] of [['fit', 1 + 3 * i], ['read', 3 + 3 * i]]) {
      const got = Number(t.rows.N[cell]);
      assert.ok(Math.abs(got / want - 1) < 0.05, `${name} N ${what} ${got} vs ${want}`);
    }
    // Only N is present in white noise: B and K are marked absent.
    assert.ok(t.absent.B[1 + 3 * i] && t.absent.K[1 + 3 * i], `${name}: B and K absent`);
    const [lo, hi] = span(t.foot.span[1 + i]);
    assert.ok(Math.log10(hi / lo) >= 2.5, `${name} fit span ${t.foot.span[1 + i]}`);
  });
  // The three channels' colours are all on the ADEV plot.
  const colours = await page.$eval('[data-testid=plot-adev]', (canvas) => {
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    const want = [[31, 119, 180], [214, 96, 39], [44, 160, 44]];
    return want.map((c) => {
      let n = 0;
      for (let i = 0; i < data.length; i += 4) if (Math.abs(data[i] - c[0]) + Math.abs(data[i + 1] - c[1]) + Math.abs(data[i + 2] - c[2]) < 30) n++;
      return n;
    });
  });
  assert.ok(colours.every((n) => n > 50), `each channel's colour is drawn: ${colours}`);

  const channelsOf = (csv) => new Set(csv.trim().split('\n').slice(1).map((l) => l.split(',')[0]));
  const coefficients = await download(page, 'export-coeffs');
  assert.deepEqual([...channelsOf(coefficients.text)], ['gx', 'gy', 'gz']);
  assert.equal(coefficients.name, 'three-coefficients.csv');
  assert.deepEqual([...channelsOf((await download(page, 'export-ci')).text)], ['gx', 'gy', 'gz']);
  const overall = (await download(page, 'export-overall')).text.trim().split('\n');
  assert.equal(overall[0], 'channel,estimator,m,tau_s,var,dev,dev_lo,dev_hi,edf,alpha,fit_adev,in_fit_span');
  for (const name of ['gx', 'gy', 'gz']) {
    const rows = overall.slice(1).map((l) => l.split(',')).filter((r) => r[0] === name);
    assert.ok(rows.every((r) => r[1] === 'oadev'));
    const inside = rows.filter((r) => r[11] === '1');
    assert.ok(inside.length >= 8, `${name}: ${inside.length} τ inside the fit span`);
    // Inside the span the model is within 10 % of the curve (the span's own definition).
    for (const r of inside) assert.ok(Math.abs(Number(r[10]) / Number(r[5]) - 1) <= 0.1 + 1e-9, `${name} τ ${r[3]}: fit ${r[10]} vs ${r[5]}`);
  }
  const json = JSON.parse((await download(page, 'export-json')).text);
  assert.deepEqual(json.channels.map((c) => c.name), ['gx', 'gy', 'gz']);
  json.channels.forEach((c) => {
    const want = (sigma[c.name] * Math.sqrt(TAU0)) / 60;
    assert.ok(Math.abs(c.fit.datasheet.value.N / want - 1) < 0.05, `${c.name} JSON N ${c.fit.datasheet.value.N}`);
    assert.equal(c.fit.datasheet.units.N, '°/√h');
  });
  assert.deepEqual(problems, []);
});

test('the same motion as rate, angle or increment gives the same table; the unit scales it to datasheet units', async () => {
  const { page, problems } = await openPage(browser);
  const next = gaussian(5);
  // White rate noise σ = 0.05 °/s at 100 Hz: N = 0.05 · 0.1 (°/s)·√s = 0.005 · 60 °/√h = 0.3 °/√h.
  const rate = Array.from({ length: 60_000 }, () => 0.05 * next());
  const increments = rate.map((w) => w * TAU0);
  const angle = [0];
  for (const d of increments) angle.push(angle[angle.length - 1] + d);
  const files = { rate, increment: increments, angle };
  const tables = {};
  for (const [input, values] of Object.entries(files)) {
    const file = join(dir, `${input}.txt`);
    writeFileSync(file, `${values.map((v) => v.toPrecision(15)).join('\n')}\n`);
    assert.equal(await analyse(page, file, { tau0: TAU0, window: 6000, step: 3000, column: '0', input, unit: 'deg/s' }), 'done');
    tables[input] = await fitTable(page);
  }
  for (const input of ['increment', 'angle']) assert.deepEqual(tables[input].rows, tables.rate.rows, `${input} gives the rate's table`);
  const n = Number(tables.rate.rows.N[1]);
  assert.ok(Math.abs(n / 0.3 - 1) < 0.05, `N = ${n} °/√h for a rate in °/s`);
  assert.match(await page.textContent('[data-testid=fit-units]'), /rate in °\/s/);
  // The unit changes only what is shown: the same fit, 3600× smaller in °/h.
  await page.selectOption('[data-testid=opt-unit]', 'deg/h');
  await page.waitForFunction(() => /rate in °\/h/.test(document.querySelector('[data-testid=fit-units]').textContent));
  const perHour = Number((await fitTable(page)).rows.N[1]);
  assert.ok(Math.abs((n / perHour) / 3600 - 1) < 0.01, `${n} °/√h from °/s vs ${perHour} from °/h`);
  // A dimensionless rate (fractional frequency) keeps the fit's own units.
  await page.selectOption('[data-testid=opt-unit]', 'none');
  await page.waitForFunction(() => /dimensionless/.test(document.querySelector('[data-testid=fit-units]').textContent));
  const own = await fitTable(page);
  assert.equal(own.rows.N.at(-1), '√s');
  assert.ok(Math.abs(Number(own.rows.N[1]) / (0.05 * 0.1) - 1) < 0.05, `N = ${own.rows.N[1]} √s`);
  assert.deepEqual(problems, []);
});

test('the fit τ range: typed in, dragged across the plot, refused when empty', async () => {
  const { page, problems } = await openPage(browser);
  const next = gaussian(9);
  // White noise plus a slow random walk: −½ at short τ, rising at long τ.
  let walk = 0;
  const values = Array.from({ length: 200_000 }, () => {
    walk += 0.01 * next();
    return next() + walk;
  });
  const file = join(dir, 'walk.txt');
  writeFileSync(file, `${values.map((v) => v.toFixed(6)).join('\n')}\n`);
  assert.equal(await analyse(page, file, { tau0: TAU0, window: 20000, step: 10000, column: '0' }), 'done');
  const wholeText = (await fitTable(page)).foot.span[1];
  const whole = span(wholeText);

  await setField(page, 'opt-fit-lo', '0.05');
  await setField(page, 'opt-fit-hi', '5');
  const typed = await nextSpan(page, wholeText);
  let [lo, hi] = span(typed);
  assert.ok(lo >= 0.05 && hi <= 5 && hi > lo, `span ${lo}–${hi} inside 0.05–5 s (every τ: ${whole})`);

  // A drag across the middle of the plot sets both fields and refits.
  await page.click('[data-testid=fit-range-reset]');
  assert.equal(await page.inputValue('[data-testid=opt-fit-lo]'), '');
  assert.equal(await nextSpan(page, typed), wholeText);
  const box = await page.locator('[data-testid=plot-adev]').boundingBox();
  await page.mouse.move(box.x + 0.35 * box.width, box.y + 0.5 * box.height);
  await page.mouse.down();
  await page.mouse.move(box.x + 0.6 * box.width, box.y + 0.5 * box.height, { steps: 5 });
  await page.mouse.up();
  const [from, to] = [Number(await page.inputValue('[data-testid=opt-fit-lo]')), Number(await page.inputValue('[data-testid=opt-fit-hi]'))];
  assert.ok(from > 0 && to > from, `dragged range ${from}–${to} s`);
  const dragged = await nextSpan(page, wholeText);
  [lo, hi] = span(dragged);
  assert.ok(lo >= from * 0.999 && hi <= to * 1.001, `span ${lo}–${hi} inside the dragged ${from}–${to} s`);

  // An empty range is refused by name, the field marked; the page keeps working.
  await setField(page, 'opt-fit-lo', '10');
  await setField(page, 'opt-fit-hi', '1');
  await page.waitForFunction(() => /fit τ range/.test(document.querySelector('[data-testid=error]').textContent));
  assert.match(await page.textContent('[data-testid=error]'), /fit τ range: from 10 s to 1 s is empty/);
  assert.equal(await page.getAttribute('[data-testid=opt-fit-lo]', 'aria-invalid'), 'true');
  await page.click('[data-testid=fit-range-reset]');
  assert.equal(await page.getAttribute('[data-testid=opt-fit-lo]', 'aria-invalid'), null);
  assert.deepEqual(span(await nextSpan(page, dragged)), whole);
  assert.equal(await page.textContent('[data-testid=error]'), '');
  assert.deepEqual(problems, []);
});

test('the surface variance: the Hadamard surface ignores a rate ramp that swamps the Allan one', async () => {
  const { page, problems } = await openPage(browser);
  const next = gaussian(31);
  // White noise plus a strong ramp (a warming gyro): 60,000 samples at 100 Hz.
  const values = Array.from({ length: 60_000 }, (_, j) => next() + 2e-3 * j);
  const file = join(dir, 'ramp.txt');
  writeFileSync(file, `${values.map((v) => v.toFixed(6)).join('\n')}\n`);
  const options = { tau0: TAU0, window: 6000, step: 3000, column: '0' };
  const csvOf = async (estimator) => {
    await page.selectOption('[data-testid=opt-estimator]', estimator);
    assert.equal(await analyse(page, file, options), 'done');
    const d = await download(page, 'export-csv');
    return { name: d.name, rows: d.text.trim().split('\n').slice(1).map((l) => l.split(',').map(Number)) };
  };
  const allan = await csvOf('avar');
  const hadamard = await csvOf('hvar');
  assert.match(hadamard.name, /davar-hvar\.csv$/);
  // Terms per full window: W − 2m + 1 second differences, W − 3m + 1 third differences.
  const m = 512;
  const a = allan.rows.find((r) => r[0] === 0 && r[2] === m);
  const h = hadamard.rows.find((r) => r[0] === 0 && r[2] === m);
  assert.equal(a[7], 6000 - 2 * m + 1);
  assert.equal(h[7], 6000 - 3 * m + 1);
  // At τ = 5.12 s the ramp (R²τ²/2 in the AVAR, R = 0.2 /s: 0.52) dominates the Allan variance; the Hadamard
  // variance, blind to it, stays at the white noise's level (σ²/m, 0.002).
  assert.ok(a[4] > 50 * h[4], `AVAR ${a[4]} vs HVAR ${h[4]}`);
  // Where the window holds enough terms to say so (m = 64, about 90 independent ones): HVAR = σ²/m.
  const h64 = hadamard.rows.find((r) => r[0] === 0 && r[2] === 64);
  assert.ok(Math.abs(h64[4] / (1 / 64) - 1) < 0.3, `HVAR ${h64[4]} vs ${1 / 64}`);
  assert.equal(await page.getAttribute('[data-testid=export-ci]', 'disabled'), '');
  // The whole-record HDEV beside the ADEV: streamed like it, drawn and exported.
  await page.selectOption('[data-testid=opt-estimator]', 'avar');
  await page.check('[data-testid=opt-curve-hvar]');
  assert.equal(await analyse(page, file, options), 'done');
  const whole = (await download(page, 'export-overall')).text.trim().split('\n').slice(1).map((l) => l.split(','));
  const at = (estimator, mm) => Number(whole.find((r) => r[1] === estimator && Number(r[2]) === mm)[5]);
  assert.ok(at('oadev', 1024) > 10 * at('ohdev', 1024), `ADEV ${at('oadev', 1024)} vs HDEV ${at('ohdev', 1024)}`);
  const bounded = whole.filter((r) => r[1] === 'ohdev' && Number.isFinite(Number(r[6])));
  assert.ok(bounded.length > 5 && bounded.every((r) => Number(r[6]) < Number(r[5]) && Number(r[5]) < Number(r[7])), 'HDEV with its interval');
  assert.deepEqual(problems, []);
});
