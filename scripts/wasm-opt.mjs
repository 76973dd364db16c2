// Optimises a wasm-bindgen module with wasm-opt (binaryen, from npm), once for the same bytes: the page's
// no-modules build and the package's web, bundler and Node builds carry the same module, so that `make test` runs
// wasm-opt once rather than four times (wasm-pack's own run is off in Cargo.toml). The result replaces the file.
// `node scripts/wasm-opt.mjs FILE…` (make dist), or `optimise(file)` (scripts/build-npm.mjs).
import { createHash } from 'node:crypto';
import { execFileSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, readFileSync, renameSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const FLAGS = ['-O3', '--enable-simd', '--enable-bulk-memory', '--enable-nontrapping-float-to-int',
  '--enable-sign-ext', '--enable-mutable-globals'];
// The last module optimised, by the hash of its bytes and the flags; one kept, the build's latest.
const CACHE = join(root, 'target', 'wasm-opt');

export function optimise(file) {
  const key = createHash('sha256').update(FLAGS.join(' ')).update(readFileSync(file)).digest('hex');
  const cached = join(CACHE, `${key}.wasm`);
  if (!existsSync(cached)) {
    rmSync(CACHE, { recursive: true, force: true });
    mkdirSync(CACHE, { recursive: true });
    execFileSync('wasm-opt', [...FLAGS, file, '-o', `${cached}.part`], { stdio: 'inherit' });
    renameSync(`${cached}.part`, cached);
  }
  copyFileSync(cached, file);
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  for (const file of process.argv.slice(2)) optimise(file);
}
