// @ts-check
// Embeds the analysis view: <davar-surface> takes its options from attributes and reports through events.
import 'davar/element';

const view = /** @type {import('davar/element').DavarSurface} */ (document.getElementById('view'));
const summary = /** @type {HTMLElement} */ (document.getElementById('summary'));
const input = /** @type {HTMLInputElement} */ (document.getElementById('file'));
let windows = 0;
view.addEventListener('davar-windows', (e) => {
  windows += /** @type {CustomEvent<import('davar/stream').WindowsEvent>} */ (e).detail.count;
});
view.addEventListener('davar-done', (e) => {
  const done = /** @type {CustomEvent<import('davar/stream').DoneEvent>} */ (e).detail;
  summary.textContent = `${done.samples} samples, ${windows} windows`;
  summary.dataset.state = 'done';
});
view.addEventListener('davar-error', (e) => {
  summary.textContent = /** @type {CustomEvent<{ message: string }>} */ (e).detail.message;
  summary.dataset.state = 'error';
});
input.addEventListener('change', () => {
  windows = 0;
  const file = input.files?.[0];
  if (file) view.analyse(file).catch(() => {}); // failures arrive as davar-error
});
/** @type {HTMLElement} */ (document.getElementById('cancel')).addEventListener('click', () => view.cancel());
