// Main thread, shared by the page and <davar-surface>: a run's results as the engine workers' messages (MSG,
// shared/messages.js) build them, and the ADEV plot's curves. Bundled into the page and into the npm package's
// client.js (scripts/build-npm.mjs).
// @ts-check

import { MSG } from '../shared/messages.js';

/**
 * A typed array that grows by the WINDOWS messages' arrays appended to it: its capacity doubles, so appending
 * costs O(1) a value however long the run, and `view()` is the values so far without a copy.
 */
export class GrowingArray {
  constructor(Type) {
    this.data = new Type(1024);
    this.length = 0;
  }

  push(values) {
    if (this.length + values.length > this.data.length) {
      const grown = new this.data.constructor(Math.max(2 * this.data.length, this.length + values.length));
      grown.set(this.data.subarray(0, this.length));
      this.data = grown;
    }
    this.data.set(values, this.length);
    this.length += values.length;
  }

  view() {
    return this.data.subarray(0, this.length);
  }
}

// The per-window arrays of a WINDOWS message, and their element types.
/** @type {[string, Float64ArrayConstructor | Uint32ArrayConstructor][]} */
const WINDOW_ARRAYS = [['k', Uint32Array], ['tCentre', Float64Array], ['avar', Float64Array], ['adev', Float64Array],
  ['adevMin', Float64Array], ['adevMax', Float64Array], ['termsValid', Uint32Array], ['coefficients', Float64Array],
  ['errors', Float64Array], ['temperature', Float64Array]];

/**
 * One channel's windows as they arrive: `add(message)`, `view()` → the arrays so far, with each window's smallest
 * and largest positive ADEV as the engine gives them (`adevMin`, `adevMax`: the surface's colour scale over any run
 * of windows without reading their cells again), `count`.
 */
export class WindowStore {
  constructor() {
    this.arrays = Object.fromEntries(WINDOW_ARRAYS.map(([key, Type]) => [key, new GrowingArray(Type)]));
    this.count = 0;
  }

  add(windows) {
    // A run without a temperature column has no temperatures.
    for (const [key] of WINDOW_ARRAYS) if (windows[key]) this.arrays[key].push(windows[key]);
    this.count += windows.k.length;
  }

  view() {
    return Object.fromEntries(Object.entries(this.arrays).map(([key, a]) => [key, a.view()]));
  }
}

/** The smallest and largest positive finite value of each of the `rows` rows of `values` (±Infinity: none). */
function extremesPerRow(values, rows) {
  const width = rows > 0 ? values.length / rows : 0;
  const low = new Float64Array(rows).fill(Infinity);
  const high = new Float64Array(rows).fill(-Infinity);
  for (let r = 0; r < rows; r++) {
    for (let i = r * width; i < (r + 1) * width; i++) {
      const v = values[i];
      if (v > 0 && v < Infinity) {
        if (v < low[r]) low[r] = v;
        if (v > high[r]) high[r] = v;
      }
    }
  }
  return [low, high];
}

/**
 * Every stride-th row (`width` values each) of `rows`, stride = ⌈windows / most⌉: the windows a thinned plot
 * draws, so only those are copied into the drawing code (the arrays themselves when every window is drawn).
 */
export function thinned(windows, most, arrays) {
  const stride = Math.ceil(windows / most);
  if (stride <= 1) return arrays.map(([a]) => a);
  return arrays.map(([a, width]) => {
    const out = new a.constructor(Math.ceil(windows / stride) * width);
    for (let i = 0, k = 0; i < windows; i += stride, k++) out.set(a.subarray(i * width, (i + 1) * width), k * width);
    return out;
  });
}

/**
 * What a heatmap of `rows` windows (`tCentre`, `k` and `values`, `width` values a row) draws on a canvas `columns`
 * device pixels wide: every stride-th window, stride = ⌈rows / columns⌉ (the raster shows one window a pixel
 * column, so the others would cross into the drawing code for nothing), and the colour scale [lo, hi] of every
 * window's values, from `extremes` ([adevMin, adevMax] of the same rows) where the values are the ADEV, else read
 * off the cells. A redraw then costs the same however long the record.
 */
export function heatmapInput({ tCentre, k, values, width }, columns, extremes) {
  const rows = tCentre.length;
  const [low, high] = extremes || extremesPerRow(values, rows);
  let lo = Infinity;
  let hi = -Infinity;
  for (let r = 0; r < rows; r++) {
    if (low[r] < lo) lo = low[r];
    if (high[r] > hi) hi = high[r];
  }
  const scale = lo <= hi ? Float64Array.of(lo, hi) : new Float64Array(0);
  const [shownT, shownK, shownValues] = thinned(rows, Math.max(1, columns), [[tCentre, 1], [k, 1], [values, width]]);
  return { tCentre: shownT, k: shownK, values: shownValues, scale };
}

