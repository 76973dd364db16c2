// Main thread: options, the engine worker's lifecycle, drawing (wasm + plotters on canvas) and export.
'use strict';

const $ = (id) => document.getElementById(id);
const ui = {
  file: $('file-input'), tau0: $('opt-tau0'), window: $('opt-window'), step: $('opt-step'), taus: $('opt-taus'), mList: $('opt-m-list'),
  gaps: $('opt-gaps'), format: $('opt-format'), channels: $('opt-channels'), column: $('opt-column'), timeColumn: $('opt-time-column'), channel: $('opt-channel'),
  input: $('opt-input'), unit: $('opt-unit'), estimator: $('opt-estimator'), curveHvar: $('opt-curve-hvar'), curveMvar: $('opt-curve-mvar'), entry: $('opt-entry'), entryBox: $('entry-box'), fitLo: $('opt-fit-lo'), fitHi: $('opt-fit-hi'), fitRangeReset: $('fit-range-reset'), fitUnits: $('fit-units'), exportOverall: $('export-overall'),
  run: $('run'), cancel: $('cancel'), exportCsv: $('export-csv'), exportEvents: $('export-events'), example: $('example'),
  exportCi: $('export-ci'), exportCoeffs: $('export-coeffs'), simulate: $('simulate'), surface: $('opt-surface'),
  events: $('events'),
  progress: $('progress'), status: $('status'), error: $('error'), memory: $('memory'),
  adev: $('plot-adev'), plotSurface: $('plot-surface'), coeffs: $('plot-coeffs'), fitTable: $('fit-table'),
  readings: $('line-readings'), preview: $('preview'), surface3d: $('plot-surface-3d'), readout: $('readout'), zoomReset: $('zoom-reset'), applyDetected: $('apply-detected'), previewBox: $('preview-box'), detected: $('detected'), exportJson: $('export-json'), exportSettings: $('export-settings'), settingsInput: $('settings-input'),
};

// The engine: its wasm (drawing runs on this thread), the workers' source, and a worker for the calls that belong
// to no run (previews, examples, unit labels).
const engine = { ready: null, wasmBytes: null, workerUrl: null, tools: null, labels: new Map() };
let run = null; // the analysis in progress or last finished
let exampleFile = null;

function setState(state, text) {
  ui.status.dataset.state = state;
  ui.status.textContent = text;
  const running = state === 'running';
  ui.run.disabled = running;
  ui.example.disabled = running;
  ui.simulate.disabled = running;
  ui.cancel.disabled = !running;
  ui.exportCsv.disabled = !(run && shown(run) && shown(run).count > 0 && !running);
  // The confidence surfaces use the Allan variance's EDF.
  ui.exportCi.disabled = ui.exportCsv.disabled || run.options.estimator !== 'avar';
  ui.exportCoeffs.disabled = ui.exportCsv.disabled;
  ui.exportEvents.disabled = !(run && state === 'done');
  ui.exportJson.disabled = ui.exportEvents.disabled;
  ui.exportOverall.disabled = ui.exportEvents.disabled;
  for (const b of document.querySelectorAll('button.example, button.png[data-canvas]')) b.disabled = b.classList.contains('example') ? running : !run;
}

function fail(message) {
  ui.error.textContent = message;
  markField(message);
  setState('error', 'Stopped: see the message below.');
}

// An option named in an error message ("option `window`: …" from the engine, "option window: …" from the page)
// is marked invalid, with the message beside it.
const FIELD_OF_OPTION = {
  'τ0': 'tau0', tau0: 'tau0', window: 'window', step: 'step', taus: 'mList', 'm list': 'mList', gaps: 'gaps',
  column: 'column', timeColumn: 'timeColumn', format: 'format', channels: 'channels', scale: 'channels',
  input: 'input', unit: 'unit', tauRange: 'fitLo', 'fit τ range': 'fitLo',
};

