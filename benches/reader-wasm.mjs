// Decoding speed of the streaming reader compiled to wasm, under Node, fed 1 MiB at a time as the page's worker
// feeds it (the same code runs there).
// Prints one JSON line. Build first: make npm (pkg/node; make bench does).
import { createRequire } from 'node:module';
import { gzipSync } from 'node:zlib';
const require = createRequire(import.meta.url);
const davar = require('../pkg/node/davar.js');

let seed = 9;
const noise = () => { seed = (seed * 1103515245 + 12345) % 2147483648; return seed / 2147483648 - 0.5; };
const lines = ['t_s,gx,gy'];
let size = 0;
for (let j = 0; size < 100 * 1024 * 1024; j++) {
  const l = `${(j * 0.0025).toFixed(4)},${(15 + noise()).toFixed(6)},${(-3 + noise()).toFixed(6)}`;
  lines.push(l);
  size += l.length + 1;
}
const text = new TextEncoder().encode(lines.join('\n') + '\n');
const binary = new Uint8Array(new Float32Array(25 * 1024 * 1024).map(() => 15 + noise()).buffer);

// MB/s of the plain bytes; a gzip is fed 64 KiB at a time as the page feeds it.
const cases = [
  ['text, 1 of 3 columns', text, { column: 1 }, text.length],
  ['text, 2 columns + time', text, { column: [1, 2], timeColumn: 0 }, text.length],
  ['binary f32le', binary, { format: 'f32le' }, binary.length],
  ['gzip text, 1 of 3 columns', gzipSync(text), { column: 1 }, text.length],
];
const results = [];
for (const [name, bytes, options, plain] of cases) {
  const chunk = name.startsWith('gzip') ? 64 << 10 : 1 << 20;
  let best = Infinity;
  for (let round = 0; round < 3; round++) {
    const t = performance.now();
    const reader = new davar.Reader(options);
    let n = 0;
    for (let at = 0; at < bytes.length; at += chunk) n += reader.push(bytes.subarray(at, at + chunk)).length;
    n += reader.finish().length;
    reader.free();
    if (n === 0) throw new Error('no samples decoded');
    best = Math.min(best, (performance.now() - t) / 1000);
  }
  results.push({ name, mbPerSecond: plain / 1e6 / best, compressedMbPerSecond: bytes.length / 1e6 / best });
}
console.log(JSON.stringify({ reader: results }));
