// The main job: analyse the bundled example (the paper's x1) through the real page, opened from disk in
// headless Chromium, save a screenshot and print what the analysis found.
import { join } from 'node:path';
import { launch, openPage, analyse, exportCsv, pageUrl, root } from '../tests/e2e/browser.mjs';

const example = join(root, 'dist', 'examples', 'paper-x1.txt');
const browser = await launch();
try {
  const { page, problems } = await openPage(browser);
  const state = await analyse(page, example, { tau0: 0.01, window: 1000, step: 30, taus: 'octave', gaps: 'omit' });
  const status = await page.textContent('[data-testid=status]');
  if (state !== 'done') throw new Error(`the analysis ended in state ${state}: ${status} ${await page.textContent('[data-testid=error]')}`);
  await page.screenshot({ path: join(root, 'demo.png'), fullPage: true });

  const rows = (await exportCsv(page)).trim().split('\n').slice(1).map((l) => l.split(','));
  const byTau = new Map();
  for (const [, , m, tau, , adev] of rows) {
    if (!byTau.has(tau)) byTau.set(tau, { m: Number(m), values: [] });
    byTau.get(tau).values.push(Number(adev));
  }
  console.log(`\nExample: ${example}`);
  console.log(`Page status: ${status}`);
  console.log('DAVAR of the paper\'s x1 (white noise σ = 1 °/h, τ0 = 0.01 s), ADEV over the windows against theory σ·√(τ0/τ):');
  console.log('   τ (s)    min ADEV   mean ADEV   max ADEV   theory');
  for (const [tau, { m, values }] of byTau) {
    const mean = values.reduce((a, b) => a + b, 0) / values.length;
    const fmt = (v) => v.toFixed(4).padStart(10);
    console.log(`${Number(tau).toFixed(2).padStart(8)} ${fmt(Math.min(...values))} ${fmt(mean)} ${fmt(Math.max(...values))} ${fmt(Math.sqrt(1 / m))}`);
  }
  if (problems.length) console.log(`Page reported: ${problems.join('; ')}`);
  console.log(`\nScreenshot: ${join(root, 'demo.png')}`);
  console.log(`Open in a desktop browser: ${pageUrl}`);
} finally {
  await browser.close();
}
