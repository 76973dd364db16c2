// Engine worker: streams the chosen File in chunks through Reader → one Davar (+ AllanStream for the whole
// record) per chosen column, and posts results as they complete. Loaded from a Blob URL after the no-modules
// wasm glue (wasm_bindgen).
'use strict';

// Files are read 4 MiB at a time and decoded 1 MiB at a time, which keeps the decoder's input and output in cache.
const CHUNK_BYTES = 4 << 20;
const DECODE_BYTES = 1 << 20;
const SLICE_RECORDS = 1 << 16;
const OVERALL_EVERY_MS = 300;
// Largest m of the whole-record curve: it holds 2·m samples (about 16 MiB a channel here).
const OVERALL_MAX_M = 1 << 20;

function transferables(obj) {
  return Object.values(obj).filter((v) => ArrayBuffer.isView(v)).map((v) => v.buffer);
}

// Long analyses hand the event loop back every YIELD_EVERY_MS, so that messages (a debug panic, or anything
// else the page sends) are handled promptly; a MessageChannel round trip is not clamped like setTimeout.
const YIELD_EVERY_MS = 50;
const yieldChannel = new MessageChannel();
const yieldQueue = [];
yieldChannel.port1.onmessage = () => yieldQueue.shift()();
let lastYield = 0;
function breathe() {
  if (performance.now() - lastYield < YIELD_EVERY_MS) return null;
  lastYield = performance.now();
  return new Promise((resolve) => {
    yieldQueue.push(resolve);
    yieldChannel.port2.postMessage(null);
  });
}

function post(type, payload = {}) {
  self.postMessage({ type, ...payload }, transferables(payload));
}

/** Channel c of interleaved records. */
function channelOf(records, width, c) {
  if (width === 1) return records;
  const out = new Float64Array(records.length / width);
  for (let i = 0; i < out.length; i++) out[i] = records[i * width + c];
  return out;
}

async function analyse({ wasm, file, options }) {
  wasm_bindgen.initSync({ module: wasm });
  const width = options.columns.length;
  const readerOptions = { format: options.format, channels: options.channels, column: options.columns };
  if (options.timeColumn !== null) readerOptions.timeColumn = options.timeColumn;
  const reader = new wasm_bindgen.Reader(readerOptions);
  let engines = null;
  let samples = 0;
  let lastOverall = 0;

  // Engines start with the first samples: with a time column, τ0 is only known once the reader has seen it.
  const startEngines = () => {
    const inferred = options.timeColumn === null ? undefined : reader.report().tau0;
    const tau0 = inferred === undefined ? options.tau0 : inferred;
    const settings = { tau0, window: options.window, step: options.step, taus: options.taus, gaps: options.gaps };
    const maxM = Math.max(1, Math.min(OVERALL_MAX_M, Math.floor(file.size / 4 / width)));
    engines = options.columns.map(() => ({
      tau0,
      davar: new wasm_bindgen.Davar(settings),
      overall: new wasm_bindgen.AllanStream({ tau0, maxM, gaps: options.gaps }),
      gaps: new wasm_bindgen.GapFinder(),
    }));
    const names = reader.report().columns;
    const channels = options.columns.map((c) => (typeof c === 'number' && names ? names[c] : String(c)));
    post(MSG.META, {
      channels, m: engines[0].davar.m, tau: engines[0].davar.tau, tau0,
      tau0Source: inferred === undefined ? 'option' : 'time column',
    });
  };

  // New windows go out with their IEEE-952 fit, computed here rather than on the page's thread.
  const sendWindows = (channel, windows) => {
    if (windows.count === 0) return;
    const { m, tau } = engines[channel].davar;
    const fit = wasm_bindgen.fitWindows(tau, m, windows.avar, windows.termsValid);
    post(MSG.WINDOWS, { channel, ...windows, coefficients: fit.coefficients, errors: fit.errors });
  };

  const sendOverall = () => {
    engines.forEach((e, channel) => post(MSG.OVERALL, { channel, result: e.overall.result() }));
    lastOverall = Date.now();
  };

  // Engine work is fed in slices so that progress (and windows) flow even when a chunk is expensive.
  const feed = async (records, bytesBefore, bytesAfter) => {
    if (records.length === 0 && !engines) return;
    if (!engines) startEngines();
    let at = 0;
    do {
      const slice = records.subarray(at, at + SLICE_RECORDS * width);
      at += slice.length;
      samples += slice.length / width;
      engines.forEach((e, channel) => {
        const rate = channelOf(slice, width, channel);
        e.davar.push(rate);
        e.overall.push(rate);
        e.gaps.push(rate);
        sendWindows(channel, e.davar.take());
      });
      const done = records.length ? at / records.length : 1;
      post(MSG.PROGRESS, {
        bytes: bytesBefore + done * (bytesAfter - bytesBefore), total: file.size, samples,
        wasmBytes: wasm_bindgen.wasmMemoryBytes(),
      });
      if (Date.now() - lastOverall > OVERALL_EVERY_MS) sendOverall();
      await breathe();
    } while (at < records.length);
  };

  for (let offset = 0; offset < file.size; offset += CHUNK_BYTES) {
    const end = Math.min(offset + CHUNK_BYTES, file.size);
    const bytes = new Uint8Array(await file.slice(offset, end).arrayBuffer());
    for (let at = 0; at < bytes.length; at += DECODE_BYTES) {
      const part = bytes.subarray(at, at + DECODE_BYTES);
      await feed(reader.push(part), offset + at, offset + at + part.length);
    }
  }
  await feed(reader.finish(), file.size, file.size);
  if (!engines) throw new Error(`${file.name} holds no samples`);
  engines.forEach((e, channel) => sendWindows(channel, e.davar.finish()));
  sendOverall();
  const report = reader.report();
  if (samples < options.window) {
    report.warnings.unshift(`the recording has ${samples} samples, fewer than one window of ${options.window}: no DAVAR window`);
  }
  const lost = engines.map((e) => e.gaps.events(e.tau0));
  post(MSG.DONE, { report, samples, lost, wasmBytes: wasm_bindgen.wasmMemoryBytes() });
}

/** An error for the page: a Rust panic (a wasm trap) is reported with the panic's own message. */
function describe(e) {
  if (e instanceof WebAssembly.RuntimeError) {
    const panic = wasm_bindgen.lastPanic();
    return `${panic || `the engine trapped: ${e.message}`} (the engine has been restarted; please report this)`;
  }
  return e && e.message ? e.message : String(e);
}

let failed = false;
function fail(e) {
  if (failed) return;
  failed = true;
  post(MSG.ERROR, { message: describe(e) });
}

self.onmessage = (event) => {
  switch (event.data.type) {
    case MSG.START:
      analyse(event.data).catch(fail);
      break;
    case MSG.DEBUG_PANIC:
      try {
        wasm_bindgen.debugPanic();
      } catch (e) {
        fail(e);
      }
      break;
  }
};
