// Main thread: drawing the results (the engine's plotters code on canvas) and the fit table.

import { ChannelResults, DEVIATION, adevCurves, heatmapInput, thinned } from '../client/run-results.js';
import { $, clearFitRangeError, markField, nextTask, precise, ui } from './dom.js';
import { drawTimeError, estimatorCurve } from './estimators.js';
import { fitRange, kindOfUnit } from './options.js';
import { engine, factorsOf, fail, intervalsOf, labelsOf, noiseFit, run, shown, unitOf, windowsOf } from './session.js';
import { TERM_NAMES } from '../shared/report.js';

function showEvents(channel) {
  const describe = (e) => {
    const span = `${e.start.toFixed(2)}–${e.end.toFixed(2)} s`;
    if (e.kind === 'lost data') return `lost data ${span} (${e.strength.toLocaleString()} samples)`;
    if (e.kind === 'drift') return `drift ${span}: long-τ variance ${e.strength.toPrecision(3)}× the typical`;
    const how = e.strength > 1 ? `${e.strength.toPrecision(3)}× the typical variance` : `${(1 / e.strength).toPrecision(3)}× quieter`;
    return `variance ${span}: ${how}`;
  };
  ui.events.replaceChildren(...channel.events.map((e) => Object.assign(document.createElement('li'), { textContent: describe(e) })));
  // Episodes come with the run's end: before it there are none yet, after it none were found.
  ui.events.classList.toggle('final', Boolean(run && run.results.done));
}

// Redraws while results stream in: at least 4 a second while the file streams, to watch them grow. A redraw's
// main-thread time grows with the windows drawn (their arrays cross into the drawing code), so once it passes
// REDRAW_SHARE of REDRAW_EVERY_MS the redraws space out, up to REDRAW_AT_MOST_MS: the cores stay with the workers.
// Only the time the main thread spends drawing counts, not the waits between its tasks.
const REDRAW_EVERY_MS = 150;
const REDRAW_AT_MOST_MS = 220;
const REDRAW_SHARE = 0.35;
const SURFACE_3D_EVERY_MS = 1000;
// Temperature bins of the surface by temperature.
const TEMPERATURE_BINS = 24;

export function scheduleDraw(current) {
  if (current.drawPending) return;
  current.drawPending = true;
  const spacing = Math.min(REDRAW_AT_MOST_MS, Math.max(REDRAW_EVERY_MS, (current.lastDrawBusyMs || 0) / REDRAW_SHARE));
  const wait = Math.max(0, current.lastDraw + spacing - performance.now());
  setTimeout(() => {
    current.lastDraw = performance.now();
    const drawn = run === current ? drawAll(current) : Promise.resolve(0);
    drawn.then((busyMs) => {
      current.lastDrawBusyMs = busyMs;
      current.drawPending = false;
    });
  }, wait);
}

// The five terms and their names (shared/report.js): a gyro's as IEEE Std 952, an accelerometer's as IEEE Std 1293.
export const FIT_TERMS = Object.entries(TERM_NAMES.gyro);
const termName = (term, name, kind) => (kind === 'accel' ? TERM_NAMES.accel[term] : name);

/**
 * The fit table: per channel side by side the fitted value, its ±1σ and the Annex C reading off the curve; a term
 * not more than 2σ above zero is marked absent. Below, each fit's τ span and how closely it follows the curve.
 */
