// @ts-check
// Streams a large binary recording (f32 little-endian rate samples) from disk through davar in Node and prints the
// whole-record Allan deviation table and the IEEE-952 noise coefficients in gyro datasheet units.
// Usage: node node-stream.mjs <file.f32> <tau0 s> [window] [step]
import { analyse } from 'davar/stream';
import { fitNoise, gyroUnits } from 'davar';

const [path, tau0Text, windowText = '4000', stepText = '1000'] = process.argv.slice(2);
if (!path || !tau0Text) {
  console.error('usage: node node-stream.mjs <file.f32> <tau0 s> [window] [step]');
  process.exit(2);
}
const options = { tau0: Number(tau0Text), window: Number(windowText), step: Number(stepText), format: /** @type {const} */ ('f32le') };

/** @type {import('davar').AllanResult | null} */
let overall = null;
let windows = 0;
for await (const event of analyse(path, options)) {
  if (event.type === 'overall') overall = event.result;
  if (event.type === 'windows') windows += event.count;
  if (event.type === 'done') console.log(`${event.samples} samples, ${windows} DAVAR windows, ${event.report.unreadable} unreadable`);
}
if (!overall) throw new Error('no result');

console.log('tau_s        adev         adev_lo      adev_hi');
for (let i = 0; i < overall.tau.length; i++) {
  const cells = [overall.tau[i], overall.adev[i], overall.adevLo[i], overall.adevHi[i]];
  console.log(cells.map((v) => v.toExponential(4).padEnd(12)).join(' '));
}
const fit = fitNoise(overall.tau, overall.avar, { edf: overall.edf });
const units = gyroUnits(fit.Q, fit.N, fit.B, fit.K, fit.R);
console.log(`Q = ${fit.Q.toExponential(3)} ± ${fit.err.Q.toExponential(1)} (${units.Q_arcsec.toPrecision(3)} arcsec)`);
console.log(`N = ${fit.N.toExponential(3)} ± ${fit.err.N.toExponential(1)} (${units.N_deg_per_sqrt_h.toFixed(4)} °/√h)`);
console.log(`B = ${fit.B.toExponential(3)} ± ${fit.err.B.toExponential(1)} (${units.B_deg_per_h.toFixed(4)} °/h)`);
console.log(`K = ${fit.K.toExponential(3)} ± ${fit.err.K.toExponential(1)} (${units.K_deg_per_h_per_sqrt_h.toFixed(4)} °/h/√h)`);
console.log(`R = ${fit.R.toExponential(3)} ± ${fit.err.R.toExponential(1)} (${units.R_deg_per_h2.toFixed(4)} °/h²)`);
