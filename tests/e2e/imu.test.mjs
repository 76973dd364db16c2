// End-to-end: the whole instrument on the page from disk — six axes with their units guessed from the header, a
// temperature column beside the DAVAR, gyros and accelerometers on ADEV plots of their own, Kalibr's imu.yaml;
// and a real ROS bag's IMU topic (../shared/realdata, skipped where it is absent).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { pathToFileURL } from 'node:url';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, download, inkedFraction, root } from './browser.mjs';
import { gaussian } from './reference.mjs';

const dir = mkdtempSync(join(tmpdir(), 'davar-imu-'));
let browser;
before(async () => { browser = await launch(); });
after(async () => { await browser.close(); });

const finished = (page) => page.waitForFunction(
  () => ['done', 'error', 'cancelled'].includes(document.querySelector('[data-testid=status]').dataset.state),
  null, { timeout: 120_000 },
).then(() => page.getAttribute('[data-testid=status]', 'data-state'));

test('six axes in °/s and g with a temperature: units guessed, two ADEV plots, the temperature view, imu.yaml', async () => {
  const { page, problems } = await openPage(browser);
  // 100 Hz for 200 s: gyros of N = 0.01 (°/s)·√s, accelerometers of N = 1e-4 g·√s, warming 20 → 60 °C.
  const next = gaussian(11);
  const names = ['gyro_x_dps', 'gyro_y_dps', 'gyro_z_dps', 'accel_x_g', 'accel_y_g', 'accel_z_g', 'temp_c'];
  const lines = [`time_s,${names.join(',')}`];
  for (let j = 0; j < 20_000; j++) {
    const gyros = [0, 1, 2].map(() => (0.1 * next()).toFixed(6));
    const accels = [0, 1, 2].map(() => (0.001 * next()).toFixed(7));
    lines.push([(j * 0.01).toFixed(2), ...gyros, ...accels, (20 + 40 * j / 20_000).toFixed(3)].join(','));
  }
  const file = join(dir, 'imu.csv');
  writeFileSync(file, `${lines.join('\n')}\n`);
  await page.fill('[data-testid=opt-column]', names.join(','));
  await page.setInputFiles('[data-testid=file-input]', file);
  await page.waitForFunction(() => document.querySelector('[data-testid=opt-units]').value !== '');
  assert.equal(await page.inputValue('[data-testid=opt-units]'), 'deg/s,deg/s,deg/s,g,g,g,degC');
  await page.fill('[data-testid=opt-time-column]', 'time_s');
  await page.fill('[data-testid=opt-window]', '2000');
  await page.fill('[data-testid=opt-step]', '500');
  await page.click('[data-testid=run]');
  assert.equal(await finished(page), 'done', await page.textContent('[data-testid=error]'));
  // The temperature is carried, not analysed: six channels.
  assert.equal(await page.locator('[data-testid=opt-channel] option').count(), 6);
  assert.ok(await page.isVisible('[data-testid=plot-adev-accel]'));
  assert.ok(await inkedFraction(page, 'plot-adev-accel') > 0.02);
  await page.waitForFunction(() => document.querySelector('[data-testid=temperature-effect]').textContent.includes('per window'));
  assert.ok(await inkedFraction(page, 'plot-temperature') > 0.01);
  // The shown channel's PSD, with its guides.
  assert.ok(await inkedFraction(page, 'plot-psd') > 0.02);
  assert.match(await page.textContent('[data-testid=temperature-effect]'), /slope .* °\/√h\/°C; Spearman ρ = .*independent of \d+ windows/);
  // An accelerometer on display: the fit table in IEEE-1293 terms and units.
  await page.selectOption('[data-testid=opt-channel]', '3');
  await page.waitForFunction(() => document.querySelector('[data-testid=fit-table]').textContent.includes('velocity random walk'));
  assert.match(await page.textContent('[data-testid=fit-table]'), /m\/s\/√h/);
  const yaml = await download(page, 'export-noise');
  assert.equal(yaml.name, 'imu-imu.yaml');
  const value = (key) => Number(yaml.text.match(new RegExp(`^${key}: (\\S+)`, 'm'))[1]);
  // Gyro N = 0.1 °/s · √0.01 s = 0.01 (°/s)·√s = 1.745e-4 rad/s/√Hz; accel N = 1e-4 g·√s = 9.81e-4 m/s²/√Hz.
  assert.ok(Math.abs(value('gyroscope_noise_density') / 1.745e-4 - 1) < 0.15, yaml.text);
  assert.ok(Math.abs(value('accelerometer_noise_density') / 9.807e-4 - 1) < 0.15, yaml.text);
  assert.ok(value('gyroscope_random_walk') > 0 && /update_rate: 100\.0/.test(yaml.text), yaml.text);
  assert.match(yaml.text, /# acc_n: /);

  // The report: the recording's identity, the version, the settings, the numbers the exports hold, the plots inline.
  const report = await download(page, 'export-report');
  assert.equal(report.name, 'imu-report.html');
  const sha = createHash('sha256').update(readFileSync(file)).digest('hex');
  assert.ok(report.text.includes(sha), 'the SHA-256 of the recording');
  assert.match(report.text, /davar \d+\.\d+\.\d+/);
  assert.match(report.text, /<td>window<\/td><td>2000<\/td>/);
  assert.ok(report.text.includes('gyroscope_noise_density: '), 'the noise parameters');
  const overall = (await download(page, 'export-overall')).text.trim().split('\n').slice(1).map((l) => l.split(','));
  const first = overall.find((r) => r[0] === 'gyro_x_dps' && r[1] === 'oadev');
  assert.ok(report.text.includes(`<td>${Number(first[5]).toPrecision(6)}</td>`), `ADEV at τ = ${first[3]} s as exported`);
  assert.ok((report.text.match(/<img /g) || []).length >= 4, 'the plots inline');
  assert.doesNotMatch(report.text, /<script|src="(?!data:)|href=/, 'no script, no reference outside the document');
  // Opened from disk it makes no request but for itself.
  const reportPath = join(dir, 'report.html');
  writeFileSync(reportPath, report.text);
  const viewer = await page.context().newPage();
  const requests = [];
  viewer.on('request', (r) => requests.push(r.url()));
  await viewer.goto(pathToFileURL(reportPath).href);
  assert.ok(await viewer.locator('img').first().evaluate((img) => img.complete && img.naturalWidth > 0));
  assert.deepEqual(requests.filter((u) => !u.startsWith('data:')), [pathToFileURL(reportPath).href]);
  await viewer.close();
  assert.deepEqual(problems, []);
  await page.close();
});

const bag = join(root, '..', 'shared', 'realdata', 'ros1_robot_localization', 'test1.bag');

test('a real ROS bag: its IMU topic listed from the index, six channels in SI units, imu.yaml with its rostopic', { skip: !existsSync(bag) && 'realdata is absent' }, async () => {
  const { page, problems } = await openPage(browser);
  await page.setInputFiles('[data-testid=file-input]', bag);
  await page.waitForFunction(() => document.querySelector('[data-testid=opt-topic]').options.length > 0);
  assert.equal(await page.inputValue('[data-testid=opt-topic]'), '/imu/data');
  assert.equal(await page.inputValue('[data-testid=opt-column]'), 'gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z');
  await page.fill('[data-testid=opt-window]', '1200');
  await page.fill('[data-testid=opt-step]', '300');
  await page.click('[data-testid=run]');
  assert.equal(await finished(page), 'done', await page.textContent('[data-testid=error]'));
  assert.match(await page.textContent('[data-testid=status]'), /τ0 = 0\.0333/);
  const yaml = await download(page, 'export-noise');
  assert.match(yaml.text, /^rostopic: \/imu\/data/m);
  assert.match(yaml.text, /^update_rate: 30\.0/m);
  assert.deepEqual(problems, []);
  await page.close();
});