function markField(message) {
  clearFieldMarks();
  const named = message.match(/option `?([^`:]+?)`?:/);
  const key = named && FIELD_OF_OPTION[named[1]];
  if (!key) return;
  const field = ui[key];
  field.setAttribute('aria-invalid', 'true');
  const note = Object.assign(document.createElement('small'), { className: 'field-error', id: `${field.id}-error`, textContent: message });
  field.after(note);
  field.dataset.describedBy = field.getAttribute('aria-describedby') || '';
  field.setAttribute('aria-describedby', `${field.dataset.describedBy} ${note.id}`.trim());
}

function clearFieldMarks() {
  for (const note of document.querySelectorAll('.field-error')) note.remove();
  for (const field of document.querySelectorAll('[aria-invalid=true]')) {
    field.removeAttribute('aria-invalid');
    if (field.dataset.describedBy) field.setAttribute('aria-describedby', field.dataset.describedBy);
    else field.removeAttribute('aria-describedby');
  }
}

function base64ToBytes(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

async function loadEngine() {
  engine.wasmBytes = base64ToBytes(DAVAR_WASM_BASE64);
  engine.workerUrl = URL.createObjectURL(new Blob([DAVAR_WORKER_SOURCE], { type: 'text/javascript' }));
  engine.tools = new EngineWorker(engine.workerUrl, engine.wasmBytes, () => {}, fail);
  await wasm_bindgen({ module_or_path: engine.wasmBytes });
  // The first number formatted loads the locale's data (tens of ms): here at load rather than in the first
  // progress message of a run.
  (1234.5).toLocaleString();
}

/** A column given as text: an index when it is a whole number, else a header name. */
function columnRef(text) {
  const t = text.trim();
  return /^\d+$/.test(t) ? Number(t) : t;
}

/** The explicit τ grid: whole numbers ≥ 1 separated by commas or spaces. */
function mList(text) {
  const parts = text.split(/[\s,;]+/).filter((p) => p !== '');
  if (parts.length === 0) throw new Error('option m list: give at least one averaging factor m, e.g. "1, 10, 100"');
  return parts.map((p) => {
    const m = Number(p);
    if (!Number.isInteger(m) || m < 1) throw new Error(`option m list: "${p}" is not a whole number ≥ 1`);
    return m;
  });
}

function readOptions() {
  const number = (input, name, integer) => {
    const v = Number(input.value);
    if (input.value.trim() === '' || !Number.isFinite(v) || (integer && !Number.isInteger(v))) {
      throw new Error(`option ${name}: "${input.value}" is not ${integer ? 'a whole number' : 'a number'}`);
    }
    return v;
  };
  const columns = (ui.column.value.trim() || '0').split(',').map(columnRef);
  if (columns.some((c) => c === '')) throw new Error(`option column: "${ui.column.value}" has an empty entry`);
  return {
    tau0: number(ui.tau0, 'τ0', false),
    window: number(ui.window, 'window', true),
    step: number(ui.step, 'step', true),
    taus: ui.taus.value === 'list' ? mList(ui.mList.value) : ui.taus.value,
    gaps: ui.gaps.value,
    columns,
    timeColumn: ui.timeColumn.value.trim() === '' ? null : columnRef(ui.timeColumn.value),
    format: ui.format.value,
    channels: number(ui.channels, 'channels', true),
    input: ui.input.value,
    estimator: ui.estimator.value,
    curves: [ui.curveHvar, ui.curveMvar].filter((b) => b.checked).map((b) => b.value),
    entry: ui.entryBox.hidden ? null : ui.entry.value,
  };
}

/** The fit's τ range from its two fields: null for every τ; an empty field leaves that end open. */
function fitRange() {
  const end = (input, open) => {
    const text = input.value.trim();
    if (text === '') return open;
    const v = Number(text);
    if (!Number.isFinite(v) || v <= 0) throw new Error(`option fit τ range: "${text}" is not a positive number of seconds`);
    return v;
  };
  const [lo, hi] = [end(ui.fitLo, Number.MIN_VALUE), end(ui.fitHi, Infinity)];
  if (lo === Number.MIN_VALUE && hi === Infinity) return null;
  if (lo > hi) throw new Error(`option fit τ range: from ${lo} s to ${hi} s is empty (the first must not exceed the second)`);
  return [lo, hi];
}

/** Results of one run, grown as windows arrive: one entry per analysed column. */
function newRun(file, options) {
  return { file, options, started: performance.now(), lastDraw: 0, controller: new AbortController(), worker: null, byPart: {}, finished: [], earlyOverall: [], wasmBytes: new Map(), m: null, tau: null, tau0: null, channels: [], drawPending: false };
}

function newChannel(name) {
  return {
    name, windows: new WindowStore(), overall: null, extras: {}, fit: null, intervals: null, events: [],
    get count() {
      return this.windows.count;
    },
  };
}

/** The datasheet unit labels of a rate unit (`datasheetTerms`' units and rateUnit), asked of the engine once. */
function labelsOf(unit) {
  if (!engine.labels.has(unit)) engine.labels.set(unit, engine.tools.call('datasheetTerms', 0, 0, 0, 0, 0, unit));
  return engine.labels.get(unit);
}

/** The channel on display. */
function shown(current) {
  return current.channels[Number(ui.channel.value) || 0] || null;
}

function start(file) {
  ui.error.textContent = '';
  clearFieldMarks();
  if (!file) return fail('Choose a recording file first.');
  if (fileKey(file) !== previewed) ui.entryBox.hidden = true;
  let options;
  try {
    options = readOptions();
  } catch (e) {
    return fail(e.message);
  }
  if (run) finishWorker(run);
  run = newRun(file, options);
  ui.zoomReset.disabled = true;
  const current = run;
  setChannels([]);
  setState('running', `Reading ${file.name}…`);
  ui.progress.value = 0;
  drawAll(current);
  for (const parts of WORKER_PARTS) {
    const worker = new EngineWorker(engine.workerUrl, engine.wasmBytes, (msg, w) => {
      if (run === current) onWorkerMessage(current, msg, w);
    }, (message) => {
      if (run !== current) return;
      finishWorker(current);
      fail(message);
    });
    worker.start(file, { ...options, parts }, current.controller.signal);
    current.byPart[parts[0]] = worker;
  }
  // The windows worker leads: progress, cancel and the debug panic go by it.
  current.worker = current.byPart.windows;
}

/** Stops the run's workers (after a run they stay, to answer for its results, until the next one). */
function finishWorker(current) {
  current.controller.abort();
  current.worker = null;
}

function formatRate(perSecond) {
  if (perSecond >= 1e6) return `${(perSecond / 1e6).toFixed(1)} M`;
  if (perSecond >= 1e3) return `${(perSecond / 1e3).toFixed(1)} k`;
  return perSecond.toFixed(0);
}

function formatDuration(seconds) {
  if (seconds < 60) return `${seconds.toFixed(1)} s`;
  const minutes = Math.floor(seconds / 60);
  return `${minutes} min ${Math.round(seconds - 60 * minutes)} s`;
}

// An analysis runs in two workers, one core each: the DAVAR windows with their fits, and the whole-record curve
// with the lost-data runs.
const WORKER_PARTS = [['windows'], ['overall']];

/** Engine memory of all the run's workers. */
function memoryOf(current) {
  return [...current.wasmBytes.values()].reduce((a, b) => a + b, 0);
}

function setChannels(names) {
  ui.channel.replaceChildren(...(names.length ? names : ['—']).map((name, i) => new Option(name, String(i))));
  ui.channel.disabled = names.length < 2;
}

function showMemory(bytes) {
  if (bytes) ui.memory.textContent = `engine memory ${(bytes / 1048576).toFixed(0)} MiB`;
  ui.memory.dataset.bytes = String(bytes || 0);
}

/** Answers a worker that may not read the File itself (WebKit from disk) with the bytes it asked for. */
async function answerRead(file, { id, start, end }, worker) {
  try {
    const bytes = await file.slice(start, end).arrayBuffer();
    worker.post({ type: MSG.BYTES, id, bytes }, [bytes]);
  } catch (e) {
    worker.post({ type: MSG.BYTES, id, error: e.name || 'NotReadableError' });
  }
}

function onWorkerMessage(current, msg, worker) {
  switch (msg.type) {
    case MSG.READ:
      answerRead(current.file, msg, worker);
      break;
    case MSG.META:
      current.m = msg.m;
      current.tau = msg.tau;
      current.tau0 = msg.tau0;
      current.channels = msg.channels.map(newChannel);
      current.earlyOverall.forEach((early, i) => {
        if (current.channels[i]) Object.assign(current.channels[i], early);
      });
      setChannels(msg.channels);
      if (msg.tau0Source === 'time column') ui.tau0.value = String(msg.tau0);
      break;
    case MSG.WINDOWS: {
      current.channels[msg.channel].windows.add(msg);
      scheduleDraw(current);
      break;
    }
    case MSG.OVERALL: {
      // With its fit over every τ in °/h, the default view's; the overall worker may be ahead of the META.
      const curves = { overall: msg.result, extras: msg.extras || {}, fit: { of: msg.result, key: fitKey(null, 'deg/h'), value: msg.fit } };
      if (current.channels[msg.channel]) Object.assign(current.channels[msg.channel], curves);
      else current.earlyOverall[msg.channel] = curves;
      scheduleDraw(current);
      break;
    }
    case MSG.PROGRESS: {
      current.wasmBytes.set(worker, msg.wasmBytes);
      if (worker !== current.worker) break;
      ui.progress.value = msg.total > 0 ? msg.bytes / msg.total : 1;
      showMemory(memoryOf(current));
      const windows = current.channels.length ? current.channels[0].count : 0;
      const seconds = (performance.now() - current.started) / 1000;
      const rate = msg.samples / Math.max(seconds, 1e-3);
      const left = msg.bytes > 0 ? seconds * (msg.total - msg.bytes) / msg.bytes : NaN;
      ui.status.textContent = `Reading ${current.file.name}: ${(100 * ui.progress.value).toFixed(0)} %, ${msg.samples.toLocaleString()} samples, ${windows.toLocaleString()} windows, ${formatRate(rate)} samples/s${Number.isFinite(left) ? `, about ${formatDuration(left)} left` : ''}`;
      break;
    }
    case MSG.DONE: {
      current.wasmBytes.set(worker, msg.wasmBytes);
      current.finished.push(msg);
      if (current.finished.length < WORKER_PARTS.length) break;
      current.worker = null;
      findEvents(current, current.finished.map((d) => d.events));
      msg = { ...current.finished.find((d) => d.parts.includes('windows')), wasmBytes: memoryOf(current), entry: current.options.entry };
      ui.progress.value = 1;
      showMemory(msg.wasmBytes);
      drawAll(current).then(() => {
        if (run === current) finishRun(current, msg);
      });
      break;
    }
    case MSG.ERROR:
      finishWorker(current);
      fail(msg.message);
      break;
  }
}

/** The status and the reader's findings once a run's results are all in and drawn. */
function finishRun(current, msg) {
  const r = msg.report;
  current.report = r;
  const seconds = (performance.now() - current.started) / 1000;
  const notes = [`${msg.samples.toLocaleString()} samples in ${formatDuration(seconds)} (${formatRate(msg.samples / Math.max(seconds, 1e-3))} samples/s)`, `${(current.channels[0] || { count: 0 }).count.toLocaleString()} windows`];
  if (current.channels.length > 1) notes.push(`${current.channels.length} channels`);
  if (r.container) notes.push(`read from a ${r.container}${msg.entry ? ` (${msg.entry})` : ''}`);
  if (r.format === 'las') notes.push('LAS log');
  if (r.tau0 !== undefined) notes.push(`τ0 = ${r.tau0} s from the time column`);
  if (r.unreadable > 0) notes.push(`${r.unreadable.toLocaleString()} unreadable values (treated as missing)`);
  if (r.inserted > 0) notes.push(`${r.dropouts} dropouts filled with ${r.inserted.toLocaleString()} missing samples`);
  setState('done', `Done: ${notes.join(', ')}.`);
  // The first few findings, each with its place; the rest counted.
  const shownWarnings = 5;
  const warnings = r.warnings.slice(0, shownWarnings);
  const more = r.warnings.length - warnings.length + r.moreWarnings;
  if (more > 0) warnings.push(`… and ${more.toLocaleString()} more`);
  if (warnings.length) ui.error.textContent = warnings.join('\n');
}

/** Episodes of each channel, as each worker found them (variance changes and drifts, lost data), merged. */
function findEvents(current, byWorker) {
  const rows = (e) => (e ? Array.from(e.start, (start, i) => ({ kind: e.kind[i], start, end: e.end[i], strength: e.strength[i] })) : []);
  current.channels.forEach((c, i) => {
    c.events = byWorker.flatMap((events) => rows(events[i])).sort((a, b) => a.start - b.start);
  });
}

function showEvents(channel) {
  const describe = (e) => {
    const span = `${e.start.toFixed(2)}–${e.end.toFixed(2)} s`;
    if (e.kind === 'lost data') return `lost data ${span} (${e.strength.toLocaleString()} samples)`;
    if (e.kind === 'drift') return `drift ${span}: long-τ variance ${e.strength.toPrecision(3)}× the typical`;
    const how = e.strength > 1 ? `${e.strength.toPrecision(3)}× the typical variance` : `${(1 / e.strength).toPrecision(3)}× quieter`;
    return `variance ${span}: ${how}`;
  };
  ui.events.replaceChildren(...channel.events.map((e) => Object.assign(document.createElement('li'), { textContent: describe(e) })));
}

const EVENTS_HEADER = 'channel,kind,start_s,end_s,strength';

function exportEvents() {
  if (!run) return;
  const lines = [EVENTS_HEADER];
  for (const c of run.channels) for (const e of c.events) lines.push(`${c.name},${e.kind},${e.start},${e.end},${e.strength}`);
  download(`${run.file.name.replace(/\.[^.]*$/, '')}-events.csv`, lines.join('\n') + '\n');
}

function cancel() {
  if (!run || !run.worker) return;
  finishWorker(run);
  const windows = run.channels.length ? run.channels[0].count : 0;
  setState('cancelled', `Cancelled; ${windows.toLocaleString()} windows had been computed.`);
}

/** A channel's windows so far. */
function windowsOf(channel) {
  return channel.windows.view();
}

// Redraws while results stream in: a few a second is enough to watch them grow, and leaves the CPU to the worker.
const REDRAW_EVERY_MS = 150;

function scheduleDraw(current) {
  if (current.drawPending) return;
  current.drawPending = true;
  const wait = Math.max(0, current.lastDraw + REDRAW_EVERY_MS - performance.now());
  setTimeout(() => {
    current.lastDraw = performance.now();
    const drawn = run === current ? drawAll(current) : Promise.resolve();
    drawn.then(() => {
      current.drawPending = false;
    });
  }, wait);
}

const fitKey = (range, unit) => `${range ? range.join(',') : 'all'} ${unit}`;

/**
 * The IEEE-952 fit of a channel's whole-record curve in `range` (null: every τ) with its Annex C readings and
 * their datasheet values in the chosen unit (`Analysis.noiseFit`, asked of the run's overall worker), or null while
 * there is no curve; asked once per curve, range and unit.
 */
async function noiseFit(current, channel, range) {
  const o = channel.overall;
  if (!o || o.tau.length === 0) return null;
  const unit = ui.unit.value;
  const key = fitKey(range, unit);
  if (channel.fit && channel.fit.of === o && channel.fit.key === key) return channel.fit.value;
  const worker = current.byPart.overall;
  if (!worker) return null;
  let value = null;
  try {
    value = await worker.call('noiseFit', current.channels.indexOf(channel), range, unit);
  } catch {
    // The run's worker has stopped (cancelled or superseded): the fit it last sent stays the one shown.
    return channel.fit && channel.fit.value;
  }
  if (channel.overall === o) channel.fit = { of: o, key, value };
  return value;
}

/**
 * The confidence surfaces of a channel's windows so far (`Analysis.intervals`, asked of the run's windows worker
 * once per count of windows), or null when that worker has stopped.
 */
async function intervalsOf(current, channel) {
  if (channel.intervals && channel.intervals.count === channel.count) return channel.intervals.value;
  const count = channel.count;
  try {
    const value = await current.byPart.windows.call('intervals', current.channels.indexOf(channel));
    channel.intervals = { count, value };
    return value;
  } catch {
    return null;
  }
}

const FIT_TERMS = [['Q', 'quantization'], ['N', 'angle random walk'], ['B', 'bias instability'], ['K', 'rate random walk'], ['R', 'rate ramp']];

const precise = (v) => (Number.isFinite(v) ? v.toPrecision(3) : '—');

/**
 * The fit table: per channel side by side the fitted value, its ±1σ and the Annex C reading off the curve; a term
 * not more than 2σ above zero is marked absent. Below, each fit's τ span and how closely it follows the curve.
 */
function showFit(channels, fits, units) {
  const table = ui.fitTable;
  ui.fitUnits.textContent = `(rate in ${units.rateUnit}, τ in s; ±1σ; “read” = IEEE-952 Annex C reading off the curve)`;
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
    row.append(cell('td', `${term} (${name})`));
    for (const p of per) {
      const present = p.fit && p.value[j] > 2 * p.error[j];
      const absent = { className: present ? '' : 'absent', title: present ? '' : 'not more than 2σ above zero: not present in this record' };
      row.append(cell('td', p.fit ? precise(p.value[j]) : '—', absent), cell('td', p.fit ? precise(p.error[j]) : '—', absent),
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
function showReadings(channels, fits, { units }) {
  const lines = channels.map((c, i) => {
    const f = fits[i];
    if (!f) return null;
    const r = f.readings;
    const values = f.datasheet.read;
    const parts = FIT_TERMS.map(([t, name], j) => {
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

const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));

/** Episode bands of a channel for the drawing functions, clipped to the time zoom. */
function bands(current, c) {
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
    coefficients: rows(w.coefficients, 5), errors: rows(w.errors, 5), start, end, taus,
  };
}

// The surface as last drawn, for the hover readout: its frame on the canvas and the values under it.
let surfaceShown = null;
// The ADEV plot's frame as last drawn, for dragging the fit's τ range.
let adevShown = null;

/** The point under a mouse event in the plot's own (CSS-pixel) coordinates, `scale` device pixels each. */
function canvasPoint(canvas, event, scale) {
  const r = canvas.getBoundingClientRect();
  return [(event.clientX - r.left) * (canvas.width / scale / r.width), (event.clientY - r.top) * (canvas.height / scale / r.height)];
}

// Plots draw in CSS pixels on a backing store of devicePixelRatio device pixels each, so they stay sharp on
// high-DPI screens; the canvases' width and height attributes give their CSS size.
const PLOTS = ['plot-adev', 'plot-surface', 'plot-surface-3d', 'plot-coeffs'].map((id) => $(id));

function sizeForDevice() {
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

function pointOnSurface(event) {
  return canvasPoint(ui.plotSurface, event, surfaceShown ? surfaceShown.frame.scale : 1);
}

/** Time (s) and τ (s) under a point of the surface, or null outside its plotting area. */
function surfaceAt([px, py]) {
  const f = surfaceShown && surfaceShown.frame;
  if (!f || px < f.x || px >= f.x + f.width || py < f.y || py >= f.y + f.height) return null;
  const t = f.t0 + ((px - f.x) / f.width) * (f.t1 - f.t0);
  const tau = Math.exp(Math.log(f.tauHi) - ((py - f.y) / f.height) * (Math.log(f.tauHi) - Math.log(f.tauLo)));
  return { t, tau };
}

function nearest(values, x, map = (v) => v) {
  let best = 0;
  for (let i = 1; i < values.length; i++) if (Math.abs(map(values[i]) - map(x)) < Math.abs(map(values[best]) - map(x))) best = i;
  return best;
}

function showReadout(event) {
  const at = surfaceAt(pointOnSurface(event));
  if (!at) return;
  const s = surfaceShown;
  const k = nearest(s.tCentre, at.t);
  const j = nearest(s.tau, at.tau, Math.log);
  const v = s.values[k * s.tau.length + j];
  ui.readout.textContent = `window ${s.k[k]} (centre ${s.tCentre[k].toFixed(2)} s), τ = ${s.tau[j].toPrecision(3)} s: ${s.quantity} ${Number.isFinite(v) ? v.toPrecision(4) : 'none (too few valid terms)'}`;
}

// The 3-D view's orientation (radians), turned by dragging or the arrow keys.
const view3d = { yaw: 0.6, pitch: 0.35 };

function drawSurface3d(tCentre, tau, values, quantity) {
  view3d.drawn = { tCentre, tau, values, quantity };
  wasm_bindgen.drawSurface3d(ui.surface3d, tCentre, tau, values, quantity, view3d.yaw, view3d.pitch);
}

function turn3d(dYaw, dPitch) {
  view3d.yaw += dYaw;
  view3d.pitch = Math.min(1.5, Math.max(0, view3d.pitch + dPitch));
  const d = view3d.drawn;
  if (d && !view3d.pending) {
    view3d.pending = true;
    requestAnimationFrame(() => {
      view3d.pending = false;
      drawSurface3d(d.tCentre, d.tau, d.values, d.quantity);
    });
  }
}

function zoomTo(current, view) {
  current.view = view;
  ui.zoomReset.disabled = !view;
  drawAll(current);
}

/**
 * Draws the ADEV (with the fit table), the surface and the coefficients, each in its own task so that none holds
 * the page for long; resolves when all three are drawn. A newer run's drawing supersedes it.
 */
async function drawAll(current) {
  const superseded = () => run && run !== current;
  try {
    await nextTask();
    if (superseded()) return;
    const c = shown(current) || newChannel('');
    const none = new Float64Array(0);
    let range = null;
    try {
      range = fitRange();
      if (ui.error.textContent.startsWith('option fit τ range')) ui.error.textContent = '';
    } catch (e) {
      ui.error.textContent = e.message;
      markField(e.message);
    }
    // Every channel's curve and fit on one plot; the table side by side. Each channel's fit in a task of its
    // own: while the workers keep both cores busy, no main-thread task should approach 50 ms.
    const labels = await labelsOf(ui.unit.value);
    const fits = await Promise.all(current.channels.map((ch) => noiseFit(current, ch, range)));
    if (superseded()) return;
    showFit(current.channels, fits, labels);
    showReadings(current.channels, fits, labels);
    const many = current.channels.length > 1;
    const curves = current.channels.filter((ch) => ch.overall).map((ch) => {
      const f = fits[current.channels.indexOf(ch)];
      const o = ch.overall;
      const hasExtras = Object.keys(ch.extras || {}).length > 0;
      return { name: many ? `${ch.name}${hasExtras ? ' ADEV' : ''}` : hasExtras ? 'ADEV' : '', tau: o.tau, adev: o.adev, adevLo: o.adevLo, adevHi: o.adevHi, fit: f && f.fit };
    });
    // The further curves asked for, with their intervals (the IEEE-952 fit is of the Allan variance alone).
    for (const ch of current.channels) {
      for (const [estimator, x] of Object.entries(ch.extras || {})) {
        const label = DEVIATION[estimator];
        curves.push({ name: many ? `${ch.name} ${label}` : label, tau: x.tau, adev: x.adev, adevLo: x.adevLo, adevHi: x.adevHi, fit: null });
      }
    }
    await nextTask();
    if (superseded()) return;
    const { rateUnit } = labels;
    const yLabel = `σ(τ)${rateUnit === 'dimensionless' ? '' : ` (${rateUnit})`}`;
    // Redrawn only when something on it changed: the curves arrive less often than the windows.
    const drawnFrom = [...current.channels.flatMap((ch) => [ch.overall, ...Object.values(ch.extras || {}), ch.fit && ch.fit.value]), yLabel, String(range), ui.adev.width];
    if (!current.adevFrom || drawnFrom.length !== current.adevFrom.length || drawnFrom.some((v, i) => v !== current.adevFrom[i])) {
      adevShown = wasm_bindgen.drawAdev(ui.adev, curves, yLabel, range ? Float64Array.from(range, (v) => Math.min(Math.max(v, 1e-300), 1e300)) : none);
      current.adevFrom = drawnFrom;
    }
    await nextTask();
    if (superseded()) return;
    showEvents(c);
    const all = windowsOf(c);
    await nextTask();
    if (superseded()) return;
    const w = inView(current, all);
    // The ADEV surface, or one of its confidence surfaces.
    let surface = w.adev;
    const estimator = (current.options && current.options.estimator) || 'avar';
    let quantity = DEVIATION[estimator];
    // The confidence surfaces use the Allan variance's EDF.
    if (ui.surface.value !== 'adev' && estimator === 'avar' && current.m && w.avar.length > 0) {
      const ci = await intervalsOf(current, c);
      if (superseded()) return;
      const bound = ci && (ui.surface.value === 'lo' ? ci.adevLo : ci.adevHi);
      if (bound && bound.length >= w.end * w.taus) {
        surface = bound.subarray(w.start * w.taus, w.end * w.taus);
        quantity = `ADEV, ${ui.surface.value === 'lo' ? 'lower' : 'upper'} 68.3 % bound`;
      }
    }
    const frame = wasm_bindgen.drawHeatmap(ui.plotSurface, w.tCentre, current.tau || none, surface, ...bands(current, c), quantity);
    // What the hover readout and the 3-D view read from.
    surfaceShown = frame && { frame, tCentre: w.tCentre, k: w.k, tau: current.tau, values: surface, quantity };
    await nextTask();
    if (superseded()) return;
    drawSurface3d(w.tCentre, current.tau || none, surface, quantity);
    await nextTask();
    if (superseded()) return;
    const latest = inView(current, windowsOf(c));
    wasm_bindgen.drawCoefficients(ui.coeffs, latest.tCentre, latest.coefficients, latest.errors, ...bands(current, c), ui.unit.value);
  } catch (e) {
    fail(`Drawing failed: ${e.message}`);
  }
}

const CSV_HEADER = 'window,t_centre_s,m,tau_s,avar,adev,terms_valid,terms_total';

// The surface's deviation by the window variance chosen, and the terms a full window holds at m (W + 1 angle
// points: N − 2m second differences, N − 3m third differences, N − 3m + 1 modified sums).
const DEVIATION = { avar: 'ADEV', hvar: 'HDEV', mvar: 'MDEV' };
function termsPerWindow(options, m) {
  return options.window + 1 - (options.estimator === 'avar' ? 2 * m : options.estimator === 'hvar' ? 3 * m : 3 * m - 1);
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
  return csvBlob(CSV_HEADER, w.k.length, m.length, (i, j) => {
    const cell = i * m.length + j;
    const avar = w.avar[cell];
    return `${w.k[i]},${w.tCentre[i]},${m[j]},${tau[j]},${avar},${w.adev[cell]},${w.termsValid[cell]},${termsPerWindow(current.options, m[j])}`;
  });
}

function download(name, data, type = 'text/csv') {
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
function exportName(kind, extension = 'csv', everyChannel = false) {
  const base = run.file.name.replace(/\.[^.]*$/, '');
  return run.channels.length > 1 && !everyChannel ? `${base}-${shown(run).name}-${kind}.${extension}` : `${base}-${kind}.${extension}`;
}

// The option controls, as "Export settings" saves them and "Load settings" restores them.
const SETTINGS = ['format', 'column', 'timeColumn', 'channels', 'input', 'unit', 'tau0', 'window', 'step', 'taus', 'mList', 'gaps', 'estimator', 'fitLo', 'fitHi'];
const SETTINGS_VERSION = 1;

/** The option controls' values, by setting name. */
function currentSettings() {
  return Object.fromEntries(SETTINGS.map((k) => [k, ui[k].value]));
}

function exportSettings() {
  const settings = { davarSettings: SETTINGS_VERSION, ...currentSettings() };
  download('davar-settings.json', `${JSON.stringify(settings, null, 2)}\n`, 'application/json');
}

/** The settings of a file "Export settings" wrote. */
function parseSettings(text) {
  let settings;
  try {
    settings = JSON.parse(text);
  } catch (e) {
    throw new Error(`settings file: not JSON (${e.message})`);
  }
  if (!settings || settings.davarSettings !== SETTINGS_VERSION) throw new Error(`settings file: "davarSettings": ${SETTINGS_VERSION} is missing; is this a davar settings file?`);
  const { davarSettings, ...values } = settings;
  return values;
}

/** Sets the option controls; anything unknown or out of the choices is refused with its name, changing nothing. */
function applySettings(settings) {
  const entries = Object.entries(settings);
  for (const [key, value] of entries) {
    if (!SETTINGS.includes(key)) throw new Error(`settings file: unknown setting "${key}"`);
    if (typeof value !== 'string') throw new Error(`settings file: "${key}" must be a string (got ${JSON.stringify(value)})`);
    const field = ui[key];
    if (field.tagName === 'SELECT' && ![...field.options].some((o) => o.value === value)) {
      throw new Error(`settings file: "${key}" is "${value}", which is not one of ${[...field.options].map((o) => o.value).join(', ')}`);
    }
  }
  for (const [key, value] of entries) ui[key].value = value;
  ui.mList.disabled = ui.taus.value !== 'list';
}

/** A result as plain JSON data: typed arrays become arrays. */
function plain(value) {
  if (ArrayBuffer.isView(value)) return Array.from(value);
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

/** The fit range, or every τ when its fields do not make one (the page says why). */
function safeFitRange() {
  try {
    return fitRange();
  } catch (e) {
    return null;
  }
}

/** Every result of the run as JSON: per channel the DAVAR windows, their fits, the whole-record curve and fit, events. */
async function exportJson() {
  if (!run) return;
  const channels = [];
  for (const c of run.channels) {
    const { adev, ...w } = windowsOf(c);
    channels.push({ name: c.name, windows: plain(w), overall: plain(c.overall), extras: plain(c.extras), fit: await exportedFit(c), events: c.events });
  }
  const array = (a) => (a ? Array.from(a) : null);
  const result = { file: run.file.name, estimator: run.options.estimator, settings: currentSettings(), tau0: run.tau0, m: array(run.m), tau: array(run.tau), terms: ['Q', 'N', 'B', 'K', 'R'], channels, report: run.report };
  // NaN has no JSON form: written as null.
  download(exportName('results', 'json', true), JSON.stringify(result, (k, v) => (typeof v === 'number' && !Number.isFinite(v) ? null : v)), 'application/json');
}

function exportPng(canvas) {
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
async function exportCi() {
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
async function exportCoefficients() {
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
async function exportOverall() {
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

async function exportCsv() {
  const channel = run && shown(run);
  if (!channel || channel.count === 0) return;
  const name = exportName(run.options.estimator === 'avar' ? 'davar' : `davar-${run.options.estimator}`);
  download(name, await davarCsv(run, channel));
}

/** Two simulated hours of the "Simulate a gyro" button, in the fit's units for °/h: N 0.3 (°/h)·√s = 0.005 °/√h,
 *  B 0.05 °/h, K 0.002 (°/h)/√s = 0.12 °/h/√h, Q 0.01 (°/h)·s = 0.01 arcsec. */
const SIMULATED = { samples: 720_000, tau0: 0.01, Q: 0.01, N: 0.3, B: 0.05, K: 0.002, R: 0, seed: 7 };

// The bundled and simulated recordings: rates in °/h, fitted over every τ.
const GYRO_IN_DEG_H = { input: 'rate', unit: 'deg/h', estimator: 'avar', fitLo: '', fitHi: '' };

async function runSimulation() {
  const rate = await engine.tools.call('simulateGyro', SIMULATED);
  const text = `# simulated gyro, °/h at 100 Hz: ${JSON.stringify(SIMULATED)}\nrate_deg_h\n${Array.from(rate, (v) => v.toFixed(6)).join('\n')}\n`;
  applySettings({ ...GYRO_IN_DEG_H, format: 'auto', column: 'rate_deg_h', timeColumn: '', tau0: String(SIMULATED.tau0), window: '36000', step: '3600' });
  start(new File([text], 'simulated-gyro.csv', { type: 'text/csv' }));
}

