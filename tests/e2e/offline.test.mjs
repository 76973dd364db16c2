// End-to-end: dist/ served over http installs as an app (manifest, service worker) that then opens and runs an
// analysis with the network gone.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { launch, root, serve } from './browser.mjs';

let server;
let origin;
let browser;

before(async () => {
  ({ server, origin } = await serve(join(root, 'dist')));
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.close();
});

test('served over http the page installs, then opens and analyses with no network', async () => {
  const context = await browser.newContext();
  const page = await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(e.message));
  await page.goto(`${origin}/index.html`);
  const manifest = await page.evaluate(async () => (await fetch(document.querySelector('link[rel=manifest]').href)).json()).catch(() => null);
  // The page itself may not fetch (connect-src 'none'): read the manifest from the server instead.
  const served = JSON.parse(await readFile(join(root, 'dist', 'manifest.webmanifest'), 'utf8'));
  assert.equal(served.display, 'standalone');
  assert.equal(manifest, null, 'the page cannot fetch anything itself');
  await page.evaluate(() => navigator.serviceWorker.ready);
  const cached = await page.evaluate(async () => {
    const keys = await caches.keys();
    const cache = await caches.open(keys.find((k) => k.startsWith('davar-')));
    return (await cache.keys()).map((r) => new URL(r.url).pathname).sort();
  });
  // Every file of the page: its scripts as index.html lists them, and the rest.
  const html = await readFile(join(root, 'dist', 'index.html'), 'utf8');
  const scripts = [...html.matchAll(/<script src="([^"]+)">/g)].map((m) => `/${m[1]}`);
  assert.deepEqual(cached, ['/', '/icon.svg', '/index.html', '/manifest.webmanifest', '/style.css', ...scripts].sort());

  await context.setOffline(true);
  server.closeAllConnections();
  await page.reload();
  await page.waitForFunction(() => !document.getElementById('run').disabled, null, { timeout: 30_000 });
  await page.click('[data-testid=example-x1]');
  await page.waitForFunction(() => document.querySelector('[data-testid=status]').dataset.state === 'done', null, { timeout: 60_000 });
  assert.match(await page.textContent('[data-testid=status]'), /167 windows/);
  assert.deepEqual(problems, []);
  await context.close();
});