function showFit(channels, fits, units) {
  const table = ui.fitTable;
  const accel = units.kind === 'accel';
  ui.fitUnits.textContent = `(${accel ? 'acceleration' : 'rate'} in ${units.rateUnit}, τ in s; ±1σ; “read” = ${accel ? 'IEEE-1293' : 'IEEE-952'} Annex C reading off the curve)`;
  const cell = (tag, text, attrs = {}) => Object.assign(document.createElement(tag), { textContent: text }, attrs);
  const shownChannels = channels.map((c, i) => ({ c, f: fits[i] })).filter((x) => x.f);
  if (shownChannels.length === 0) {
    table.tHead.replaceChildren();
    table.tBodies[0].replaceChildren();
    table.tFoot.replaceChildren();
    return;
  }
  const many = shownChannels.length > 1;
  const head = [];
  if (many) {
    const names = document.createElement('tr');
    names.append(cell('th', 'term', { rowSpan: 2 }), ...shownChannels.map((x) => cell('th', x.c.name, { colSpan: 3 })), cell('th', 'unit', { rowSpan: 2 }));
    const columns = document.createElement('tr');
    for (let k = 0; k < shownChannels.length; k++) columns.append(cell('th', 'fit'), cell('th', '±1σ'), cell('th', 'read'));
    head.push(names, columns);
  } else {
    const row = document.createElement('tr');
    row.append(...['term', 'value', '±1σ', 'read', 'unit'].map((t) => cell('th', t)));
    head.push(row);
  }
  table.tHead.replaceChildren(...head);
  const per = shownChannels.map(({ f }) => ({
    fit: f.fit,
    value: f.fit ? f.datasheet.fit : null,
    error: f.fit ? f.datasheet.err : null,
    read: f.datasheet.read,
    reasons: FIT_TERMS.map(([t]) => f.readings[t].reason),
  }));
  table.tBodies[0].replaceChildren(...FIT_TERMS.map(([term, name], j) => {
    const row = document.createElement('tr');
    row.dataset.term = term;
    row.append(cell('td', `${term} (${termName(term, name, units.kind)})`));
    for (const p of per) {
      const present = p.fit && p.value[j] > 2 * p.error[j];
      // A term the record does not determine gets no number: its ±1σ says how much room the record leaves it.
      const absent = { className: present ? '' : 'absent', title: present ? '' : `not identifiable: not more than 2σ above zero in this record${p.fit ? ` (fitted ${precise(p.value[j])})` : ''}` };
      row.append(cell('td', present ? precise(p.value[j]) : p.fit ? 'not identifiable' : '—', absent), cell('td', p.fit ? precise(p.error[j]) : '—', absent),
        cell('td', precise(p.read[j]), p.reasons[j] ? { title: p.reasons[j] } : {}));
    }
    row.append(cell('td', units.units[j]));
    return row;
  }));
  const footer = (label, key, text) => {
    const row = document.createElement('tr');
    row.dataset.row = key;
    row.append(cell('td', label), ...per.map((p) => cell('td', text(p), { colSpan: 3 })), cell('td', ''));
    return row;
  };
  const span = (p) => (p.fit && Number.isFinite(p.fit.tauLo) ? `${p.fit.tauLo.toPrecision(3)}–${p.fit.tauHi.toPrecision(3)} s (${Math.log10(p.fit.tauHi / p.fit.tauLo).toFixed(1)} decades)` : 'describes no τ span');
  table.tFoot.replaceChildren(
    footer('fit span', 'span', span),
    footer('worst |fit/measured − 1| in it', 'worst', (p) => (p.fit && Number.isFinite(p.fit.worstDeviation) ? `${(100 * p.fit.worstDeviation).toFixed(1)} %` : '—')),
    footer('reduced χ²', 'chi2', (p) => (p.fit ? precise(p.fit.reducedChi2) : '—')),
  );
}

// Where IEEE-952 Annex C reads each term on its line, and the line's slope.
const ANNEX_C_TAU = { Q: '√3', N: '1', K: '3', R: '√2' };
const ANNEX_C_LINE = { Q: '−1', N: '−½', K: '+½', R: '+1' };

/** The Annex C readings in words: where each term was read, or why it could not be. */
function showReadings(channels, fits, { units, kind }) {
  const lines = channels.map((c, i) => {
    const f = fits[i];
    if (!f) return null;
    const r = f.readings;
    const values = f.datasheet.read;
    const parts = FIT_TERMS.map(([t, generic], j) => {
      const name = termName(t, generic, kind);
      if (r[t].reason) return `${name} ${r[t].reason}`;
      const at = (tau) => `τ = ${Number(tau.toPrecision(3))} s`;
      if (t === 'B') return `${name} (flat bottom / 0.664) at ${at(r.B.tau)} ${values[j].toPrecision(3)} ${units[j]}`;
      return `${name} at τ = ${ANNEX_C_TAU[t]} s ${values[j].toPrecision(3)} ${units[j]} (on the ${ANNEX_C_LINE[t]} line through the curve at ${at(r[t].tau)}, slope ${r[t].slope.toFixed(2)})`;
    });
    if (f.failed) parts.push(`no fit: ${f.failed}`);
    return `${channels.length > 1 ? `${c.name}: ` : ''}Read off the curve: ${parts.join('; ')}.`;
  });
  ui.readings.textContent = lines.filter(Boolean).join('\n');
}