/** The bundled FOG recording, simulated here by the engine (no file to fetch from disk). */
const PREVIEW_BYTES = 64 * 1024;

/**
 * Shows what the reader makes of a chosen file's first 64 KiB (format, header, τ0 from a time column) and its
 * first lines; when the header's first column looks like time stamps, offers to use it as the time column.
 */
async function preview(file) {
  previewed = fileKey(file);
  const bytes = new Uint8Array(await file.slice(0, PREVIEW_BYTES).arrayBuffer());
  const notes = [];
  let lines = [];
  try {
    await listZipEntries(file, bytes);
  } catch (e) {
    notes.push(`its zip directory is unreadable: ${e.message}`);
  }
  const entry = ui.entryBox.hidden ? undefined : ui.entry.value;
  let seen = null;
  try {
    seen = await engine.tools.call('preview', bytes, { format: ui.format.value, channels: Number(ui.channels.value) || 1, ...(entry ? { entry } : {}) }, PREVIEW_BYTES);
  } catch (e) {
    notes.push(`not readable with these options: ${e.message}`);
  }
  if (seen && seen.error) notes.push(`not readable with these options: ${seen.error}`);
  const report = seen ? seen.report : { format: ui.format.value, unreadable: 0 };
  const names = report.columns;
  const las = report.format === 'las';
  const timeLike = names && names.length > 1 && /^(t|time)(\b|_)/i.test(names[0]) && !las;
  ui.applyDetected.hidden = !(timeLike || (las && names && names.length > 1));
  if (timeLike) {
    notes.push(`the first column looks like time stamps`);
    ui.applyDetected.textContent = `Use "${names[0]}" as time column and "${names.slice(1).join(',')}" as data`;
    ui.applyDetected.onclick = () => {
      ui.timeColumn.value = names[0];
      ui.column.value = names.slice(1).join(',');
      ui.applyDetected.hidden = true;
    };
  } else if (!ui.applyDetected.hidden) {
    // LAS: the first curve is the index (a time index is the time column); the others are the data.
    ui.applyDetected.textContent = `Use the curves "${names.slice(1).join(',')}" as data`;
    ui.applyDetected.onclick = () => {
      ui.timeColumn.value = '';
      ui.column.value = names.slice(1).join(',');
      ui.applyDetected.hidden = true;
      preview(file);
    };
  }
  const header = names && names.map((n, i) => (report.units && report.units[i] ? `${n} (${report.units[i]})` : n));
  const inside = report.container ? ` in a ${report.container}${entry ? ` (${entry})` : ''}` : '';
  const kind = las ? 'LAS 2.0 log' : report.format || 'unknown format';
  notes.unshift(`${kind}${inside}${header ? `, ${las ? 'curves' : 'header'}: ${header.join(', ')}` : ''}`);
  if (seen && seen.lines) lines = seen.lines.map((l) => (l.length > 200 ? `${l.slice(0, 200)}…` : l));
  else if (seen) lines = Array.from(seen.samples, (v) => String(v));
  if (report.unreadable > 0) notes.push(`${report.unreadable} unreadable value(s) in the first ${PREVIEW_BYTES / 1024} KiB`);
  ui.detected.textContent = `${file.name}: ${notes.join('; ')}`;
  ui.preview.textContent = lines.join('\n');
  ui.previewBox.hidden = false;
}

