// Where the page's worker spends its time: the first 20 M samples of the long record through each engine the
// worker runs per slice of 65,536 samples (Davar, the whole-record AllanStream, GapFinder, the per-window noise
// fits), timed apart in wasm under Node. Prints one JSON line of seconds per part, scaled to the whole record.
import { createRequire } from 'node:module';
import { openSync, readSync, closeSync, fstatSync } from 'node:fs';
import { streamSettings } from './settings.mjs';
// The Analysis's limit of the whole-record curve (OVERALL_MAX_M in src/analysis.rs).
const OVERALL_MAX_M = 1 << 20;

const require = createRequire(import.meta.url);
const davar = require('../pkg/node/davar.js');
const SAMPLES = 20_000_000;

const fd = openSync(process.argv[2], 'r');
const recordSamples = fstatSync(fd).size / 4;
const bytes = new Uint8Array(SAMPLES * 4);
readSync(fd, bytes, 0, bytes.length, 0);
closeSync(fd);

const seconds = { read: 0, davar: 0, overall: 0, gaps: 0, fits: 0 };
const timed = (part, f) => {
  const t = performance.now();
  const r = f();
  seconds[part] += (performance.now() - t) / 1000;
  return r;
};
const reader = new davar.Reader({ format: 'f32le' });
const engine = new davar.Davar(streamSettings);
const overall = new davar.AllanStream({ tau0: streamSettings.tau0, maxM: OVERALL_MAX_M });
const gaps = new davar.GapFinder();
// One fitter for the run, as the page's worker makes it (its τ correlation computed once).
const fitter = new davar.WindowFitter(engine.tau, engine.m, streamSettings.window);
for (let at = 0; at < bytes.length; at += 1 << 20) {
  const rate = timed('read', () => reader.push(bytes.subarray(at, at + (1 << 20))));
  for (let s = 0; s < rate.length; s += 1 << 16) {
    const slice = rate.subarray(s, s + (1 << 16));
    const windows = timed('davar', () => { engine.push(slice); return engine.take(); });
    timed('overall', () => overall.push(slice));
    timed('gaps', () => gaps.push(slice));
    if (windows.count > 0) timed('fits', () => fitter.fit(windows.avar, windows.termsValid));
  }
}
const scale = recordSamples / SAMPLES;
console.log(JSON.stringify(Object.fromEntries(Object.entries(seconds).map(([k, v]) => [k, v * scale]))));
