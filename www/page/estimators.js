// Main thread: the Stable32-family estimators of the finished run's whole record (Analysis.stability, asked of the
// run's overall worker, which keeps the record): one of the frequency-domain deviations over the ADEV curves, and
// the time-error plot (TDEV, TTOTDEV, MTIE, TIE rms) with an ITU-T mask's pass or fail per τ.

import { ui } from './dom.js';

const DEVIATION_NAMES = { oadev: 'OADEV', mdev: 'MDEV', hdev: 'HDEV', ohdev: 'OHDEV', totdev: 'TOTDEV', mtotdev: 'MTOTDEV', htotdev: 'HTOTDEV', theo1: 'Thêo1', theoh: 'TheoH', pdev: 'PDEV' };
const TIME_ERROR_NAMES = { tdev: 'TDEV', ttotdev: 'TTOTDEV', mtie: 'MTIE', tierms: 'TIE rms' };
// The mask quantity each time-error estimator is held against (TIE rms has no mask).
const MASK_QUANTITY = { tdev: 'tdev', ttotdev: 'tdev', mtie: 'mtie' };
// Files whose record the page's curves worker keeps for these estimators at most: the engine keeps up to 4,194,304
// samples over all channels (KEPT_MOST, 32 MiB), and a larger file would pay that memory for a record it then drops.
export const KEEP_RECORD_FILE_BYTES = 64 << 20;

/**
 * `estimator` of `channel`'s whole record, computed once per run's end (the record is complete then): the
 * StabilityResult, or { error } where the engine could not (a record too long to keep, too short for the
 * estimator).
 */
async function stabilityOf(current, channel, estimator) {
  const cache = channel.stability || (channel.stability = new Map());
  if (cache.has(estimator)) return cache.get(estimator);
  const worker = current.byPart.overall;
  if (!worker || current.worker) return null;
  let value;
  try {
    value = await worker.call('stability', current.channels.indexOf(channel), { estimator });
  } catch (e) {
    value = { error: e.message };
  }
  cache.set(estimator, value);
  return value;
}

/** The ADEV plot's further curve: the estimator chosen in "Also draw" for the channel shown, or null. */
export async function estimatorCurve(current, channel) {
  const estimator = ui.estimators.value;
  if (!estimator || !channel.overall) return null;
  const r = await stabilityOf(current, channel, estimator);
  ui.estimatorsNote.textContent = !r ? 'drawn once the run is done' : r.error ? r.error : '';
  if (!r || r.error) return null;
  return { name: `${channel.name} ${DEVIATION_NAMES[estimator]}`, tau: r.tau, adev: r.dev, adevLo: r.devLo, adevHi: r.devHi, fit: null };
}

/** The time-error plot of the channel shown, with the chosen mask's limit and verdict. */
export async function drawTimeError(current, channel, rateUnit) {
  const estimator = ui.timeError.value;
  const none = new Float64Array(0);
  const r = channel.overall ? await stabilityOf(current, channel, estimator) : null;
  const key = [r, ui.mask.value, rateUnit, ui.timeErrorPlot.width];
  if (current.timeErrorDrawn && key.every((v, i) => v === current.timeErrorDrawn[i])) return;
  current.timeErrorDrawn = key;
  const clock = rateUnit === 'dimensionless';
  const unit = clock ? 's' : `${rateUnit}·s`;
  const curves = [];
  let verdict = !r ? 'Drawn once the run is done.' : r.error || '';
  if (r && !r.error) {
    curves.push({ name: `${channel.name} ${TIME_ERROR_NAMES[estimator]}`, tau: r.tau, adev: r.dev, adevLo: r.devLo, adevHi: r.devHi, fit: null });
    const quantity = MASK_QUANTITY[estimator];
    if (ui.mask.value && !quantity) verdict = `${TIME_ERROR_NAMES[estimator]} has no ITU-T mask; choose TDEV or MTIE.`;
    else if (ui.mask.value && !clock) verdict = 'The masks are for clocks: their limits are time errors in seconds, for a record of fractional frequency (unit none).';
    else if (ui.mask.value) {
      const { limit, pass } = wasm_bindgen.maskCheck(ui.mask.value, quantity, r.tau, r.dev);
      curves.push({ name: `${ui.mask.value} ${quantity.toUpperCase()} mask`, tau: r.tau, adev: limit, adevLo: limit, adevHi: limit, fit: null });
      const judged = pass.map((p, i) => ({ p, tau: r.tau[i] })).filter((x) => x.p !== null);
      const failed = judged.filter((x) => !x.p);
      verdict = judged.length === 0
        ? `${ui.mask.value} says nothing over these τ.`
        : failed.length === 0
          ? `Passes ${ui.mask.value} at all ${judged.length} τ the mask covers (${shortTau(judged[0].tau)} to ${shortTau(judged[judged.length - 1].tau)}).`
          : `Fails ${ui.mask.value} at ${failed.length} of ${judged.length} τ: ${failed.slice(0, 6).map((x) => shortTau(x.tau)).join(', ')}${failed.length > 6 ? ', …' : ''}.`;
    }
  }
  wasm_bindgen.drawAdev(ui.timeErrorPlot, curves, `time error (${unit})`, none, `${TIME_ERROR_NAMES[estimator]} (whole record)`);
  ui.maskResult.textContent = verdict;
}

const shortTau = (tau) => `${Number(tau.toPrecision(3))} s`;

/** The masks the engine knows, into the mask choice (once the engine has started). */
export function fillMaskChoices() {
  for (const name of wasm_bindgen.masks()) ui.mask.append(new Option(name, name));
}