// The file last previewed: its zip entry choice applies to it alone.
let previewed = null;
const fileKey = (file) => `${file.name}\u0000${file.size}\u0000${file.lastModified}`;

// The zip directory is at the end of the file: its last 4 MiB hold it for any archive of recordings.
const ZIP_TAIL_BYTES = 4 << 20;

/** A zip's files, listed from its central directory, to choose from (the first is preselected). */
async function listZipEntries(file, head) {
  const zip = head[0] === 0x50 && head[1] === 0x4b && head[2] === 3 && head[3] === 4;
  if (!zip) {
    ui.entryBox.hidden = true;
    return;
  }
  const previous = ui.entry.value;
  const start = Math.max(0, file.size - ZIP_TAIL_BYTES);
  const tail = new Uint8Array(await file.slice(start).arrayBuffer());
  const entries = await engine.tools.call('zipEntries', tail, start);
  ui.entry.replaceChildren(...entries.map((name) => new Option(name, name)));
  if (entries.includes(previous)) ui.entry.value = previous;
  ui.entryBox.hidden = entries.length === 0;
}

/** The paper's signals (°/h at 100 Hz, simulated by the engine) with the windows the paper uses. */
const PAPER = { x1: { window: 1000, step: 30 }, x2: { window: 2000, step: 300 }, x3: { window: 1000, step: 100 } };

