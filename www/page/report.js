// Main thread: the report of the finished run (shared/report.js writes it) from what the page holds: the
// recording's identity (its SHA-256 hashed here a piece at a time), the settings, the curves and fits in each
// channel's datasheet units, the noise parameters, the episodes, the temperature view and the plots as drawn.

import { nextTask, ui } from './dom.js';
import { download, exportName, noiseParametersOf } from './exports.js';
import { currentSettings, kindOfUnit, safeFitRange } from './options.js';
import { preprocessOf } from './preprocess.js';
import { fail, noiseFit, run, shown, unitOf } from './session.js';
import { reportDocument } from '../shared/report.js';

const CHUNK_FOR_DIGEST = 4 << 20;

/** The SHA-256 of a file, read 4 MiB at a time through the engine's hasher on this thread. */
async function fileDigest(file) {
  const hasher = new wasm_bindgen.Sha256();
  try {
    for (let at = 0; at < file.size; at += CHUNK_FOR_DIGEST) {
      hasher.update(new Uint8Array(await file.slice(at, at + CHUNK_FOR_DIGEST).arrayBuffer()));
      await nextTask();
    }
    return hasher.hex();
  } finally {
    hasher.free();
  }
}

/** A canvas as drawn, for the report; none where it is hidden. */
function plotImage(canvas, caption, section) {
  return canvas && !canvas.closest('[hidden]') ? [{ caption, section, src: canvas.toDataURL('image/png') }] : [];
}

/** The report's input (shared/report.js ReportRun) from the finished run. */
async function reportRun(current) {
  const range = safeFitRange();
  const channels = [];
  for (const c of current.channels) {
    const unit = unitOf(current, c);
    const f = await noiseFit(current, c, range);
    const terms = f && f.fit ? { values: f.datasheet.fit, errors: f.datasheet.err, units: f.datasheet.units, tauLo: f.fit.tauLo, tauHi: f.fit.tauHi } : null;
    channels.push({ name: c.name, unit, kind: kindOfUnit(unit), overall: c.overall, terms, events: c.events });
  }
  const parameters = await noiseParametersOf(current, range).catch(() => null);
  return {
    file: { name: current.file.name, size: current.file.size, sha256: await fileDigest(current.file) },
    version: wasm_bindgen.version(),
    settings: currentSettings(),
    preprocess: preprocessOf(current) || undefined,
    tau0: current.tau0,
    samples: current.results.done?.samples ?? 0,
    channels,
    readings: ui.readings.textContent,
    noiseParameters: parameters ? parameters.kalibr : undefined,
    temperature: ui.temperatureBox.hidden ? undefined : ui.temperatureEffect.textContent,
    images: [
      ...plotImage(ui.adev, 'Allan deviation with its 68.3 % intervals and IEEE-952 fit', 'adev'),
      ...plotImage(ui.adevAccel, 'Allan deviation of the accelerometers', 'adev'),
      ...plotImage(ui.psd, `power spectral density of ${shown(current).name}, with the power laws as guides`, 'adev'),
      ...plotImage(ui.temperaturePlot, 'per-window value against the window mean temperature', 'temperature'),
      ...plotImage(ui.plotSurface, `DAVAR surface of ${shown(current).name}: window time across, τ up, colour log10 ADEV`, 'surface'),
      ...plotImage(ui.coeffs, 'IEEE-952 coefficients of every window over time', 'surface'),
    ],
  };
}

export async function exportReport() {
  if (!run) return;
  try {
    download(exportName('report', 'html', true), reportDocument(await reportRun(run)), 'text/html');
  } catch (e) {
    fail(`The report could not be made: ${e.message}`);
  }
}