/** The key of a fit over `range` (null: every τ) in `unit`, under which a channel keeps its last fit. */
export const fitKey = (range, unit) => `${range ? range.join(',') : 'all'} ${unit}`;

/** One analysed channel's results so far. */
export class ChannelResults {
  /** @param {string} name */
  constructor(name) {
    this.name = name;
    this.windows = new WindowStore();
    /** The whole-record Allan curve (allan()'s shape), the further curves by estimator, and the last fit. */
    this.overall = null;
    this.extras = {};
    this.fit = null;
    /** The whole record's PSD (Analysis.psd), as last sent. */
    this.psd = null;
    /** The interval surfaces as last asked for, and the window count they are of (the page's). */
    this.intervals = null;
    /** Episodes, { kind, start, end, strength }, sorted by start, once the run is done. */
    this.events = [];
  }

  get count() {
    return this.windows.count;
  }
}

/**
 * A run's results from its workers' messages, joined into one worker's stream (client/split.js joinParts):
 * `apply(msg)` takes META, WINDOWS, OVERALL and DONE.
 */
export class RunResults {
  constructor() {
    /** @type {Uint32Array | null} */
    this.m = null;
    /** @type {Float64Array | null} */
    this.tau = null;
    this.tau0 = null;
    /** Each channel's unit where the options or the file say (null elsewhere). @type {(string | null)[]} */
    this.units = [];
    /** @type {ChannelResults[]} */
    this.channels = [];
    /** The run's DONE, once it is complete. */
    this.done = null;
  }

  /** @param {{ type: string, [key: string]: any }} msg */
  apply(msg) {
    switch (msg.type) {
      case MSG.META:
        Object.assign(this, { m: msg.m, tau: msg.tau, tau0: msg.tau0, units: msg.units || [] });
        this.channels = msg.channels.map((name) => new ChannelResults(name));
        break;
      case MSG.WINDOWS:
        this.channels[msg.channel].windows.add(msg);
        break;
      case MSG.OVERALL:
        // With its fit over every τ in °/h, the default view's.
        Object.assign(this.channels[msg.channel], { overall: msg.result, extras: msg.extras || {}, fit: { of: msg.result, key: fitKey(null, 'deg/h'), value: msg.fit }, psd: msg.psd || null });
        break;
      case MSG.DONE: {
        // Each channel's episodes as rows, by start (the variance and drift episodes, then the lost data, in one).
        const e = msg.events;
        this.channels.forEach((c, i) => {
          c.events = e[i] ? Array.from(e[i].start, (start, j) => ({ kind: e[i].kind[j], start, end: e[i].end[j], strength: e[i].strength[j] })).sort((a, b) => a.start - b.start) : [];
        });
        this.done = msg;
        break;
      }
    }
  }
}

// The deviation of each surface variance.
export const DEVIATION = { avar: 'ADEV', hvar: 'HDEV', mvar: 'MDEV' };

/**
 * The ADEV plot's curves (drawAdev's input): every channel's whole-record curve with its fit (`fits[i]`, an
 * Analysis.noiseFit answer or null), then the further curves; named by channel when there are several.
 * @param {ChannelResults[]} channels
 * @param {({ fit: object | null } | null)[]} fits
 */
export function adevCurves(channels, fits) {
  const many = channels.length > 1;
  const curve = (name, x, fit) => ({ name, tau: x.tau, adev: x.adev, adevLo: x.adevLo, adevHi: x.adevHi, fit });
  const curves = channels.filter((ch) => ch.overall).map((ch) => {
    const f = fits[channels.indexOf(ch)];
    const hasExtras = Object.keys(ch.extras).length > 0;
    return curve(many ? `${ch.name}${hasExtras ? ' ADEV' : ''}` : hasExtras ? 'ADEV' : '', ch.overall, f && f.fit);
  });
  // The further curves asked for, with their intervals (the IEEE-952 fit is of the Allan variance alone).
  for (const ch of channels) {
    for (const [estimator, x] of Object.entries(ch.extras)) {
      const label = DEVIATION[estimator];
      curves.push(curve(many ? `${ch.name} ${label}` : label, x, null));
    }
  }
  return curves;
}
