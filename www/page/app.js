// Main thread: the page's start and the wiring of its controls; the entry module of the page's bundle (page.js).
// Its modules, by concern: dom.js (elements), session.js (the engine and the run on display), options.js,
// preprocess.js, bridge.js (engine workers), run.js, plots.js, estimators.js, interaction.js, exports.js, report.js,
// preview.js and examples.js.

import { $, clearFieldMarks, clearFitRangeError, ui } from './dom.js';
import { fillMaskChoices } from './estimators.js';
import { runExample, runPaperExample, runSimulation } from './examples.js';
import { exportCi, exportCoefficients, exportCsv, exportEvents, exportJson, exportNoise, exportOverall, exportPng, exportSettings } from './exports.js';
import { applySettings, parseSettings } from './options.js';
import { drawAll, sizeForDevice, surfaceShown, warmUpDrawing, watchRatio } from './plots.js';
import { preview } from './preview.js';
import { exportReport } from './report.js';
import './interaction.js';
import { cancel, start } from './run.js';
import { WORKERS, engine, fail, loadEngine, newRun, run, setState } from './session.js';
import { MSG } from '../shared/messages.js';

// A run waits for the preview of its file: the zip entry to read is chosen there.
let previewing = Promise.resolve();
ui.run.addEventListener('click', () => engine.ready.then(() => previewing).then(() => start(ui.file.files[0])));
ui.file.addEventListener('change', () => {
  if (ui.file.files[0]) previewing = engine.ready.then(() => preview(ui.file.files[0])).catch(() => {});
});
for (const field of [ui.entry, ui.topic]) {
  field.addEventListener('change', () => {
    if (ui.file.files[0]) previewing = preview(ui.file.files[0]).catch(() => {});
  });
}
ui.example.addEventListener('click', () => engine.ready.then(runExample));
ui.simulate.addEventListener('click', () => engine.ready.then(runSimulation));
ui.cancel.addEventListener('click', cancel);
ui.exportCsv.addEventListener('click', exportCsv);
ui.exportEvents.addEventListener('click', exportEvents);
ui.exportCi.addEventListener('click', exportCi);
ui.exportCoeffs.addEventListener('click', exportCoefficients);
ui.exportOverall.addEventListener('click', exportOverall);
// The unit and the fit range change the fit alone: refitted by the run's worker and redrawn, the analysis not rerun.
for (const field of [ui.unit, ui.fitLo, ui.fitHi]) {
  field.addEventListener('change', () => {
    clearFieldMarks();
    if (run) drawAll(run);
  });
}
ui.fitRangeReset.addEventListener('click', () => {
  ui.fitLo.value = '';
  ui.fitHi.value = '';
  clearFieldMarks();
  // Every τ is a valid range: its message goes at once, not with the redraw.
  clearFitRangeError();
  if (run) drawAll(run);
});
ui.exportJson.addEventListener('click', exportJson);
ui.exportSettings.addEventListener('click', exportSettings);
ui.settingsInput.addEventListener('change', async () => {
  const file = ui.settingsInput.files[0];
  if (!file) return;
  try {
    const settings = parseSettings(await file.text());
    applySettings(settings);
    // Loaded settings are the user's: a file chosen after them proposes no other window or step.
    for (const key of ['window', 'step']) if (key in settings) ui[key].dataset.typed = 'settings';
    ui.error.textContent = '';
    setState(ui.status.dataset.state === 'running' ? 'running' : 'idle', `Settings loaded from ${file.name}.`);
  } catch (e) {
    fail(e.message);
  }
  ui.settingsInput.value = '';
});
for (const b of /** @type {NodeListOf<HTMLButtonElement>} */ (document.querySelectorAll('button.example'))) b.addEventListener('click', () => engine.ready.then(() => runPaperExample(b.dataset.signal)));
for (const b of /** @type {NodeListOf<HTMLButtonElement>} */ (document.querySelectorAll('button.png[data-canvas]'))) b.addEventListener('click', () => exportPng($(b.dataset.canvas)));
// A recording dropped anywhere on the page is analysed with the current options.
document.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('dropping');
});
document.addEventListener('dragleave', () => document.body.classList.remove('dropping'));
document.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('dropping');
  const file = e.dataTransfer && e.dataTransfer.files[0];
  if (file) {
    engine.ready.then(async () => {
      await preview(file);
      start(file);
    });
  }
});
// The view's choices redraw what is in; the estimators drawn over the curves are computed from the kept record.
for (const field of [ui.surface, ui.temperatureValue, ui.estimators, ui.timeError, ui.mask]) {
  field.addEventListener('change', () => {
    if (run) drawAll(run);
  });
}
ui.exportNoise.addEventListener('click', exportNoise);
ui.exportReport.addEventListener('click', exportReport);
ui.channel.addEventListener('change', () => {
  if (run) drawAll(run);
  setState(ui.status.dataset.state, ui.status.textContent);
});
sizeForDevice();
watchRatio();
setState('idle', ui.status.textContent);
ui.run.disabled = true;
ui.example.disabled = true;
ui.simulate.disabled = true;
engine.ready = loadEngine().then(
  () => {
    warmUpDrawing();
    fillMaskChoices();
    ui.run.disabled = false;
    ui.example.disabled = false;
    ui.simulate.disabled = false;
    drawAll(newRun(null, null));
  },
  (e) => fail(`The engine could not start: ${e.message}`),
);
// What the user types in the window and step wins over the proposal made when a file is chosen.
for (const field of [ui.window, ui.step]) field.addEventListener('input', () => { field.dataset.typed = 'yes'; });
ui.taus.addEventListener('change', () => {
  ui.mList.disabled = ui.taus.value !== 'list';
  if (!ui.mList.disabled) ui.mList.focus();
});

// Served over http(s), the page installs as an app that works offline (sw.js); from disk it needs nothing.
if (location.protocol.startsWith('http') && 'serviceWorker' in navigator) {
  navigator.serviceWorker.register('sw.js').catch((e) => console.warn(`offline install unavailable: ${e.message}`));
}

// For the browser's console, the end-to-end tests and the benchmarks, which cannot reach into the bundle's modules:
// the run on display, the surface as drawn, the drawing, the message schema and the number of workers a run uses.
globalThis.davarPage = Object.freeze({
  get run() { return run; },
  get surfaceShown() { return surfaceShown; },
  drawAll,
  MSG,
  workers: WORKERS,
});
