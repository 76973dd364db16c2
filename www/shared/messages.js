// Message schema between the page (app.js) and the engine worker (worker.js); loaded by both. The npm package's
// helpers use it too.
// @ts-check
'use strict';
const MSG = Object.freeze({
  // page → worker
  INIT: 'init', // { wasm: ArrayBuffer }: first, before anything else
  START: 'start', // { file: File, options: { tau0, window, step, taus, gaps, format, channels, columns, timeColumn, input, entry?, estimator?, curves?: ('hvar' | 'mvar')[], parts?: ('windows' | 'overall')[] } }
  CALL: 'call', // { id, method, args }: one of the worker's CALLS (worker.js), answered by ANSWER
  DEBUG_PANIC: 'debug-panic', // {}: makes the engine panic, to exercise the panic path
  BYTES: 'bytes', // { id, bytes: ArrayBuffer } or { id, error: the DOMException's name }: the answer to a READ
  // worker → page
  META: 'meta', // (windows part) { channels: string[], m: Uint32Array, tau: Float64Array, tau0, tau0Source: 'option' | 'time column' }
  WINDOWS: 'windows', // (windows part) { channel, count, k, tCentre, avar, adev, termsValid, coefficients, errors: Float64Array (count × 5: Q…R) }
  OVERALL: 'overall', // (overall part) { channel, result: allan()-shaped result of everything read so far, extras: { hvar?, mvar?: the same for the further curves asked for }, fit: Analysis.noiseFit over every τ, in °/h }
  PROGRESS: 'progress', // { bytes, total, samples, wasmBytes }
  DONE: 'done', // { parts, report, samples, events: per channel { start, end, kind, strength } (the windows part's variance and drift episodes, the overall part's lost data), lost: the lost data alone ([] without the overall part), wasmBytes }
  ANSWER: 'answer', // { id, value } or { id, error }: the answer to a CALL
  ERROR: 'error', // { message }
  READ: 'read', // { id, start, end }: bytes start…end of the File, which this worker may not read itself
});