/** The spans of a channel's episodes, shaded by the drawing functions, clipped to the time zoom. */
function episodeSpans(current, c) {
  const [from, to] = current.view || [-Infinity, Infinity];
  const shown = c.events.filter((e) => e.end >= from && e.start <= to);
  return [Float64Array.from(shown, (e) => Math.max(e.start, from)), Float64Array.from(shown, (e) => Math.min(e.end, to))];
}

/** The windows whose centre lies in the time zoom (all of them without one); per-window rows sliced alike. */
function inView(current, w) {
  const taus = current.m ? current.m.length : 0;
  if (!current.view) return { ...w, start: 0, end: w.k.length, taus };
  const first = w.tCentre.findIndex((t) => t >= current.view[0]);
  const start = first < 0 ? w.tCentre.length : first;
  let end = start;
  while (end < w.tCentre.length && w.tCentre[end] <= current.view[1]) end++;
  const rows = (a, width) => a.subarray(start * width, end * width);
  return {
    k: rows(w.k, 1), tCentre: rows(w.tCentre, 1), avar: rows(w.avar, taus), adev: rows(w.adev, taus), termsValid: rows(w.termsValid, taus),
    coefficients: rows(w.coefficients, 5), errors: rows(w.errors, 5), temperature: rows(w.temperature, 1), adevMin: rows(w.adevMin, 1), adevMax: rows(w.adevMax, 1), start, end, taus,
  };
}

// The surface as last drawn, for the hover readout: its frame on the canvas and the values under it.
export let surfaceShown = null;
// The ADEV plot's frame as last drawn, for dragging the fit's τ range.
export let adevShown = null;

// Plots draw in CSS pixels on a backing store of devicePixelRatio device pixels each, so they stay sharp on
// high-DPI screens; the canvases' width and height attributes give their CSS size.
const PLOTS = ['plot-adev', 'plot-adev-accel', 'plot-psd', 'plot-surface', 'plot-surface-3d', 'plot-coeffs', 'plot-temperature'].map((id) => $(id));

export function sizeForDevice() {
  const ratio = window.devicePixelRatio || 1;
  for (const canvas of PLOTS) {
    canvas.dataset.cssWidth ||= String(canvas.width);
    canvas.dataset.cssHeight ||= String(canvas.height);
    const [w, h] = [Number(canvas.dataset.cssWidth), Number(canvas.dataset.cssHeight)];
    canvas.style.width = `${w}px`;
    canvas.width = Math.round(w * ratio);
    canvas.height = Math.round(h * ratio);
  }
}

// The 3-D view's orientation (radians), turned by dragging or the arrow keys.
export const view3d = { yaw: 0.6, pitch: 0.35 };

export function drawSurface3d(tCentre, tau, values, quantity) {
  view3d.drawn = { tCentre, tau, values, quantity };
  wasm_bindgen.drawSurface3d(ui.surface3d, tCentre, tau, values, quantity, view3d.yaw, view3d.pitch);
}

/**
 * Draws the ADEV (with the fit table), the surface and the coefficients, each in its own task so that none holds
 * the page for long; resolves when all three are drawn, with the milliseconds the main thread spent on them. A newer
 * run's drawing supersedes it.
 */
/**
 * Draws every plot of `current`, each in tasks short enough to keep the page answering; resolves to the main
 * thread's time it took (ms), also recorded as the performance measure "davar draw" (seen in the browser's
 * performance tools, and counted by the tests).
 */
export async function drawAll(current) {
  const started = performance.now();
  const busy = await drawFrame(current);
  performance.measure('davar draw', { start: started, end: performance.now(), detail: { busy } });
  return busy;
}

