// Main thread: the preprocessing steps, as a list before Run. Their text (`opt-preprocess`, shared/preprocess.js)
// is what the settings file keeps and the engine's steps are read from; the list shows it a step a line, each
// with its removal, and the run's log what each step removed.

import { ui } from './dom.js';
import { unitOf } from './session.js';
import { logWords, parseSteps, preprocessSummary, stepText, stepWords } from '../shared/preprocess.js';

/** The steps list drawn from the text field; a text that does not parse is said under it. */
export function renderSteps() {
  const list = ui.preprocessSteps;
  list.replaceChildren();
  let steps;
  try {
    steps = parseSteps(ui.preprocess.value);
    ui.preprocess.removeAttribute('aria-invalid');
  } catch (e) {
    ui.preprocess.setAttribute('aria-invalid', 'true');
    const li = document.createElement('li');
    li.className = 'invalid';
    li.textContent = e.message;
    list.append(li);
    return;
  }
  if (steps.length === 0) {
    const li = document.createElement('li');
    li.className = 'none';
    li.textContent = 'none: the recording is analysed as read';
    list.append(li);
  }
  steps.forEach((step, i) => {
    const li = document.createElement('li');
    li.append(stepWords(step), ' ');
    const remove = document.createElement('button');
    remove.type = 'button';
    remove.className = 'remove';
    remove.textContent = '×';
    remove.title = `Remove step ${i + 1}`;
    remove.setAttribute('aria-label', `Remove step ${i + 1}: ${stepText(step)}`);
    remove.addEventListener('click', () => {
      ui.preprocess.value = steps.filter((_, j) => j !== i).map(stepText).join(', ');
      renderSteps();
    });
    li.append(remove);
    list.append(li);
  });
}

/** Appends the step chosen in the add row. */
function addStep() {
  const [op, model] = ui.preprocessOp.value.split(' ');
  const value = ui.preprocessValue.value.trim();
  const text = op === 'drift' ? `drift ${model}` : op === 'offset' ? 'offset' : `${op}${value ? ` ${value}` : op === 'average' ? ' 10' : ''}`;
  const current = ui.preprocess.value.trim();
  ui.preprocess.value = current ? `${current}, ${text}` : text;
  renderSteps();
}

/** The run's preprocessing (ReportRun's `preprocess`), or null without steps. */
export function preprocessOf(current) {
  const channels = current.channels.map((c) => ({ name: c.name, unit: unitOf(current, c) }));
  return preprocessSummary(current.options.preprocess || [], current.results.done, channels);
}

/** What the finished run's steps removed, per channel, under the list. */
export function showPreprocessLog(current) {
  const pre = preprocessOf(current);
  ui.preprocessLogBox.hidden = !pre;
  ui.preprocessLog.replaceChildren();
  if (!pre) return;
  for (const c of pre.channels) {
    for (const entry of c.log) {
      const li = document.createElement('li');
      li.textContent = `${c.name}: ${logWords(entry, c.unit)}`;
      ui.preprocessLog.append(li);
    }
  }
}

ui.preprocessAdd.addEventListener('click', addStep);
ui.preprocess.addEventListener('input', renderSteps);
ui.preprocessOp.addEventListener('change', () => {
  const op = ui.preprocessOp.value;
  ui.preprocessValue.disabled = !(op === 'outliers' || op === 'average');
  ui.preprocessValue.placeholder = op === 'average' ? 'factor' : op === 'outliers' ? 'k = 5' : '';
});
renderSteps();
