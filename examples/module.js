// @ts-check
// The API from a plain ES module page, no bundler: simulate a gyro, compute its Allan deviation with confidence
// intervals, fit the IEEE-952 terms, and follow one DAVAR window by window.
import init, { allan, Davar, fitNoise, gyroUnits, simulateGyro } from 'davar/web';

await init();
const out = /** @type {HTMLElement} */ (document.getElementById('out'));
const rate = simulateGyro({ samples: 200_000, tau0: 0.01, N: 0.3, B: 0.05, seed: 3 });
const curve = allan(rate, { tau0: 0.01, taus: 'octave' });
const fit = fitNoise(curve.tau, curve.avar, { edf: curve.edf });
const lines = ['tau_s       adev        adev_lo     adev_hi'];
for (let i = 0; i < curve.tau.length; i++) {
  lines.push([curve.tau[i], curve.adev[i], curve.adevLo[i], curve.adevHi[i]].map((v) => v.toExponential(3).padEnd(11)).join(' '));
}
const units = gyroUnits(fit.Q, fit.N, fit.B, fit.K, fit.R);
lines.push(`N = ${fit.N.toFixed(4)} (simulated 0.3), ${units.N_deg_per_sqrt_h.toFixed(4)} °/√h`);
const davar = new Davar({ tau0: 0.01, window: 20_000, step: 5_000, taus: 'octave' });
davar.push(rate);
const windows = davar.finish();
davar.free();
lines.push(`DAVAR: ${windows.count} windows of ${windows.avar.length / windows.count} τ`);
out.textContent = lines.join('\n');
out.dataset.state = 'done';
