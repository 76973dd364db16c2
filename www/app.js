// Main thread: options, the engine worker's lifecycle, drawing (wasm + plotters on canvas) and export.
'use strict';

const $ = (id) => document.getElementById(id);
const ui = {
  file: $('file-input'), tau0: $('opt-tau0'), window: $('opt-window'), step: $('opt-step'), taus: $('opt-taus'),
  gaps: $('opt-gaps'), column: $('opt-column'), run: $('run'), cancel: $('cancel'), exportCsv: $('export-csv'),
  progress: $('progress'), status: $('status'), error: $('error'),
  adev: $('plot-adev'), surface: $('plot-surface'), coeffs: $('plot-coeffs'),
};

const engine = { ready: null, wasmBytes: null, workerUrl: null };
let run = null; // the analysis in progress or last finished

function setState(state, text) {
  ui.status.dataset.state = state;
  ui.status.textContent = text;
  const running = state === 'running';
  ui.run.disabled = running;
  ui.cancel.disabled = !running;
  ui.exportCsv.disabled = !(run && run.count > 0 && !running);
}

function fail(message) {
  ui.error.textContent = message;
  setState('error', 'Stopped: see the message below.');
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
  await wasm_bindgen({ module_or_path: engine.wasmBytes });
}

function readOptions() {
  const number = (input, name, integer) => {
    const v = Number(input.value);
    if (input.value.trim() === '' || !Number.isFinite(v) || (integer && !Number.isInteger(v))) {
      throw new Error(`option ${name}: "${input.value}" is not ${integer ? 'a whole number' : 'a number'}`);
    }
    return v;
  };
  return {
    tau0: number(ui.tau0, 'τ0', false),
    window: number(ui.window, 'window', true),
    step: number(ui.step, 'step', true),
    taus: ui.taus.value,
    gaps: ui.gaps.value,
    column: ui.column.value || '0',
  };
}

/** Results of one run, grown as windows arrive. */
function newRun(file, options) {
  return {
    file, options, worker: null, m: null, tau: null, count: 0,
    k: [], tCentre: [], avar: [], termsValid: [], overall: null, drawPending: false,
  };
}

function start() {
  ui.error.textContent = '';
  const file = ui.file.files[0];
  if (!file) return fail('Choose a recording file first.');
  let options;
  try {
    options = readOptions();
  } catch (e) {
    return fail(e.message);
  }
  if (run && run.worker) run.worker.terminate();
  run = newRun(file, options);
  const current = run;
  setState('running', `Reading ${file.name}…`);
  ui.progress.value = 0;
  drawAll(current);
  const worker = new Worker(engine.workerUrl);
  current.worker = worker;
  worker.onmessage = (event) => {
    if (run !== current) return;
    onWorkerMessage(current, event.data);
  };
  worker.onerror = (event) => {
    if (run !== current) return;
    event.preventDefault();
    finishWorker(current);
    fail(`The engine stopped unexpectedly: ${event.message || 'unknown error'}`);
  };
  worker.postMessage({ type: MSG.START, wasm: engine.wasmBytes.slice().buffer, file, options });
}

function finishWorker(current) {
  if (current.worker) current.worker.terminate();
  current.worker = null;
}

function onWorkerMessage(current, msg) {
  switch (msg.type) {
    case MSG.META:
      current.m = msg.m;
      current.tau = msg.tau;
      break;
    case MSG.WINDOWS:
      current.k.push(msg.k);
      current.tCentre.push(msg.tCentre);
      current.avar.push(msg.avar);
      current.termsValid.push(msg.termsValid);
      current.count += msg.k.length;
      scheduleDraw(current);
      break;
    case MSG.OVERALL:
      current.overall = msg;
      scheduleDraw(current);
      break;
    case MSG.PROGRESS:
      ui.progress.value = msg.total > 0 ? msg.bytes / msg.total : 1;
      ui.status.textContent = `Reading ${current.file.name}: ${(100 * ui.progress.value).toFixed(0)} %, ${msg.samples.toLocaleString()} samples, ${current.count.toLocaleString()} windows`;
      break;
    case MSG.DONE: {
      finishWorker(current);
      ui.progress.value = 1;
      drawAll(current);
      const r = msg.report;
      const notes = [`${msg.samples.toLocaleString()} samples`, `${current.count.toLocaleString()} windows`];
      if (r.unreadable > 0) notes.push(`${r.unreadable.toLocaleString()} unreadable (treated as missing)`);
      setState('done', `Done: ${notes.join(', ')}.`);
      if (r.warnings.length) ui.error.textContent = r.warnings.join('\n');
      break;
    }
    case MSG.ERROR:
      finishWorker(current);
      fail(msg.message);
      break;
  }
}

