// Main thread: the exports (CSV, JSON, PNG) of a run's results.

import { nextTask, ui } from './dom.js';
import { SETTINGS_VERSION, currentSettings, kindOfUnit, safeFitRange } from './options.js';
import { FIT_TERMS } from './plots.js';
import { preprocessOf } from './preprocess.js';
import { engine, fail, intervalsOf, noiseFit, run, shown, unitOf, windowsOf } from './session.js';
import { DAVAR_CSV_HEADER, davarCsvRow } from '../shared/csv.js';

const EVENTS_HEADER = 'channel,kind,start_s,end_s,strength';

export function exportEvents() {
  if (!run) return;
  const lines = [EVENTS_HEADER];
  for (const c of run.channels) for (const e of c.events) lines.push(`${c.name},${e.kind},${e.start},${e.end},${e.strength}`);
  download(`${run.file.name.replace(/\.[^.]*$/, '')}-events.csv`, lines.join('\n') + '\n');
}

// Rows of a CSV built per task: a long record's export (millions of rows) never freezes the page.
const CSV_ROWS_PER_TASK = 20_000;

/** A CSV Blob: the header, then `row(i, j)` for each of `count` windows × `perWindow` rows. */
async function csvBlob(header, count, perWindow, row) {
  const parts = [`${header}\n`];
  let lines = [];
  for (let i = 0; i < count; i++) {
    for (let j = 0; j < perWindow; j++) lines.push(row(i, j));
    if (lines.length >= CSV_ROWS_PER_TASK) {
      parts.push(`${lines.join('\n')}\n`);
      lines = [];
      await nextTask();
    }
  }
  if (lines.length) parts.push(`${lines.join('\n')}\n`);
  return new Blob(parts, { type: 'text/csv' });
}

function davarCsv(current, channel) {
  const w = windowsOf(channel);
  const { m, tau } = current;
  return csvBlob(DAVAR_CSV_HEADER, w.k.length, m.length, (i, j) => davarCsvRow(w, i, j, m, tau, current.options));
}