async function drawFrame(current) {
  const superseded = () => run && run !== current;
  let busy = 0;
  let since = performance.now();
  /** Awaits `promise` (a task boundary or a worker's answer) with the main thread's time so far counted. */
  const awaitFree = async (promise) => {
    busy += performance.now() - since;
    const value = await promise;
    since = performance.now();
    return value;
  };
  try {
    await awaitFree(nextTask());
    if (superseded()) return busy;
    const c = shown(current) || new ChannelResults('');
    const none = new Float64Array(0);
    let range = null;
    try {
      range = fitRange();
      clearFitRangeError();
    } catch (e) {
      ui.error.textContent = e.message;
      markField(e.message);
    }
    // Gyros and accelerometers each on a plot of their own (their units differ), every channel's curve and fit;
    // the table shows the channels of the kind on display side by side. Each channel's fit in a task of its own:
    // while the workers keep both cores busy, no main-thread task should approach 50 ms.
    const fits = await awaitFree(Promise.all(current.channels.map((ch) => noiseFit(current, ch, range))));
    if (superseded()) return busy;
    const kinds = current.channels.map((ch) => kindOfUnit(unitOf(current, ch)));
    const shownKind = current.channels.includes(c) ? kinds[current.channels.indexOf(c)] : 'gyro';
    const ofKind = (kind) => current.channels.map((ch, i) => ({ ch, f: fits[i] })).filter((_, i) => kinds[i] === kind);
    const table = ofKind(shownKind);
    const labels = await awaitFree(labelsOf(current.channels.includes(c) ? unitOf(current, c) : ui.unit.value));
    showFit(table.map((x) => x.ch), table.map((x) => x.f), labels);
    showReadings(table.map((x) => x.ch), table.map((x) => x.f), labels);
    // The first plot holds the gyros (every channel when there are none), the second the accelerometers.
    const mixed = kinds.includes('gyro') && kinds.includes('accel');
    const plots = mixed ? [[ui.adev, 'gyro'], [ui.adevAccel, 'accel']] : [[ui.adev, kinds[0] || 'gyro']];
    ui.adevAccelBox.hidden = !mixed;
    for (const [canvas, kind] of plots) {
      const group = mixed ? ofKind(kind) : current.channels.map((ch, i) => ({ ch, f: fits[i] }));
      const first = group.length ? unitOf(current, group[0].ch) : ui.unit.value;
      const { rateUnit } = await awaitFree(labelsOf(first));
      if (superseded()) return busy;
      const curves = adevCurves(group.map((x) => x.ch), group.map((x) => x.f));
      // The shown channel's ADEV as its PSD implies it (SP 1065 eq. 65), over the τ the PSD's segments resolve.
      const implied = group.some((x) => x.ch === c) ? await awaitFree(psdDeviation(c)) : null;
      if (superseded()) return busy;
      if (implied) curves.push({ name: `${c.name} from its PSD`, tau: implied.tau, adev: implied.adev, adevLo: implied.adev, adevHi: implied.adev, fit: null });
      // Another estimator of the shown channel's whole record, once the run is done.
      const also = group.some((x) => x.ch === c) ? await awaitFree(estimatorCurve(current, c)) : null;
      if (superseded()) return busy;
      if (also) curves.push(also);
      const yLabel = `σ(τ)${rateUnit === 'dimensionless' ? '' : ` (${rateUnit})`}`;
      // Redrawn only when something on it changed: the curves arrive less often than the windows.
      const drawnFrom = [...group.flatMap(({ ch }) => [ch.overall, ...Object.values(ch.extras || {}), ch.fit && ch.fit.value]), implied, also && also.adev, yLabel, String(range), canvas.width];
      const key = `adevFrom ${canvas.id}`;
      if (!current[key] || drawnFrom.length !== current[key].length || drawnFrom.some((v, i) => v !== current[key][i])) {
        const frame = wasm_bindgen.drawAdev(canvas, curves, yLabel, range ? Float64Array.from(range, (v) => Math.min(Math.max(v, 1e-300), 1e300)) : none);
        if (canvas === ui.adev) adevShown = frame;
        current[key] = drawnFrom;
      }
      await awaitFree(nextTask());
      if (superseded()) return busy;
    }
    await awaitFree(nextTask());
    if (superseded()) return busy;
    showEvents(c);
    const all = windowsOf(c);
    await awaitFree(nextTask());
    if (superseded()) return busy;
    const w = inView(current, all);
    // The ADEV surface, or one of its confidence surfaces.
    let surface = w.adev;
    const estimator = (current.options && current.options.estimator) || 'avar';
    let quantity = DEVIATION[estimator];
    // The confidence surfaces use the Allan variance's EDF.
    if (['lo', 'hi'].includes(ui.surface.value) && estimator === 'avar' && current.m && w.avar.length > 0) {
      const ci = await awaitFree(intervalsOf(current, c));
      if (superseded()) return busy;
      const bound = ci && (ui.surface.value === 'lo' ? ci.adevLo : ci.adevHi);
      if (bound && bound.length >= w.end * w.taus) {
        surface = bound.subarray(w.start * w.taus, w.end * w.taus);
        quantity = `ADEV, ${ui.surface.value === 'lo' ? 'lower' : 'upper'} 68.3 % bound`;
      }
    }
    if (ui.surface.value === 'temperature' && w.temperature.some(Number.isFinite)) {
      // τ × temperature: the windows in view binned by their mean temperature.
      const bins = await awaitFree(engine.tools.call('temperatureBins', w.temperature, w.avar, w.taus, TEMPERATURE_BINS));
      if (superseded()) return busy;
      wasm_bindgen.drawHeatmap(ui.plotSurface, bins.centres, current.tau || none, bins.adev, none, none, 'ADEV by temperature', none, 'window mean temperature (°C)');
      surfaceShown = null;
    } else {
      const extremes = surface === w.adev ? [w.adevMin, w.adevMax] : null;
      const heat = heatmapInput({ tCentre: w.tCentre, k: w.k, values: surface, width: w.taus }, ui.plotSurface.width, extremes);
      const frame = wasm_bindgen.drawHeatmap(ui.plotSurface, heat.tCentre, current.tau || none, heat.values, ...episodeSpans(current, c), quantity, heat.scale);
      // What the hover readout reads from: every window in view (the drawing shows one a pixel column).
      surfaceShown = frame && { frame, tCentre: w.tCentre, k: w.k, tau: current.tau, values: surface, quantity };
    }
    await awaitFree(nextTask());
    if (superseded()) return busy;
    const limits = wasm_bindgen.plotLimits();
    // While the file streams, the 3-D view (a few thousand polygons) follows once a second; the heatmap shows every
    // window as it comes.
    if (!current.worker || !(performance.now() - current.drawn3d < SURFACE_3D_EVERY_MS)) {
      const [shownT, shownValues] = thinned(w.tCentre.length, limits.surface3d, [[w.tCentre, 1], [surface, w.taus]]);
      drawSurface3d(shownT, current.tau || none, shownValues, quantity);
      current.drawn3d = performance.now();
      await awaitFree(nextTask());
      if (superseded()) return busy;
    }
    const latest = inView(current, windowsOf(c));
    const traces = thinned(latest.tCentre.length, limits.coefficients, [[latest.tCentre, 1], [latest.coefficients, 5], [latest.errors, 5]]);
    const unit = current.channels.includes(c) ? unitOf(current, c) : ui.unit.value;
    wasm_bindgen.drawCoefficients(ui.coeffs, ...traces, ...episodeSpans(current, c), unit);
    await awaitFree(nextTask());
    if (superseded()) return busy;
    await awaitFree(drawTemperature(current, c, latest, unit));
    await awaitFree(drawTimeError(current, c, labels.rateUnit));
    if (superseded()) return busy;
    // The PSD of the rate in its own unit, redrawn when a new one arrives with the curve.
    if (c.psd !== current.psdDrawn) {
      const rate = labels.rateUnit === 'dimensionless' ? '1' : `(${labels.rateUnit})²`;
      wasm_bindgen.drawPsd(ui.psd, c.psd ? c.psd.f : none, c.psd ? c.psd.psd : none, `S(f) (${rate}/Hz)`);
      current.psdDrawn = c.psd;
    }
  } catch (e) {
    fail(`Drawing failed: ${e.message}`);
  }
  return busy + performance.now() - since;
}

