// What the whole-record curve costs beside the DAVAR when it takes its short τ from the DAVAR's sums: the long
// record through one Analysis (wasm in Node, one thread) on the page's default octave grid, with the windows part
// alone, the overall part alone, and both, in one run. Prints one JSON line of seconds and the curve's τ summed
// from the DAVAR. Usage: node benches/curve-sharing.mjs <file.f32>
import { createRequire } from 'node:module';
import { openSync, readSync, closeSync, fstatSync } from 'node:fs';
import { streamSettings } from './settings.mjs';

const require = createRequire(import.meta.url);
const davar = require('../pkg/node/davar.js');
const CHUNK_BYTES = 4 << 20;

const path = process.argv[2];
const size = fstatSync(openSync(path, 'r')).size;
const options = { ...streamSettings, taus: 'octave', format: 'f32le', sizeBytes: size };

function run(parts) {
  const analysis = new davar.Analysis({ ...options, parts });
  const fd = openSync(path, 'r');
  const bytes = new Uint8Array(CHUNK_BYTES);
  const started = performance.now();
  for (let at = 0; at < size; at += CHUNK_BYTES) {
    const n = readSync(fd, bytes, 0, CHUNK_BYTES, at);
    analysis.push(bytes.subarray(0, n));
    while (analysis.work(1 << 16)) analysis.takeWindows(0);
  }
  analysis.finish();
  while (analysis.work(1 << 16)) analysis.takeWindows(0);
  analysis.takeWindows(0);
  const overall = parts.includes('overall') ? analysis.overall(0).result : null;
  const seconds = (performance.now() - started) / 1000;
  const shared = parts.includes('windows') ? analysis.recordSums(0).m.length : 0;
  closeSync(fd);
  analysis.free();
  return { seconds, overall, shared };
}

const windows = run(['windows']);
const overall = run(['overall']);
const both = run(['windows', 'overall']);
// The same curve either way, to rounding (its short τ summed by segment instead of term by term).
if (String(both.overall.m) !== String(overall.overall.m)) throw new Error('the curves have different τ');
const worst = Math.max(...Array.from(both.overall.avar, (v, i) => Math.abs(v / overall.overall.avar[i] - 1)));
console.log(JSON.stringify({
  samples: size / 4, window: options.window, step: options.step, curveTaus: both.overall.m.length,
  sharedTaus: both.shared,
  windowsSeconds: windows.seconds, overallSeconds: overall.seconds, bothSeconds: both.seconds,
  curveBesideDavarSeconds: both.seconds - windows.seconds, worstRelative: worst,
}));
