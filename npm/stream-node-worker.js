// worker_threads worker of the Node streaming helper: one part of a file's analysis (stream-node.js starts one per
// part), with the same analysis code as the davar page's workers.
import { createRequire } from 'node:module';
import { parentPort, workerData } from 'node:worker_threads';
import { analyseRecording, transferables } from './analysis.js';
import { pathSource } from './stream-node.js';

const api = createRequire(import.meta.url)('./node/davar.js');
const pause = () => new Promise((resolve) => setImmediate(resolve));

(async () => {
  const source = await pathSource(workerData.path);
  try {
    const emit = (type, payload) => parentPort.postMessage({ type, ...payload }, transferables(payload));
    (await analyseRecording(api, source, workerData.options, emit, pause)).free();
  } finally {
    await source.close();
  }
})().catch((e) => {
  const panic = e instanceof WebAssembly.RuntimeError ? api.lastPanic() : '';
  parentPort.postMessage({ type: 'error', message: panic || (e && e.message) || String(e) });
});