// A move to a screen of another pixel ratio (or a browser zoom) resizes the backing stores and redraws.
export function watchRatio() {
  matchMedia(`(resolution: ${window.devicePixelRatio}dppx)`).addEventListener('change', () => {
    sizeForDevice();
    if (run) drawAll(run);
    watchRatio();
  }, { once: true });
}
// The first drawing of each kind compiles its code and loads fonts (tens of ms): paid once at load, on a canvas
// that is never shown, so that no task of a run does.
export function warmUpDrawing() {
  const canvas = Object.assign(document.createElement('canvas'), { width: 320, height: 200 });
  const [t, tau, none] = [Float64Array.of(1, 2, 3), Float64Array.of(0.01, 0.02), new Float64Array(0)];
  const cells = Float64Array.of(1, 0.7, 1.1, 0.8, 0.9, 0.6);
  // A curve of the usual length with a fit over part of it, as a run draws it.
  const octaves = Float64Array.from({ length: 20 }, (_, i) => 0.01 * 2 ** i);
  const sigma = octaves.map((t) => 0.1 / Math.sqrt(t));
  const fit = { Q: 0, N: 0.1, B: 0, K: 0, R: 0, tauLo: 0.04, tauHi: 100 };
  wasm_bindgen.drawAdev(canvas, [{ name: 'x', tau: octaves, adev: sigma, adevLo: sigma.map((v) => 0.9 * v), adevHi: sigma.map((v) => 1.1 * v), fit }], 'σ(τ) (°/h)', Float64Array.of(0.1, 10));
  wasm_bindgen.drawHeatmap(canvas, t, tau, cells, Float64Array.of(1), Float64Array.of(2), 'ADEV');
  wasm_bindgen.drawSurface3d(canvas, t, tau, cells, 'ADEV', 0.6, 0.35);
  const terms = Float64Array.from({ length: 15 }, (_, i) => 0.01 * (1 + (i % 5)));
  wasm_bindgen.drawCoefficients(canvas, t, terms, terms.map((v) => v / 10), none, none, 'deg/h');
}

