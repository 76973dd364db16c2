// Message schema between the page (app.js) and the engine worker (worker.js); loaded by both.
'use strict';
const MSG = Object.freeze({
  // page → worker
  START: 'start', // { wasm: ArrayBuffer, file: File, options: { tau0, window, step, taus, gaps, column } }
  // worker → page
  META: 'meta', // { m: Uint32Array, tau: Float64Array, window }
  WINDOWS: 'windows', // { k: Uint32Array, tCentre: Float64Array, avar: Float64Array, termsValid: Uint32Array }
  OVERALL: 'overall', // allan()-shaped result of everything read so far
  PROGRESS: 'progress', // { bytes, total, samples }
  DONE: 'done', // { report, samples, windows }
  ERROR: 'error', // { message }
});
