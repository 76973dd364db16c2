// The whole analysis the page shows (DAVAR windows with their IEEE-952 fits, the whole-record curve, lost data and
// episodes) of the 288 M-sample record through the npm package's Node helper (`davar/stream`, pkg/npm), in one
// thread and then split across worker threads (default one per core); checks that both give the same windows and
// curve. Prints one JSON line. Usage: node benches/analyse-node.mjs <file.f32> [workers]
import { availableParallelism } from 'node:os';
import { analyse } from '../pkg/npm/stream-node.js';
import { streamSettings } from './settings.mjs';

const path = process.argv[2];
const threads = Number(process.argv[3] || Math.max(2, availableParallelism()));
const options = { ...streamSettings, format: 'f32le' };

async function run(workers) {
  const started = performance.now();
  let windows = 0;
  let last = null;
  let overall = null;
  let peakWasmBytes = 0;
  for await (const e of analyse(path, options, { workers })) {
    if (e.type === 'windows') {
      windows += e.count;
      last = Array.from(e.avar.subarray(e.avar.length - options.taus.length));
    }
    if (e.type === 'overall') overall = Array.from(e.result.adev);
    if (e.wasmBytes) peakWasmBytes = Math.max(peakWasmBytes, e.wasmBytes);
  }
  return { seconds: (performance.now() - started) / 1000, windows, last, overall, peakWasmBytes };
}

const one = await run(1);
const two = await run(threads);
const same = JSON.stringify([one.last, one.overall, one.windows]) === JSON.stringify([two.last, two.overall, two.windows]);
console.log(JSON.stringify({
  windows: two.windows, same, oneWorker: { seconds: one.seconds, peakWasmBytes: one.peakWasmBytes },
  workers: { count: threads, seconds: two.seconds, peakWasmBytes: two.peakWasmBytes },
}));