/**
 * The ADEV a channel's PSD implies at its curve's τ (`psdToDeviation`): `{ tau, adev }` of the curve and PSD as
 * they were when asked (new ones may arrive while the engine answers), NaN outside 2τ0 … a quarter of a segment
 * (the PSD knows nothing slower than its segments); asked once per PSD, null without one.
 */
async function psdDeviation(channel) {
  const { psd, overall } = channel;
  if (!psd || !overall || overall.tau.length === 0) return null;
  if (channel.psdCurve && channel.psdCurve.of === psd) return channel.psdCurve.value;
  const tau0 = 1 / (2 * psd.f[psd.f.length - 1]);
  // Only the τ the PSD resolves are asked for: beyond, the integral would follow thousands of the kernel's
  // oscillations per bin for nothing.
  const resolved = (tau) => tau >= 2 * tau0 && tau <= (psd.segmentLength * tau0) / 4;
  const taus = Float64Array.from(Array.from(overall.tau).filter(resolved));
  const found = taus.length ? await engine.tools.call('psdToDeviation', psd.f, psd.psd, taus, 'adev').catch(() => null) : null;
  let next = 0;
  const adev = found && Float64Array.from(overall.tau, (tau) => (resolved(tau) ? found[next++] : NaN));
  const value = adev && { tau: overall.tau, adev };
  channel.psdCurve = { of: psd, value };
  return value;
}

/**
 * The temperature beside the DAVAR: each window's mean temperature over time (above) and the chosen per-window
 * value against it (below: N or B in datasheet units, or the ADEV at the shortest τ), with the least-squares line,
 * its slope per °C with σ and the rank correlation with its p-value from the independent windows
 * (`temperatureEffect`). Hidden without a temperature column.
 */
