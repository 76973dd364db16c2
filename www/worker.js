// Engine worker: streams the chosen File in chunks through Reader → Davar (+ AllanStream for the whole record)
// and posts results as they complete. Loaded from a Blob URL after the no-modules wasm glue (wasm_bindgen).
'use strict';

const CHUNK_BYTES = 4 << 20;
const SLICE_SAMPLES = 1 << 16;
const OVERALL_EVERY_MS = 300;
// Largest m of the whole-record curve: its ring holds 2·m samples (about 24 MiB here).
const OVERALL_MAX_M = 1 << 20;

function transferables(obj) {
  return Object.values(obj).filter((v) => ArrayBuffer.isView(v)).map((v) => v.buffer);
}

function post(type, payload = {}) {
  self.postMessage({ type, ...payload }, transferables(payload));
}

async function analyse({ wasm, file, options }) {
  wasm_bindgen.initSync({ module: wasm });
  const column = /^\d+$/.test(options.column.trim()) ? Number(options.column) : options.column.trim();
  const reader = new wasm_bindgen.Reader({ column });
  const davar = new wasm_bindgen.Davar({
    tau0: options.tau0, window: options.window, step: options.step, taus: options.taus, gaps: options.gaps,
  });
  const overallMaxM = Math.max(1, Math.min(OVERALL_MAX_M, Math.floor(file.size / 4)));
  const overall = new wasm_bindgen.AllanStream({ tau0: options.tau0, maxM: overallMaxM, gaps: options.gaps });
  post(MSG.META, { m: davar.m, tau: davar.tau, window: options.window });

  let samples = 0;
  let lastOverall = 0;
  // Engine work is fed in slices so that progress (and windows) flow even when a chunk is expensive.
  const feed = (rate, bytesBefore, bytesAfter) => {
    let at = 0;
    do {
      const slice = rate.subarray(at, at + SLICE_SAMPLES);
      at += slice.length;
      samples += slice.length;
      davar.push(slice);
      overall.push(slice);
      const windows = davar.take();
      if (windows.count > 0) post(MSG.WINDOWS, windows);
      const done = rate.length ? at / rate.length : 1;
      post(MSG.PROGRESS, { bytes: bytesBefore + done * (bytesAfter - bytesBefore), total: file.size, samples });
      if (Date.now() - lastOverall > OVERALL_EVERY_MS) {
        post(MSG.OVERALL, overall.result());
        lastOverall = Date.now();
      }
    } while (at < rate.length);
  };
  for (let offset = 0; offset < file.size; offset += CHUNK_BYTES) {
    const end = Math.min(offset + CHUNK_BYTES, file.size);
    const bytes = new Uint8Array(await file.slice(offset, end).arrayBuffer());
    feed(reader.push(bytes), offset, end);
  }
  feed(reader.finish(), file.size, file.size);
  const windows = davar.finish();
  if (windows.count > 0) post(MSG.WINDOWS, windows);
  post(MSG.OVERALL, overall.result());
  const report = reader.report();
  if (samples < options.window) {
    report.warnings.push(`the recording has ${samples} samples, fewer than one window of ${options.window}: no DAVAR window`);
  }
  post(MSG.DONE, { report, samples });
}

self.onmessage = (event) => {
  if (event.data.type !== MSG.START) return;
  analyse(event.data).catch((e) => post(MSG.ERROR, { message: e && e.message ? e.message : String(e) }));
};
