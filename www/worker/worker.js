// Engine worker: runs analyseRecording (recording.js) on the File the page sends, posts its results and answers
// the page's calls (CALLS: the finished run's fits over another τ range, interval surfaces, previews, examples).
// The entry module of the worker's bundle (scripts/build-dist.mjs), which the page starts from a Blob URL after the
// no-modules wasm glue (wasm_bindgen). Where the browser refuses this worker the File (WebKit from disk), the page
// reads it and sends the bytes.

import { MSG } from '../shared/messages.js';
import { analyseRecording, blobSource, pause, post, transferables } from './recording.js';

// The analysis of the last run, kept to answer for its results (fits over another τ range).
let analysis = null;

async function analyse({ file, options }) {
  analysis?.free();
  analysis = null;
  analysis = await analyseRecording(wasm_bindgen, blobSource(file, pageReader()), options, post, pause);
}

// Reader options of a preview, and how many of its first lines or samples it shows.
const PREVIEW_LINES = 8;

/**
 * What the reader makes of a file's first bytes: its report, the first few samples and, for text, the first lines
 * (unwrapped from gzip or zip); `error`, where the reader refused them, with what it had seen up to there.
 */
function preview(bytes, options, limit) {
  const reader = new wasm_bindgen.Reader(options);
  try {
    let samples = new Float64Array(0);
    let error = null;
    try {
      samples = reader.push(bytes);
    } catch (e) {
      error = describe(e);
    }
    const report = reader.report();
    let lines = null;
    if (['text', 'las', ''].includes(report.format)) {
      const plain = report.container ? wasm_bindgen.plainHead(bytes, options.entry, limit) : bytes;
      lines = new TextDecoder().decode(plain).split(/\r?\n/).slice(0, PREVIEW_LINES);
    }
    return { report, samples: samples.subarray(0, PREVIEW_LINES), lines, error };
  } finally {
    reader.free();
  }
}

// What the page may ask of this worker: the last run's results, and the engine's stateless helpers.
const CALLS = {
  noiseFit: (...args) => ran().noiseFit(...args),
  stability: (...args) => ran().stability(...args),
  davarIntervals: (...args) => wasm_bindgen.davarIntervals(...args),
  preview,
  zipEntries: (...args) => wasm_bindgen.zipEntries(...args),
  recordingTopics: (...args) => wasm_bindgen.recordingTopics(...args),
  guessUnits: (...args) => wasm_bindgen.guessUnits(...args),
  temperatureEffect: (...args) => wasm_bindgen.temperatureEffect(...args),
  temperatureBins: (...args) => wasm_bindgen.temperatureBins(...args),
  psdToDeviation: (...args) => wasm_bindgen.psdToDeviation(...args),
  noiseParameters: (...args) => wasm_bindgen.noiseParameters(...args),
  datasheetTerms: (...args) => wasm_bindgen.datasheetTerms(...args),
  paperSignalText: (...args) => wasm_bindgen.paperSignalText(...args),
  simulateGyroText: (...args) => wasm_bindgen.simulateGyroText(...args),
  fogExample: (...args) => wasm_bindgen.fogExample(...args),
};

function ran() {
  if (!analysis) throw new Error('no finished analysis in this worker');
  return analysis;
}

/** Answers a CALL: its value, or the error's message; typed arrays are moved, not copied. */
function answer({ id, method, args }) {
  try {
    if (!Object.hasOwn(CALLS, method)) throw new Error(`unknown call ${method}`);
    const value = CALLS[method](...args);
    const moved = ArrayBuffer.isView(value) ? [value.buffer] : value && typeof value === 'object' ? transferables(value) : [];
    self.postMessage({ type: MSG.ANSWER, id, value }, moved);
  } catch (e) {
    self.postMessage({ type: MSG.ANSWER, id, error: describe(e) });
    // After a trap this instance is unusable: the page starts another.
    if (e instanceof WebAssembly.RuntimeError) fail(e);
  }
}

/**
 * Reads through the page (READ, answered by BYTES with the bytes transferred); the analysis asks for the next piece
 * before it works on the last, so the page's reading overlaps the engine's work.
 */
function pageReader() {
  return (start, end) => {
    const id = nextRead++;
    const answer = new Promise((resolve, reject) => pendingReads.set(id, { resolve, reject }));
    post(MSG.READ, { id, start, end });
    return answer;
  };
}
let nextRead = 0;
const pendingReads = new Map();

function receiveBytes({ id, bytes, error }) {
  const pending = pendingReads.get(id);
  pendingReads.delete(id);
  if (error) pending.reject(Object.assign(new Error(error), { name: error }));
  else pending.resolve(new Uint8Array(bytes));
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
    case MSG.INIT:
      wasm_bindgen.initSync({ module: event.data.wasm });
      break;
    case MSG.CALL:
      answer(event.data);
      break;
    case MSG.START:
      analyse(event.data).catch(fail);
      break;
    case MSG.BYTES:
      receiveBytes(event.data);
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
