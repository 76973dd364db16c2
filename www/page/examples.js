// Main thread: the bundled and simulated examples (made by the engine worker), each with the settings it is read with.

import { applySettings } from './options.js';
import { start } from './run.js';
import { engine } from './session.js';

/** The bundled FOG recording, simulated here by the engine (no file to fetch from disk), once. */
let exampleFile = null;

/** Two simulated hours of the "Simulate a gyro" button, in the fit's units for °/h: N 0.3 (°/h)·√s = 0.005 °/√h,
 *  B 0.05 °/h, K 0.002 (°/h)/√s = 0.12 °/h/√h, Q 0.01 (°/h)·s = 0.01 arcsec. */
const SIMULATED = { samples: 720_000, tau0: 0.01, Q: 0.01, N: 0.3, B: 0.05, K: 0.002, R: 0, seed: 7 };

// The bundled and simulated recordings: rates in °/h, fitted over every τ.
const GYRO_IN_DEG_H = { input: 'rate', unit: 'deg/h', units: '', temperature: '', estimator: 'avar', fitLo: '', fitHi: '' };

export async function runSimulation() {
  const text = await engine.tools.call('simulateGyroText', SIMULATED);
  applySettings({ ...GYRO_IN_DEG_H, format: 'auto', column: 'rate_deg_h', timeColumn: '', tau0: String(SIMULATED.tau0), window: '36000', step: '3600' });
  start(new File([text], 'simulated-gyro.csv', { type: 'text/csv' }));
}

/** The paper's signals (°/h at 100 Hz, simulated by the engine) with the windows the paper uses. */
const PAPER = { x1: { window: 1000, step: 30 }, x2: { window: 2000, step: 300 }, x3: { window: 1000, step: 100 } };

export async function runPaperExample(signal) {
  const text = await engine.tools.call('paperSignalText', signal, 1);
  applySettings({ ...GYRO_IN_DEG_H, format: 'auto', column: 'rate_deg_h', timeColumn: '', channels: '1', tau0: '0.01', window: String(PAPER[signal].window), step: String(PAPER[signal].step), taus: 'octave', gaps: 'omit' });
  start(new File([text], `paper-${signal}.txt`, { type: 'text/plain' }));
}

export async function runExample() {
  if (!exampleFile) exampleFile = new File([await engine.tools.call('fogExample', 1)], 'fog-example-400hz.csv', { type: 'text/csv' });
  applySettings({ ...GYRO_IN_DEG_H, format: 'auto', column: 'gx,gy,gz', temperature: 'temp_c', timeColumn: 't_s', window: '40000', step: '4000' });
  start(exampleFile);
}
