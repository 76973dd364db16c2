// Main thread: the report for the qualification file — one self-contained HTML document (no request of any kind:
// its CSP allows only inline styles and data: images) with the recording's identity (name, size, SHA-256), the
// product's version, every setting, the whole-record curves with their intervals, the fit tables and readings, the
// noise parameters, the episodes, the temperature view and the plots as drawn; a print stylesheet makes it a PDF.
'use strict';

const REPORT_STYLE = `body{font:14px/1.45 system-ui,sans-serif;margin:2rem auto;max-width:62rem;color:#1d2a36;padding:0 1rem}
h1{font-size:1.5rem}h2{font-size:1.15rem;margin-top:2rem;border-bottom:1px solid #ccd3da}table{border-collapse:collapse;margin:.5rem 0}
td,th{border:1px solid #ccd3da;padding:.15rem .45rem;text-align:left;font-variant-numeric:tabular-nums}th{background:#eef2f6}
.absent{color:#8a949e}img{max-width:100%;border:1px solid #ccd3da}pre{background:#f4f6f8;padding:.6rem;overflow:auto}
@media print{body{margin:0;max-width:none;font-size:10.5pt}h2{break-after:avoid}img,table,pre{break-inside:avoid}}`;

const escapeHtml = (text) => String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);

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
const CHUNK_FOR_DIGEST = 4 << 20;

/** A table of rows (arrays of cells) under a header. */
function htmlTable(header, rows) {
  const cells = (tag, row) => `<tr>${row.map((c) => `<${tag}>${escapeHtml(c)}</${tag}>`).join('')}</tr>`;
  return `<table>${cells('th', header)}${rows.map((r) => cells('td', r)).join('')}</table>`;
}

/** A canvas as drawn, inline; nothing for one hidden or empty. */
function plotImage(canvas, caption) {
  if (!canvas || canvas.closest('[hidden]')) return '';
  return `<figure><img alt="${escapeHtml(caption)}" src="${canvas.toDataURL('image/png')}"><figcaption>${escapeHtml(caption)}</figcaption></figure>`;
}

/** The report of the finished run as one HTML document (text). */
async function reportHtml(current) {
  const file = current.file;
  const digest = await fileDigest(file);
  const range = safeFitRange();
  const settings = currentSettings();
  const sections = [];
  sections.push(`<h2>Recording</h2>${htmlTable(['', ''], [
    ['file', file.name], ['size', `${file.size.toLocaleString('en')} bytes`], ['SHA-256', digest],
    ['samples per channel', (current.results.done?.samples ?? 0).toLocaleString('en')], ['τ0', `${current.tau0} s`],
    ['channels', current.channels.map((c) => `${c.name} (${unitOf(current, c)})`).join(', ')],
    ['analysed with', `davar ${wasm_bindgen.version()}`], ['on', new Date().toISOString()],
  ])}`);
  sections.push(`<h2>Settings</h2>${htmlTable(['setting', 'value'], Object.entries(settings).map(([k, v]) => [k, v === '' ? '—' : v]))}`);
  const estimators = [];
  for (const c of current.channels) {
    const o = c.overall;
    if (!o) continue;
    const rows = Array.from(o.tau, (tau, i) => [c.name, o.m[i], tau, o.adev[i].toPrecision(6), o.adevLo[i].toPrecision(6), o.adevHi[i].toPrecision(6), o.edf[i].toPrecision(4)]);
    estimators.push(htmlTable(['channel', 'm', 'τ (s)', 'ADEV', 'lower 68.3 %', 'upper 68.3 %', 'EDF'], rows));
  }
  sections.push(`<h2>Whole-record Allan deviation (${escapeHtml(unitOf(current, current.channels[0]))})</h2>${plotImage(ui.adev, 'Allan deviation with its 68.3 % intervals and IEEE-952 fit')}${plotImage(ui.adevAccel, 'Allan deviation of the accelerometers')}${estimators.join('')}`);
  // The fit table of each kind, as the page shows it.
  const fitTables = [];
  for (const kind of ['gyro', 'accel']) {
    const group = current.channels.filter((c) => kindOfUnit(unitOf(current, c)) === kind);
    if (group.length === 0) continue;
    const fits = await Promise.all(group.map((c) => noiseFit(current, c, range)));
    const labels = await labelsOf(unitOf(current, group[0]));
    const rows = FIT_TERMS.map(([t, name], j) => [`${t} (${termName(t, name, labels.kind)})`, ...fits.flatMap((f) => {
      if (!f || !f.fit) return ['—', '—'];
      const present = f.datasheet.fit[j] > 2 * f.datasheet.err[j];
      return [present ? precise(f.datasheet.fit[j]) : 'not identifiable', precise(f.datasheet.err[j])];
    }), labels.units[j]]);
    const spans = ['fit span', ...fits.flatMap((f) => [f && f.fit && Number.isFinite(f.fit.tauLo) ? `${precise(f.fit.tauLo)}–${precise(f.fit.tauHi)} s` : 'none', '']), ''];
    fitTables.push(htmlTable(['term', ...group.flatMap((c) => [c.name, '±1σ']), 'unit'], [...rows, spans]));
  }
  sections.push(`<h2>IEEE-952 / IEEE-1293 noise terms of the whole record</h2>${fitTables.join('')}<p>${escapeHtml(ui.readings.textContent)}</p>`);
  const parameters = await noiseParametersOf(current, range).catch(() => null);
  if (parameters) sections.push(`<h2>Filter noise parameters (Kalibr imu.yaml)</h2><pre>${escapeHtml(parameters.kalibr)}</pre>`);
  const episodes = current.channels.flatMap((c) => c.events.map((e) => [c.name, e.kind, e.start.toFixed(2), e.end.toFixed(2), precise(e.strength)]));
  sections.push(`<h2>Episodes</h2>${episodes.length ? htmlTable(['channel', 'kind', 'start (s)', 'end (s)', 'strength'], episodes) : '<p>none found</p>'}`);
  if (!ui.temperatureBox.hidden) sections.push(`<h2>Temperature</h2>${plotImage(ui.temperaturePlot, 'per-window value against the window mean temperature')}<p>${escapeHtml(ui.temperatureEffect.textContent)}</p>`);
  sections.push(`<h2>DAVAR surface (${escapeHtml(shown(current).name)})</h2>${plotImage(ui.plotSurface, 'DAVAR surface: window time across, τ up, colour log10 ADEV')}${plotImage(ui.coeffs, 'IEEE-952 coefficients of every window over time')}`);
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

async function exportReport() {
  if (!run) return;
  try {
    download(exportName('report', 'html', true), await reportHtml(run), 'text/html');
  } catch (e) {
    fail(`The report could not be made: ${e.message}`);
  }
}