export function download(name, data, type = 'text/csv') {
  const url = URL.createObjectURL(data instanceof Blob ? data : new Blob([data], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

/** An export's file name; the shown channel's name is part of it unless the export holds every channel. */
export function exportName(kind, extension = 'csv', everyChannel = false) {
  const base = run.file.name.replace(/\.[^.]*$/, '');
  return run.channels.length > 1 && !everyChannel ? `${base}-${shown(run).name}-${kind}.${extension}` : `${base}-${kind}.${extension}`;
}

export function exportSettings() {
  const settings = { davarSettings: SETTINGS_VERSION, ...currentSettings() };
  download('davar-settings.json', `${JSON.stringify(settings, null, 2)}\n`, 'application/json');
}

/** A result as plain JSON data: typed arrays become arrays. */
function plain(value) {
  if (ArrayBuffer.isView(value)) return Array.from(/** @type {ArrayLike<number>} */ (/** @type {unknown} */ (value)));
  if (Array.isArray(value)) return value.map(plain);
  if (value && typeof value === 'object') return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  return value;
}

/** A channel's whole-record fit for exports: the fit in the engine's units and in the chosen datasheet units. */
async function exportedFit(c) {
  const f = await noiseFit(run, c, safeFitRange());
  if (!f) return null;
  const sheet = (values) => Object.fromEntries(FIT_TERMS.map(([t], j) => [t, values[j]]));
  const d = f.datasheet;
  return {
    fit: plain(f.fit), failed: f.failed || undefined, readings: plain(f.readings), rateUnit: d.rateUnit,
    datasheet: f.fit && { units: sheet(d.units), value: sheet(d.fit), err: sheet(d.err) },
  };
}

/** Every result of the run as JSON: per channel the DAVAR windows, their fits, the whole-record curve and fit, events. */
export async function exportJson() {
  if (!run) return;
  const channels = [];
  for (const c of run.channels) {
    const { adev, ...w } = windowsOf(c);
    const unit = unitOf(run, c);
    channels.push({ name: c.name, unit, kind: kindOfUnit(unit), windows: plain(w), overall: plain(c.overall), extras: plain(c.extras), fit: await exportedFit(c), events: c.events });
  }
  const array = (a) => (a ? Array.from(a) : null);
  const result = { file: run.file.name, estimator: run.options.estimator, settings: currentSettings(), preprocess: preprocessOf(run), tau0: run.tau0, m: array(run.m), tau: array(run.tau), terms: ['Q', 'N', 'B', 'K', 'R'], channels, report: run.report };
  // NaN has no JSON form: written as null.
  download(exportName('results', 'json', true), JSON.stringify(result, (k, v) => (typeof v === 'number' && !Number.isFinite(v) ? null : v)), 'application/json');
}

export function exportPng(canvas) {
  canvas.toBlob((blob) => download(exportName(canvas.id.replace(/^plot-/, ''), 'png'), blob));
}

/** Rows of every channel's windows: `row(channel, w, i, j)` for window i and row j of `perWindow`. */
function everyChannel(perWindow, row) {
  const channels = run.channels.filter((c) => c.count > 0).map((c) => ({ c, w: windowsOf(c) }));
  const starts = [];
  let total = 0;
  for (const x of channels) {
    starts.push(total);
    total += x.w.k.length;
  }
  // Window i of the whole export → its channel and its index there.
  return [total, (i, j) => {
    let k = starts.length - 1;
    while (starts[k] > i) k--;
    return row(channels[k].c, channels[k].w, i - starts[k], j);
  }];
}

/** Per window and τ of every channel: the ADEV with its 68.3 % interval and EDF. */
export async function exportCi() {
  if (!run || run.channels.every((c) => c.count === 0)) return;
  const { m, tau } = run;
  const intervals = new Map();
  for (const c of run.channels.filter((ch) => ch.count > 0)) intervals.set(c, await intervalsOf(run, c));
  if ([...intervals.values()].some((ci) => !ci)) return fail('The confidence surfaces need the finished run: run the analysis again.');
  const [count, row] = everyChannel(m.length, (c, w, i, j) => {
    const cell = i * m.length + j;
    const ci = intervals.get(c);
    return `${c.name},${w.k[i]},${w.tCentre[i]},${m[j]},${tau[j]},${w.adev[cell]},${ci.adevLo[cell]},${ci.adevHi[cell]},${ci.edf[cell]}`;
  });
  download(exportName('davar-confidence', 'csv', true), await csvBlob('channel,window,t_centre_s,m,tau_s,adev,adev_lo,adev_hi,edf', count, m.length, row));
}

/** Coefficients per window of every channel in the fit's own units for a rate in u: Q u·s, N u·√s, B u, K u/√s, R u/s. */
export async function exportCoefficients() {
  if (!run || run.channels.every((c) => c.count === 0)) return;
  const terms = ['Q', 'N', 'B', 'K', 'R'];
  const [count, row] = everyChannel(1, (c, w, i) => {
    const values = Array.from(w.coefficients.subarray(5 * i, 5 * i + 5));
    const err = Array.from(w.errors.subarray(5 * i, 5 * i + 5));
    return `${c.name},${w.k[i]},${w.tCentre[i]},${values.join(',')},${err.join(',')}`;
  });
  download(exportName('coefficients', 'csv', true), await csvBlob(`channel,window,t_centre_s,${terms.join(',')},${terms.map((t) => `${t}_err`).join(',')}`, count, 1, row));
}

/** Every channel's whole-record curve with its interval, EDF and noise type, and its fit's model at each τ. */
export async function exportOverall() {
  if (!run) return;
  const lines = ['channel,estimator,m,tau_s,var,dev,dev_lo,dev_hi,edf,alpha,fit_adev,in_fit_span'];
  const range = safeFitRange();
  for (const c of run.channels) {
    const o = c.overall;
    if (!o) continue;
    const f = await noiseFit(run, c, range);
    const fit = f && f.fit;
    o.tau.forEach((tau, i) => {
      const model = fit ? Math.sqrt(fit.fitted[i]) : NaN;
      const inSpan = fit && tau >= fit.tauLo && tau <= fit.tauHi ? 1 : 0;
      lines.push(`${c.name},oadev,${o.m[i]},${tau},${o.avar[i]},${o.adev[i]},${o.adevLo[i]},${o.adevHi[i]},${o.edf[i]},${o.alpha ? o.alpha[i] : ''},${model},${inSpan}`);
    });
    for (const [estimator, x] of Object.entries(c.extras || {})) {
      const name = { hvar: 'ohdev', mvar: 'mdev' }[estimator];
      x.tau.forEach((tau, i) => lines.push(`${c.name},${name},${x.m[i]},${tau},${x.avar[i]},${x.adev[i]},${x.adevLo[i]},${x.adevHi[i]},${x.edf[i]},${x.alpha[i]},NaN,0`));
    }
  }
  download(exportName('whole-record', 'csv', true), `${lines.join('\n')}\n`);
}

export async function exportCsv() {
  const channel = run && shown(run);
  if (!channel || channel.count === 0) return;
  const name = exportName(run.options.estimator === 'avar' ? 'davar' : `davar-${run.options.estimator}`);
  download(name, await davarCsv(run, channel));
}

/**
 * The filter noise parameters of the run's gyro and accelerometer channels (`noiseParameters`, from their
 * whole-record fits over the fit's τ range); throws, saying why, where there are none.
 */
export async function noiseParametersOf(current, range) {
  const axes = { gyro: [], accel: [] };
  const units = { gyro: new Set(), accel: new Set() };
  for (const c of current.channels) {
    const unit = unitOf(current, c);
    // A dimensionless rate (a clock's fractional frequency) has no filter parameters.
    if (unit === 'none') continue;
    const f = await noiseFit(current, c, range);
    if (!f || !f.fit) continue;
    const kind = kindOfUnit(unit);
    axes[kind].push(f.fit);
    units[kind].add(unit);
  }
  for (const kind of ['gyro', 'accel']) {
    if (units[kind].size > 1) throw new Error(`option units: the ${kind} channels have different units (${[...units[kind]].join(', ')}); give them one`);
  }
  if (axes.gyro.length + axes.accel.length === 0) throw new Error('option units: no gyro or accelerometer channel has a whole-record fit to take noise parameters from');
  return engine.tools.call('noiseParameters', {
    gyro: axes.gyro, accel: axes.accel, gyroUnit: [...units.gyro][0], accelUnit: [...units.accel][0],
    rateHz: 1 / current.tau0, inflate: Number(ui.inflate.value), ...(current.options.topic ? { topic: current.options.topic } : {}),
  });
}

/** Kalibr's imu.yaml of the run, with the VINS keys after it as comments. */
export async function exportNoise() {
  if (!run) return;
  try {
    const p = await noiseParametersOf(run, safeFitRange());
    const vins = p.vins.split('\n').map((line) => (line ? `# ${line}` : line)).join('\n');
    download(exportName('imu', 'yaml', true), `${p.kalibr}\n# VINS-Mono / VINS-Fusion keys (the same continuous-time values):\n${vins}`, 'text/yaml');
  } catch (e) {
    fail(e.message);
  }
}
