// The report for the qualification file as one self-contained HTML document, from a run's data alone: the page
// (with its plots), the command line (without) and the npm package's `report(run)` write it with this one function.
// Its Content-Security-Policy allows only inline styles and data: images: it opens anywhere offline and makes no
// request. A print stylesheet makes it a clean PDF.
// @ts-check

import { logWords, stepText, stepWords } from './preprocess.js';

/** The IEEE-952 (gyro) and IEEE-1293 (accelerometer) names of the five terms. */
export const TERM_NAMES = {
  gyro: { Q: 'quantization', N: 'angle random walk', B: 'bias instability', K: 'rate random walk', R: 'rate ramp' },
  accel: { Q: 'velocity quantization', N: 'velocity random walk', B: 'bias instability', K: 'acceleration random walk', R: 'acceleration ramp' },
};
const TERMS = ['Q', 'N', 'B', 'K', 'R'];

const REPORT_STYLE = `body{font:14px/1.45 system-ui,sans-serif;margin:2rem auto;max-width:62rem;color:#1d2a36;padding:0 1rem}
h1{font-size:1.5rem}h2{font-size:1.15rem;margin-top:2rem;border-bottom:1px solid #ccd3da}table{border-collapse:collapse;margin:.5rem 0}
td,th{border:1px solid #ccd3da;padding:.15rem .45rem;text-align:left;font-variant-numeric:tabular-nums}th{background:#eef2f6}
img{max-width:100%;border:1px solid #ccd3da}pre{background:#f4f6f8;padding:.6rem;overflow:auto}
@media print{body{margin:0;max-width:none;font-size:10.5pt}h2{break-after:avoid}img,table,pre{break-inside:avoid}}`;

/** @param {unknown} text */
const escapeHtml = (text) => String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c] || c);
/** @param {number} v */
const shortNumber = (v) => (Number.isFinite(v) ? v.toPrecision(3) : '—');

/** @param {string[]} header @param {(string | number)[][]} rows */
function htmlTable(header, rows) {
  /** @param {string} tag @param {(string | number)[]} row */
  const cells = (tag, row) => `<tr>${row.map((c) => `<${tag}>${escapeHtml(c)}</${tag}>`).join('')}</tr>`;
  return `<table>${cells('th', header)}${rows.map((r) => cells('td', r)).join('')}</table>`;
}

/**
 * @typedef {{ m: ArrayLike<number>, tau: ArrayLike<number>, adev: ArrayLike<number>, adevLo: ArrayLike<number>,
 *   adevHi: ArrayLike<number>, edf: ArrayLike<number> }} ReportCurve
 * @typedef {{ values: ArrayLike<number>, errors: ArrayLike<number>, units: string[], tauLo: number, tauHi: number }} ReportTerms
 *   the whole-record fit in datasheet units (datasheetTerms of the fit and of its err)
 * @typedef {{ kind: string, start: number, end: number, strength: number }} ReportEvent
 * @typedef {{ name: string, unit: string, kind: 'gyro' | 'accel', overall: ReportCurve | null, terms: ReportTerms | null,
 *   events: ReportEvent[] }} ReportChannel
 * @typedef {{ file: { name: string, size: number, sha256: string }, version: string, date?: string,
 *   settings: Record<string, unknown>, tau0: number, samples: number, channels: ReportChannel[],
 *   readings?: string, noiseParameters?: string, temperature?: string,
 *   preprocess?: { steps: object[], passes: number, channels: { name: string, unit: string, log: object[] }[] },
 *   images?: { caption: string, src: string, section: 'adev' | 'temperature' | 'surface' }[] }} ReportRun
 */

/**
 * The report of a run as one HTML document (text).
 * @param {ReportRun} run
 * @returns {string}
 */