function cancel() {
  if (!run || !run.worker) return;
  finishWorker(run);
  setState('cancelled', `Cancelled; ${run.count.toLocaleString()} windows had been computed.`);
}

function concat(parts, Type) {
  const out = new Type(parts.reduce((n, p) => n + p.length, 0));
  let offset = 0;
  for (const p of parts) {
    out.set(p, offset);
    offset += p.length;
  }
  return out;
}

/** Merges the received chunks into single arrays (once per draw or export). */
function windowsOf(current) {
  for (const [key, Type] of [['k', Uint32Array], ['tCentre', Float64Array], ['avar', Float64Array], ['termsValid', Uint32Array]]) {
    if (current[key].length !== 1) current[key] = [concat(current[key], Type)];
  }
  return { k: current.k[0], tCentre: current.tCentre[0], avar: current.avar[0], termsValid: current.termsValid[0] };
}

function scheduleDraw(current) {
  if (current.drawPending) return;
  current.drawPending = true;
  requestAnimationFrame(() => {
    current.drawPending = false;
    if (run === current) drawAll(current);
  });
}

function drawAll(current) {
  try {
    const o = current.overall;
    const none = new Float64Array(0);
    wasm_bindgen.drawAdev(ui.adev, o ? o.tau : none, o ? o.adev : none, o ? o.adevLo : none, o ? o.adevHi : none, 'σ(τ)');
    const w = windowsOf(current);
    const adev = w.avar.map(Math.sqrt);
    const tau = current.tau || none;
    wasm_bindgen.drawHeatmap(ui.surface, w.tCentre, tau, adev);
    wasm_bindgen.drawSlices(ui.coeffs, w.tCentre, tau, adev);
  } catch (e) {
    fail(`Drawing failed: ${e.message}`);
  }
}

const CSV_HEADER = 'window,t_centre_s,m,tau_s,avar,adev,terms_valid,terms_total';

function davarCsv(current) {
  const w = windowsOf(current);
  const { m, tau } = current;
  const lines = [CSV_HEADER];
  for (let i = 0; i < w.k.length; i++) {
    for (let j = 0; j < m.length; j++) {
      const cell = i * m.length + j;
      const avar = w.avar[cell];
      lines.push(`${w.k[i]},${w.tCentre[i]},${m[j]},${tau[j]},${avar},${Math.sqrt(avar)},${w.termsValid[cell]},${current.options.window - 2 * m[j] + 1}`);
    }
  }
  return lines.join('\n') + '\n';
}

function exportCsv() {
  if (!run || run.count === 0) return;
  const url = URL.createObjectURL(new Blob([davarCsv(run)], { type: 'text/csv' }));
  const a = document.createElement('a');
  a.href = url;
  a.download = `${run.file.name.replace(/\.[^.]*$/, '')}-davar.csv`;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

ui.run.addEventListener('click', () => engine.ready.then(start));
ui.cancel.addEventListener('click', cancel);
ui.exportCsv.addEventListener('click', exportCsv);
setState('idle', ui.status.textContent);
ui.run.disabled = true;
engine.ready = loadEngine().then(
  () => { ui.run.disabled = false; drawAll(newRun(null, null)); },
  (e) => fail(`The engine could not start: ${e.message}`),
);
