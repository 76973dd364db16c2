// The preprocessing steps as their text (the page's field and settings, the command line's settings: "drift
// linear, outliers 5, average 10") and in words (the page's list and the report), for every realm.
// @ts-check

const DRIFT_MODELS = ['linear', 'quadratic', 'log', 'diffusion'];

/**
 * The steps of `text` (comma separated); a step not understood is named with its place.
 * @param {string} text
 * @returns {({ op: 'offset' } | { op: 'drift', model: string } | { op: 'outliers', k: number } | { op: 'average', factor: number })[]}
 */
export function parseSteps(text) {
  const parts = text.split(',').map((p) => p.trim()).filter((p) => p !== '');
  return parts.map((part, i) => {
    const [op, arg, ...rest] = part.split(/\s+/);
    const bad = (why) => new Error(`option preprocessing, step ${i + 1} "${part}": ${why}`);
    if (rest.length > 0) throw bad('too many words');
    if (op === 'offset' && arg === undefined) return { op: 'offset' };
    if (op === 'drift') {
      const model = arg || 'linear';
      if (!DRIFT_MODELS.includes(model)) throw bad(`the drift model is one of ${DRIFT_MODELS.join(', ')}`);
      return { op: 'drift', model };
    }
    if (op === 'outliers') {
      const k = arg === undefined ? 5 : Number(arg);
      if (!(k > 0 && Number.isFinite(k))) throw bad('k (MADs) must be a positive number');
      return { op: 'outliers', k };
    }
    if (op === 'average') {
      const factor = Number(arg);
      if (!(Number.isInteger(factor) && factor >= 1)) throw bad('the factor must be a whole number ≥ 1');
      return { op: 'average', factor };
    }
    throw bad('expected offset, drift <linear|quadratic|log|diffusion>, outliers [k] or average <factor>');
  });
}

/** A step as the text list writes it. @param {any} step @returns {string} */
export function stepText(step) {
  if (step.op === 'drift') return `drift ${step.model}`;
  if (step.op === 'outliers') return `outliers ${step.k}`;
  if (step.op === 'average') return `average ${step.factor}`;
  return step.op;
}

/** A step in words, for the list and the report. @param {any} step @returns {string} */
export function stepWords(step) {
  if (step.op === 'offset') return 'remove the frequency offset (mean; on phase, the line)';
  if (step.op === 'drift') return { linear: 'remove a linear drift a + b·t', quadratic: 'remove a quadratic drift a + b·t + c·t²', log: 'remove a log drift a·ln(b·t + 1) + c', diffusion: 'remove a diffusion drift a + b·√(t + c)' }[step.model];
  if (step.op === 'outliers') return `outliers: |y − median| > ${step.k}·MAD/0.6745 become missing samples`;
  return `average by ${step.factor} (τ0 × ${step.factor})`;
}

/**
 * What a logged step removed (an Analysis.preprocessLog entry), in words with the channel's unit (`unit`, of the
 * samples) and τ0 in seconds.
 * @param {any} entry
 * @param {string | null} [unit]
 * @returns {string}
 */
export function logWords(entry, unit) {
  const u = unit ? ` ${unit}` : '';
  /** @param {number} v */
  const g = (v) => (Number.isFinite(v) ? v.toPrecision(4) : String(v));
  /** @param {number} v @param {number} s */
  const pm = (v, s) => `${g(v)} ± ${g(s)}`;
  if (entry.op === 'offset') return `offset ${g(entry.mean)}${u} removed`;
  if (entry.op === 'drift') {
    const { a, b, c } = entry.coefficients;
    const s = entry.sigma;
    const terms = [`a = ${pm(a, s.a)}`, `b = ${pm(b, s.b)}`].concat(c === undefined ? [] : [`c = ${pm(c, s.c)}`]);
    return `${entry.model} drift removed: ${terms.join(', ')} (t in s)`;
  }
  if (entry.op === 'outliers') {
    const listed = entry.indices.length < entry.count ? ` (the first ${entry.indices.length} listed in the exports)` : '';
    const at = entry.count > 0 ? `: samples ${[...entry.indices.slice(0, 8)].join(', ')}${entry.count > 8 ? ', …' : ''}` : '';
    return `${entry.count} outlier${entry.count === 1 ? '' : 's'} made missing (median ${g(entry.median)}${u}, MAD ${g(entry.mad)}${u}, beyond ${g(entry.threshold)}${u})${at}${listed}`;
  }
  return `averaged by ${entry.factor}: τ0 = ${g(entry.tau0)} s`;
}

/**
 * A run's preprocessing as the JSON export and the report give it (ReportRun's `preprocess`): its `steps`, the
 * passes and each channel's log (indices as plain arrays) from the run's DONE; null without steps or before DONE.
 * @param {object[]} steps
 * @param {{ preprocessed?: object[][], passes?: number } | null} done
 * @param {{ name: string, unit: string }[]} channels
 */
export function preprocessSummary(steps, done, channels) {
  if (steps.length === 0 || !done) return null;
  /** @param {any} entry */
  const plain = (entry) => (entry.indices ? { ...entry, indices: Array.from(entry.indices) } : entry);
  return {
    steps,
    passes: done.passes || 0,
    channels: channels.map((c, i) => ({ ...c, log: ((done.preprocessed || [])[i] || []).map(plain) })),
  };
}
