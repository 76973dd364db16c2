// Module worker of the browser streaming helper: the web build of the engine and the page's analysis code.
import init, * as api from './web/davar.js';
import { analyseRecording, blobSource, pause, post, MSG } from './analysis.js';

const ready = init();

self.onmessage = async ({ data: { source, options } }) => {
  try {
    await ready;
    (await analyseRecording(api, blobSource(source), options, post, pause)).free();
  } catch (e) {
    const panic = e instanceof WebAssembly.RuntimeError ? api.lastPanic() : '';
    post(MSG.ERROR, { message: panic || (e && e.message) || String(e) });
  }
};