export function reportDocument(run) {
  const sections = [];
  const { file } = run;
  sections.push(`<h2>Recording</h2>${htmlTable(['', ''], [
    ['file', file.name], ['size', `${file.size.toLocaleString('en')} bytes`], ['SHA-256', file.sha256],
    ['samples per channel', run.samples.toLocaleString('en')], ['τ0', `${run.tau0} s`],
    ['channels', run.channels.map((c) => `${c.name} (${c.unit}, ${c.kind})`).join(', ')],
    ['analysed with', `davar ${run.version}`], ['on', run.date || new Date().toISOString()],
  ])}`);
  const settings = Object.entries(run.settings).map(([k, v]) => [k, v === '' || v === null || v === undefined ? '—' : typeof v === 'object' ? JSON.stringify(v) : String(v)]);
  sections.push(`<h2>Settings</h2>${htmlTable(['setting', 'value'], settings)}`);
  const pre = run.preprocess;
  if (pre && pre.steps.length > 0) {
    const steps = pre.steps.map((s, i) => [String(i + 1), stepText(s), stepWords(s)]);
    const removed = pre.channels.flatMap((c) => c.log.map((entry, i) => [c.name, String(i + 1), logWords(entry, c.unit)]));
    const passes = pre.passes > 0 ? `<p>Fitted over the whole record in ${pre.passes} pass${pre.passes === 1 ? '' : 'es'} over the file before the analysis.</p>` : '';
    sections.push(`<h2>Preprocessing</h2>${htmlTable(['step', 'as set', 'what it does'], steps)}${passes}${htmlTable(['channel', 'step', 'what it removed'], removed)}`);
  }
  /** The plots of a section, inline. @param {string} section */
  const images = (section) => (run.images || []).filter((i) => i.section === section)
    .map((i) => `<figure><img alt="${escapeHtml(i.caption)}" src="${escapeHtml(i.src)}"><figcaption>${escapeHtml(i.caption)}</figcaption></figure>`).join('');
  const curves = run.channels.filter((c) => c.overall).map((c) => {
    const o = /** @type {ReportCurve} */ (c.overall);
    const rows = Array.from(o.tau, (tau, i) => [c.name, o.m[i], tau, o.adev[i].toPrecision(6), o.adevLo[i].toPrecision(6), o.adevHi[i].toPrecision(6), o.edf[i].toPrecision(4)]);
    return `<h3>${escapeHtml(c.name)} (${escapeHtml(c.unit)})</h3>${htmlTable(['channel', 'm', 'τ (s)', 'ADEV', 'lower 68.3 %', 'upper 68.3 %', 'EDF'], rows)}`;
  });
  sections.push(`<h2>Whole-record Allan deviation, with 68.3 % intervals</h2>${images('adev')}${curves.join('')}`);
  const tables = ['gyro', 'accel'].map((kind) => {
    const group = run.channels.filter((c) => c.kind === kind);
    if (group.length === 0) return '';
    const units = group.find((c) => c.terms)?.terms?.units || TERMS.map(() => '');
    const rows = TERMS.map((t, j) => [`${t} (${TERM_NAMES[kind][t]})`, ...group.flatMap((c) => {
      if (!c.terms) return ['—', '—'];
      const present = c.terms.values[j] > 2 * c.terms.errors[j];
      return [present ? shortNumber(c.terms.values[j]) : 'not identifiable', shortNumber(c.terms.errors[j])];
    }), units[j]]);
    const spans = ['fit span', ...group.flatMap((c) => [c.terms && Number.isFinite(c.terms.tauLo) ? `${shortNumber(c.terms.tauLo)}–${shortNumber(c.terms.tauHi)} s` : 'none', '']), ''];
    return htmlTable(['term', ...group.flatMap((c) => [c.name, '±1σ']), 'unit'], [...rows, spans]);
  });
  sections.push(`<h2>Noise terms of the whole record (IEEE Std 952 / 1293)</h2>${tables.join('')}${run.readings ? `<p>${escapeHtml(run.readings)}</p>` : ''}`);
  if (run.noiseParameters) sections.push(`<h2>Filter noise parameters (Kalibr imu.yaml)</h2><pre>${escapeHtml(run.noiseParameters)}</pre>`);
  const episodes = run.channels.flatMap((c) => c.events.map((e) => [c.name, e.kind, e.start.toFixed(2), e.end.toFixed(2), shortNumber(e.strength)]));
  sections.push(`<h2>Episodes</h2>${episodes.length ? htmlTable(['channel', 'kind', 'start (s)', 'end (s)', 'strength'], episodes) : '<p>none found</p>'}`);
  if (run.temperature) sections.push(`<h2>Temperature</h2>${images('temperature')}<p>${escapeHtml(run.temperature)}</p>`);
  const surface = images('surface');
  if (surface) sections.push(`<h2>DAVAR surface</h2>${surface}`);
  const title = `davar report: ${file.name}`;
  return `<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline'">
<title>${escapeHtml(title)}</title><style>${REPORT_STYLE}</style></head>
<body><h1>${escapeHtml(title)}</h1>
${sections.join('\n')}
</body></html>
`;
}
