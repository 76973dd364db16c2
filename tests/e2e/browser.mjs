// Headless Debian Chromium driven by playwright-core, with every background network feature off.
import { chromium } from 'playwright-core';
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { pathToFileURL } from 'node:url';
import { join, dirname, extname, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const pageUrl = pathToFileURL(join(root, 'dist', 'index.html')).href;

export async function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-dev-shm-usage',
    ],
  });
}

/**
 * Opens the page from disk; `requests` collects every URL the page asks for. `cores`, where given, is the
 * navigator.hardwareConcurrency the page sees (it runs an analysis on that many workers, up to its most).
 */
export async function openPage(browser, { cores } = {}) {
  const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1360, height: 1280 } });
  if (cores) await context.addInitScript((n) => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => n }), cores);
  const page = await context.newPage();
  const requests = [];
  const problems = [];
  page.on('request', (r) => requests.push(r.url()));
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  await page.goto(pageUrl);
  await page.waitForFunction(() => !document.getElementById('run').disabled, null, { timeout: 30_000 });
  return { page, requests, problems };
}

/** Fills the options, picks `file` and runs; resolves with the final state. */
export async function analyse(page, file, options, timeout = 120_000) {
  await page.setInputFiles('[data-testid=file-input]', file);
  for (const [key, value] of Object.entries(options)) {
    const sel = `[data-testid=opt-${key}]`;
    if (['taus', 'gaps', 'format', 'input', 'unit'].includes(key)) await page.selectOption(sel, String(value));
    else await page.fill(sel, String(value));
  }
  await page.click('[data-testid=run]');
  await page.waitForFunction(
    () => ['done', 'error', 'cancelled'].includes(document.querySelector('[data-testid=status]').dataset.state),
    null, { timeout },
  );
  return page.getAttribute('[data-testid=status]', 'data-state');
}

/** The text of a download. */
export async function readDownload(download) {
  const stream = await download.createReadStream();
  const parts = [];
  for await (const chunk of stream) parts.push(chunk);
  return Buffer.concat(parts).toString('utf8');
}

/** Clicks the button `testid` and returns the file it downloads: its suggested name, path and text. */
export async function download(page, testid) {
  const [d] = await Promise.all([page.waitForEvent('download'), page.click(`[data-testid=${testid}]`)]);
  return { name: d.suggestedFilename(), path: await d.path(), text: await readDownload(d) };
}

/** Clicks export and returns the DAVAR CSV text. */
export async function exportCsv(page) {
  return (await download(page, 'export-csv')).text;
}

/** Share of a canvas's pixels that are not the white background. */
export async function inkedFraction(page, testid) {
  return page.$eval(`[data-testid=${testid}]`, (canvas) => {
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    let inked = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i] < 245 || data[i + 1] < 245 || data[i + 2] < 245) inked++;
    }
    return inked / (data.length / 4);
  });
}

const TYPES = {
  '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css', '.json': 'application/json',
  '.wasm': 'application/wasm', '.svg': 'image/svg+xml', '.webmanifest': 'application/manifest+json',
};

/**
 * A static http server on 127.0.0.1 for the files under `dir` whose path (from "/") matches `allowed`; "/" is
 * index.html. Resolves with { origin, server }.
 */
export async function serve(dir, allowed = /^\//) {
  const server = createServer(async (req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url, 'http://x').pathname)).replace(/^\/$/, '/index.html');
    if (!allowed.test(path)) return res.writeHead(404).end();
    try {
      const body = await readFile(join(dir, path));
      res.writeHead(200, { 'content-type': TYPES[extname(path)] || 'application/octet-stream' }).end(body);
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return { origin: `http://127.0.0.1:${server.address().port}`, server };
}
