// Engine worker: runs analyseRecording (analysis.js) on the File the page sends and posts its results. Loaded
// from a Blob URL after the no-modules wasm glue (wasm_bindgen), messages.js and analysis.js (whose worker helpers
// post, pause and blobSource it uses).
'use strict';

async function analyse({ wasm, file, options }) {
  wasm_bindgen.initSync({ module: wasm });
  await analyseRecording(wasm_bindgen, blobSource(file), options, post, pause);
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