async function drawTemperature(current, c, w, unit) {
  const temps = w.temperature || new Float64Array(0);
  const hasTemperature = temps.length > 0 && temps.some(Number.isFinite);
  ui.temperatureBox.hidden = !hasTemperature;
  if (!hasTemperature) return;
  const which = ui.temperatureValue.value;
  const taus = w.taus || 1;
  const factors = (await factorsOf(unit)).values;
  const [labels] = await Promise.all([labelsOf(unit)]);
  const term = { N: 1, B: 2 }[which];
  const values = Float64Array.from(temps, (_, i) => (term === undefined ? w.adev[i * taus] : w.coefficients[5 * i + term] * factors[term]));
  const valueUnit = term === undefined ? labels.rateUnit : labels.units[term];
  const valueName = term === undefined ? `ADEV at τ = ${current.tau ? Number(current.tau[0].toPrecision(3)) : '?'} s` : `${which} per window`;
  let effect = null;
  try {
    effect = await engine.tools.call('temperatureEffect', temps, values, { window: current.options.window, step: current.options.step });
  } catch (e) {
    ui.temperatureEffect.textContent = `No temperature effect: ${e.message}`;
  }
  const canvas = ui.temperaturePlot;
  const ratio = window.devicePixelRatio || 1;
  const [width, height] = [canvas.width / ratio, canvas.height / ratio];
  const g = canvas.getContext('2d');
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  const dark = matchMedia('(prefers-color-scheme: dark)').matches;
  const ink = dark ? '#d8dee4' : '#1d2a36';
  g.fillStyle = dark ? '#1e242b' : '#fff';
  g.fillRect(0, 0, width, height);
  g.font = '12px sans-serif';
  const finite = (a) => a.filter(Number.isFinite);
  const extent = (a) => {
    const f = finite(a);
    const [lo, hi] = [Math.min(...f), Math.max(...f)];
    return lo === hi ? [lo - 0.5, hi + 0.5] : [lo, hi];
  };
  const tick = (v) => Number(v.toPrecision(3)).toString();
  /** A panel: frame, axes with end ticks, points (or a line) of x against y. */
  const panel = (top, h, xs, ys, xLabel, yLabel, line) => {
    const [left, right] = [64, width - 12];
    const [x0, x1] = extent(xs);
    const [y0, y1] = extent(ys);
    const px = (x) => left + ((x - x0) / (x1 - x0)) * (right - left);
    const py = (y) => top + h - ((y - y0) / (y1 - y0)) * h;
    g.strokeStyle = ink;
    g.fillStyle = ink;
    g.strokeRect(left, top, right - left, h);
    g.textAlign = 'center';
    g.fillText(xLabel, (left + right) / 2, top + h + 28);
    for (const x of [x0, (x0 + x1) / 2, x1]) g.fillText(tick(x), px(x), top + h + 14);
    g.textAlign = 'right';
    for (const y of [y0, (y0 + y1) / 2, y1]) g.fillText(tick(y), left - 4, py(y) + 4);
    g.save();
    g.translate(14, top + h / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = 'center';
    g.fillText(yLabel, 0, 0);
    g.restore();
    g.fillStyle = dark ? '#6cb4ee' : '#1f77b4';
    for (let i = 0; i < xs.length; i++) if (Number.isFinite(xs[i]) && Number.isFinite(ys[i])) g.fillRect(px(xs[i]) - 1.5, py(ys[i]) - 1.5, 3, 3);
    if (line) {
      g.strokeStyle = '#d62728';
      g.beginPath();
      g.moveTo(px(x0), py(line(x0)));
      g.lineTo(px(x1), py(line(x1)));
      g.stroke();
    }
  };
  const split = Math.round(height * 0.38);
  panel(10, split - 44, w.tCentre, temps, 'window centre (s)', 'temperature (°C)', null);
  let line = null;
  if (effect && Number.isFinite(effect.slope)) {
    const pairs = Array.from(temps, (t, i) => [t, values[i]]).filter(([t, v]) => Number.isFinite(t) && Number.isFinite(v));
    const [mt, mv] = [0, 1].map((k) => pairs.reduce((s, p) => s + p[k], 0) / pairs.length);
    line = (t) => mv + effect.slope * (t - mt);
  }
  panel(split + 4, height - split - 44, temps, values, 'window mean temperature (°C)', `${valueName} (${valueUnit})`, line);
  if (effect) {
    const significant = effect.p < 0.05 ? 'a significant' : 'no significant';
    ui.temperatureEffect.textContent = `${valueName}: slope ${precise(effect.slope)} ± ${precise(effect.slopeErr)} ${valueUnit}/°C; Spearman ρ = ${precise(effect.rho)}, p = ${precise(effect.p)} from ${effect.independent} independent of ${effect.windows} windows: ${significant} temperature effect at 5 %.`;
  }
}
