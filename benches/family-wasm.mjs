// The estimator family of stability() in wasm under Node, on the phase records benches/allantools_family.py
// times AllanTools on (written here to target/bench/family-*.f64): each estimator at octave τ, best of two runs.
// Prints one JSON line. Build first: make npm (pkg/node; make bench does).
import { createRequire } from 'node:module';
import { writeFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
const require = createRequire(import.meta.url);
const davar = require('../pkg/node/davar.js');

const DIR = process.argv[2] || 'target/bench';
mkdirSync(DIR, { recursive: true });
// Every estimator on 100,000 points; those AllanTools computes in O(N·m) per τ (the modified totals, Thêo1) also on
// the 10,000 it is timed on.
export const FAMILY = [
  ['adev', 100_000], ['oadev', 100_000], ['mdev', 100_000], ['tdev', 100_000], ['hdev', 100_000], ['ohdev', 100_000],
  ['totdev', 100_000], ['tierms', 100_000], ['mtie', 100_000],
  ['mtotdev', 10_000], ['ttotdev', 10_000], ['htotdev', 10_000], ['theo1', 10_000],
  ['mtotdev', 100_000], ['ttotdev', 100_000], ['htotdev', 100_000], ['theo1', 100_000],
];

/** A phase record of white plus random-walk frequency noise, seeded. */
function phase(points) {
  let seed = 12345;
  const uniform = () => { seed = (seed * 48271) % 2147483647; return seed / 2147483647; };
  const gauss = () => Math.sqrt(-2 * Math.log(uniform() + 1e-300)) * Math.cos(2 * Math.PI * uniform());
  const x = new Float64Array(points);
  let walk = 0;
  for (let i = 1; i < points; i++) {
    walk += 1e-3 * gauss();
    x[i] = x[i - 1] + gauss() + walk;
  }
  return x;
}

const records = {};
for (const points of new Set(FAMILY.map(([, n]) => n))) {
  records[points] = phase(points);
  writeFileSync(join(DIR, `family-${points}.f64`), new Uint8Array(records[points].buffer));
}
// With intervals (noise identification and EDF at every τ, which AllanTools does not do) and without.
const time = (estimator, points, ci) => {
  let best = Infinity;
  let rows = 0;
  for (let round = 0; round < 2; round++) {
    const t = performance.now();
    const r = davar.stability(records[points], { tau0: 1, estimator, input: 'phase', taus: 'octave', ci });
    best = Math.min(best, (performance.now() - t) / 1000);
    rows = r.m.length;
  }
  return { best, rows };
};
const results = [];
for (const [estimator, points] of FAMILY) {
  const bare = time(estimator, points, false);
  const withCi = time(estimator, points, true);
  results.push({ estimator, points, rows: bare.rows, seconds: bare.best, secondsWithIntervals: withCi.best });
}
console.log(JSON.stringify({ family: results }));
