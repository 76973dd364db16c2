// Decoding speed of the streaming reader compiled to wasm, under Node, fed 1 MiB at a time as the page's worker
// feeds it (the same code runs there).
// Prints one JSON line. Build first: wasm-pack build --release --target nodejs --out-dir pkg/node (make bench does).
import { createRequire } from 'node:module';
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

const cases = [
  ['text, 1 of 3 columns', text, { column: 1 }],
  ['text, 2 columns + time', text, { column: [1, 2], timeColumn: 0 }],
  ['binary f32le', binary, { format: 'f32le' }],
];
const results = [];
for (const [name, bytes, options] of cases) {
  let best = Infinity;
  for (let round = 0; round < 3; round++) {
    const t = performance.now();
    const reader = new davar.Reader(options);
    let n = 0;
    for (let at = 0; at < bytes.length; at += 1 << 20) n += reader.push(bytes.subarray(at, at + (1 << 20))).length;
    n += reader.finish().length;
    reader.free();
    if (n === 0) throw new Error('no samples decoded');
    best = Math.min(best, (performance.now() - t) / 1000);
  }
  results.push({ name, mbPerSecond: bytes.length / 1e6 / best });
}
console.log(JSON.stringify({ reader: results }));