async function runPaperExample(signal) {
  const rate = await engine.tools.call('paperSignal', signal, 1);
  const text = `# Wang et al. (2016) signal ${signal}, deg/h at 100 Hz; NaN = lost data\nrate_deg_h\n${Array.from(rate, (v) => (Number.isNaN(v) ? 'NaN' : v.toFixed(6))).join('\n')}\n`;
  applySettings({ ...GYRO_IN_DEG_H, format: 'auto', column: 'rate_deg_h', timeColumn: '', channels: '1', tau0: '0.01', window: String(PAPER[signal].window), step: String(PAPER[signal].step), taus: 'octave', gaps: 'omit' });
  start(new File([text], `paper-${signal}.txt`, { type: 'text/plain' }));
}

async function runExample() {
  if (!exampleFile) exampleFile = new File([await engine.tools.call('fogExample', 1)], 'fog-example-400hz.csv', { type: 'text/csv' });
  applySettings({ ...GYRO_IN_DEG_H, format: 'auto', column: 'gx,gy,gz', timeColumn: 't_s', window: '40000', step: '4000' });
  start(exampleFile);
}

// A run waits for the preview of its file: the zip entry to read is chosen there.
let previewing = Promise.resolve();
ui.run.addEventListener('click', () => engine.ready.then(() => previewing).then(() => start(ui.file.files[0])));
ui.file.addEventListener('change', () => {
  if (ui.file.files[0]) previewing = engine.ready.then(() => preview(ui.file.files[0])).catch(() => {});
});
ui.entry.addEventListener('change', () => {
  if (ui.file.files[0]) previewing = preview(ui.file.files[0]).catch(() => {});
});
ui.example.addEventListener('click', () => engine.ready.then(runExample));
ui.simulate.addEventListener('click', () => engine.ready.then(runSimulation));
ui.cancel.addEventListener('click', cancel);
ui.exportCsv.addEventListener('click', exportCsv);
ui.exportEvents.addEventListener('click', exportEvents);
ui.exportCi.addEventListener('click', exportCi);
ui.exportCoeffs.addEventListener('click', exportCoefficients);
ui.exportOverall.addEventListener('click', exportOverall);
// The unit and the fit range change only what is shown: redrawn, not recomputed.
for (const field of [ui.unit, ui.fitLo, ui.fitHi]) {
  field.addEventListener('change', () => {
    clearFieldMarks();
    if (run) drawAll(run);
  });
}
ui.fitRangeReset.addEventListener('click', () => {
  ui.fitLo.value = '';
  ui.fitHi.value = '';
  clearFieldMarks();
  if (run) drawAll(run);
});
// Dragging across the ADEV plot sets the fit's τ range.
function adevTauAt(event) {
  const f = adevShown;
  if (!f) return null;
  const [px] = canvasPoint(ui.adev, event, f.scale);
  if (px < f.x || px > f.x + f.width) return null;
  return Math.exp(Math.log(f.tauLo) + ((px - f.x) / f.width) * (Math.log(f.tauHi) - Math.log(f.tauLo)));
}
let fitDragFrom = null;
ui.adev.addEventListener('mousedown', (e) => {
  fitDragFrom = adevTauAt(e);
});
ui.adev.addEventListener('mouseup', (e) => {
  const to = adevTauAt(e);
  // A click is not a range: at least 2 % of the axis.
  if (run && fitDragFrom && to && Math.abs(Math.log(to / fitDragFrom)) > 0.02 * Math.log(adevShown.tauHi / adevShown.tauLo)) {
    ui.fitLo.value = Math.min(fitDragFrom, to).toPrecision(3);
    ui.fitHi.value = Math.max(fitDragFrom, to).toPrecision(3);
    clearFieldMarks();
    drawAll(run);
  }
  fitDragFrom = null;
});
ui.exportJson.addEventListener('click', exportJson);
ui.exportSettings.addEventListener('click', exportSettings);
ui.settingsInput.addEventListener('change', async () => {
  const file = ui.settingsInput.files[0];
  if (!file) return;
  try {
    applySettings(parseSettings(await file.text()));
    ui.error.textContent = '';
    setState(ui.status.dataset.state === 'running' ? 'running' : 'idle', `Settings loaded from ${file.name}.`);
  } catch (e) {
    fail(e.message);
  }
  ui.settingsInput.value = '';
});
for (const b of document.querySelectorAll('button.example')) b.addEventListener('click', () => engine.ready.then(() => runPaperExample(b.dataset.signal)));
for (const b of document.querySelectorAll('button.png[data-canvas]')) b.addEventListener('click', () => exportPng($(b.dataset.canvas)));
ui.plotSurface.addEventListener('mousemove', showReadout);
let turning = null;
ui.surface3d.addEventListener('mousedown', (e) => {
  turning = [e.clientX, e.clientY];
});
window.addEventListener('mousemove', (e) => {
  if (!turning) return;
  turn3d((e.clientX - turning[0]) * 0.01, (e.clientY - turning[1]) * 0.01);
  turning = [e.clientX, e.clientY];
});
window.addEventListener('mouseup', () => {
  turning = null;
});
ui.surface3d.addEventListener('keydown', (e) => {
  const turns = { ArrowLeft: [-0.1, 0], ArrowRight: [0.1, 0], ArrowUp: [0, -0.1], ArrowDown: [0, 0.1] };
  if (!turns[e.key]) return;
  e.preventDefault();
  turn3d(...turns[e.key]);
});
// Dragging across the surface zooms both time plots to that stretch; "Whole record" (or a double click) undoes it.
let dragFrom = null;
ui.plotSurface.addEventListener('mousedown', (e) => {
  dragFrom = surfaceAt(pointOnSurface(e));
});
ui.plotSurface.addEventListener('mouseup', (e) => {
  const to = surfaceAt(pointOnSurface(e));
  if (run && dragFrom && to && Math.abs(to.t - dragFrom.t) > 0) {
    const f = surfaceShown.frame;
    // A click is not a zoom: at least 1 % of the width.
    if (Math.abs(to.t - dragFrom.t) > 0.01 * (f.t1 - f.t0)) zoomTo(run, [Math.min(dragFrom.t, to.t), Math.max(dragFrom.t, to.t)]);
  }
  dragFrom = null;
});
ui.plotSurface.addEventListener('dblclick', () => run && zoomTo(run, null));
// The same from the keyboard: + and − halve and double the span shown, ← → move it by a quarter, 0 shows all.
ui.plotSurface.addEventListener('keydown', (e) => {
  const f = surfaceShown && surfaceShown.frame;
  if (!run || !f) return;
  const [from, to] = run.view || [f.t0, f.t1];
  const [mid, half] = [(from + to) / 2, (to - from) / 2];
  const views = {
    '+': [mid - half / 2, mid + half / 2], '=': [mid - half / 2, mid + half / 2], '-': [mid - 2 * half, mid + 2 * half],
    ArrowLeft: [from - half / 2, to - half / 2], ArrowRight: [from + half / 2, to + half / 2], 0: null,
  };
  if (!(e.key in views)) return;
  e.preventDefault();
  zoomTo(run, views[e.key]);
});
ui.zoomReset.addEventListener('click', () => run && zoomTo(run, null));
// A recording dropped anywhere on the page is analysed with the current options.
document.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('dropping');
});
document.addEventListener('dragleave', () => document.body.classList.remove('dropping'));
document.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('dropping');
  const file = e.dataTransfer && e.dataTransfer.files[0];
  if (file) {
    engine.ready.then(async () => {
      await preview(file);
      start(file);
    });
  }
});
ui.surface.addEventListener('change', () => {
  if (run) drawAll(run);
});
ui.channel.addEventListener('change', () => {
  if (run) drawAll(run);
  setState(ui.status.dataset.state, ui.status.textContent);
});
sizeForDevice();
// A move to a screen of another pixel ratio (or a browser zoom) resizes the backing stores and redraws.
function watchRatio() {
  matchMedia(`(resolution: ${window.devicePixelRatio}dppx)`).addEventListener('change', () => {
    sizeForDevice();
    if (run) drawAll(run);
    watchRatio();
  }, { once: true });
}
watchRatio();
setState('idle', ui.status.textContent);
ui.run.disabled = true;
ui.example.disabled = true;
ui.simulate.disabled = true;
// The first drawing of each kind compiles its code and loads fonts (tens of ms): paid once at load, on a canvas
// that is never shown, so that no task of a run does.
function warmUpDrawing() {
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

engine.ready = loadEngine().then(
  () => {
    warmUpDrawing();
    ui.run.disabled = false;
    ui.example.disabled = false;
    ui.simulate.disabled = false;
    drawAll(newRun(null, null));
  },
  (e) => fail(`The engine could not start: ${e.message}`),
);
ui.taus.addEventListener('change', () => {
  ui.mList.disabled = ui.taus.value !== 'list';
  if (!ui.mList.disabled) ui.mList.focus();
});

// Served over http(s), the page installs as an app that works offline (sw.js); from disk it needs nothing.
if (location.protocol.startsWith('http') && 'serviceWorker' in navigator) {
  navigator.serviceWorker.register('sw.js').catch((e) => console.warn(`offline install unavailable: ${e.message}`));
}
