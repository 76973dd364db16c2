// Every control of the page reachable and labelled: axe-core's WCAG 2 A and AA rules find no serious or critical
// violation on the page as opened, and none once the bundled example's analysis has filled every plot, table and
// list. The print stylesheet leaves the controls out and keeps the results.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import { launch, pageUrl } from './browser.mjs';

const axeSource = createRequire(import.meta.url).resolve('axe-core/axe.min.js');
let browser;
before(async () => {
  browser = await launch();
});
after(() => browser?.close());

/** The serious and critical violations axe-core finds, each as "rule: the elements' selectors". */
async function violations(page) {
  await page.addScriptTag({ path: axeSource });
  const found = await page.evaluate(async () => {
    const result = await window.axe.run(document, { runOnly: { type: 'tag', values: ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'] } });
    return result.violations.map((v) => ({ id: v.id, impact: v.impact, targets: v.nodes.map((n) => n.target.join(' ')) }));
  });
  return found.filter((v) => ['serious', 'critical'].includes(v.impact)).map((v) => `${v.id}: ${v.targets.join(', ')}`);
}

test('axe-core finds no serious or critical violation before and after an analysis, and the page prints its results alone', async () => {
  // axe is injected as an inline script, which the page's own CSP (rightly) refuses.
  const context = await browser.newContext({ bypassCSP: true, viewport: { width: 1366, height: 768 } });
  const page = await context.newPage();
  await page.goto(pageUrl);
  await page.waitForFunction(() => !document.getElementById('run').disabled, null, { timeout: 30_000 });
  assert.deepEqual(await violations(page), [], 'on the page as opened');
  await page.click('[data-testid=example]');
  await page.waitForFunction(() => document.querySelector('[data-testid=status]').dataset.state === 'done', null, { timeout: 120_000 });
  assert.deepEqual(await violations(page), [], 'after the example\'s analysis');
  await page.emulateMedia({ media: 'print' });
  const shown = await page.evaluate(() => Object.fromEntries(['run', 'file-input', 'plot-adev', 'plot-surface', 'fit-table'].map((id) => [id, getComputedStyle(document.getElementById(id)).display !== 'none' && document.getElementById(id).closest('[hidden]') === null])));
  assert.deepEqual(shown, { run: false, 'file-input': false, 'plot-adev': true, 'plot-surface': true, 'fit-table': true });
  await context.close();
});
