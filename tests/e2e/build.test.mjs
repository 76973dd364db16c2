// The dist/ assembly: the page's wasm is the built module, inlined, and the worker source carries the glue.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, writeFileSync, mkdirSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import vm from 'node:vm';
import { execFileSync } from 'node:child_process';
import { assemble } from '../../scripts/build-dist.mjs';
import { bundle, importCycles } from '../../scripts/modules.mjs';
import { root } from './browser.mjs';

test('assemble inlines the wasm byte for byte, bundles the page and builds the worker from glue and its modules', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'davar-build-'));
  const pkg = join(dir, 'pkg');
  mkdirSync(pkg);
  const wasm = Buffer.from([0, 97, 115, 109, 1, 0, 0, 0, 255, 254, 10]);
  writeFileSync(join(pkg, 'davar_bg.wasm'), wasm);
  writeFileSync(join(pkg, 'davar.js'), 'let wasm_bindgen = "glue";');
  const out = join(dir, 'dist');
  await assemble({ pkgDir: pkg, wwwDir: join(root, 'www'), outDir: out });

  const context = {};
  vm.runInNewContext(`${readFileSync(join(out, 'bundle.js'), 'utf8')}; this.b64 = DAVAR_WASM_BASE64; this.worker = DAVAR_WORKER_SOURCE;`, context);
  assert.deepEqual(Buffer.from(context.b64, 'base64'), wasm);
  assert.ok(context.worker.startsWith('let wasm_bindgen = "glue";'));
  assert.match(context.worker, /MSG = Object\.freeze/);
  assert.match(context.worker, /self\.onmessage/);
  assert.deepEqual(readdirSync(out).sort(), ['bundle.js', 'davar.js', 'icon.svg', 'index.html', 'manifest.webmanifest', 'page.js', 'style.css', 'sw.js']);
  // The worker's source holds the analysis, and the page's modules are not in it; the page's bundle is a classic
  // script (no import or export left) holding every module of the page, and not the worker's.
  assert.match(context.worker, /function analyseRecording/);
  assert.doesNotMatch(context.worker, /function drawAll/);
  const page = readFileSync(join(out, 'page.js'), 'utf8');
  assert.doesNotMatch(page, /^\s*(import|export)\b/m);
  for (const name of ['function drawAll', 'function start', 'function exportReport', 'function reportDocument', 'var MSG', 'RunResults = class']) assert.ok(page.includes(name), name);
  assert.doesNotMatch(page, /function analyseRecording/);
  new vm.Script(page, { filename: 'page.js' }); // parses as a classic script

  // The service worker's cache is named after this build.
  assert.match(readFileSync(join(out, 'sw.js'), 'utf8'), /const CACHE = 'davar-[0-9a-f]{16}';/);
});

test('the built page loads only its own files and the built wasm', () => {
  const html = readFileSync(join(root, 'dist', 'index.html'), 'utf8');
  const sources = [...html.matchAll(/(?:src|href)="([^"]+)"/g)].map((m) => m[1]);
  assert.deepEqual(sources, ['style.css', 'manifest.webmanifest', 'icon.svg', 'davar.js', 'bundle.js', 'page.js']);
  assert.doesNotMatch(html, /type="module"/, 'module scripts are blocked from file://');
  const bundle = readFileSync(join(root, 'dist', 'bundle.js'), 'utf8');
  const b64 = bundle.match(/DAVAR_WASM_BASE64 = "([^"]+)"/)[1];
  assert.deepEqual(Buffer.from(b64, 'base64'), readFileSync(join(root, 'pkg', 'no-modules', 'davar_bg.wasm')));
});

test('each realm\'s modules type-check with its own library: the page (dom), the worker (webworker), the shared code and the results core (the language alone)', () => {
  // tsc prints nothing and exits 0 when every JSDoc type holds; a type error throws here with its report.
  for (const realm of ['', 'worker', 'shared', 'client']) {
    execFileSync(join(root, 'node_modules', '.bin', 'tsc'), ['-p', join(root, 'www', realm)], { encoding: 'utf8' });
  }
});

test('an import cycle among the modules is found in esbuild\'s metafile and fails the build', async () => {
  const metafile = (graph) => ({ inputs: Object.fromEntries(Object.entries(graph).map(([f, to]) => [f, { imports: to.map((path) => ({ path })) }])) });
  assert.deepEqual(importCycles(metafile({ 'a.js': ['b.js', 'c.js'], 'b.js': ['c.js'], 'c.js': [] })), []);
  assert.deepEqual(importCycles(metafile({ 'a.js': ['b.js'], 'b.js': ['c.js'], 'c.js': ['a.js'] })), [['a.js', 'b.js', 'c.js', 'a.js']]);
  const dir = mkdtempSync(join(tmpdir(), 'davar-cycle-'));
  writeFileSync(join(dir, 'a.js'), "import { b } from './b.js';\nexport const a = () => b;\n");
  writeFileSync(join(dir, 'b.js'), "import { a } from './a.js';\nexport const b = () => a;\n");
  await assert.rejects(bundle({ entryPoints: [join(dir, 'a.js')], format: 'iife', write: false }), /import cycle: .*(a\.js → .*b\.js → .*a\.js|b\.js → .*a\.js → .*b\.js)/);
});
