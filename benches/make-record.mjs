// Writes the long-record benchmark's input: a gyro at rest at 400 Hz as f32 little-endian (bias 15 °/h, white rate
// noise σ = 0.5 °/h, a slow random walk), written 4 Mi samples at a time. Usage: node make-record.mjs <file> [samples]
import { openSync, writeSync, closeSync, statSync, existsSync } from 'node:fs';
import { RECORD } from './settings.mjs';

const [path, count = RECORD.samples] = [process.argv[2], Number(process.argv[3] ?? RECORD.samples)];
if (existsSync(path) && statSync(path).size === count * 4) process.exit(0);
// xoshiro128** for uniforms, Box–Muller for normals: fast and seeded.
const s = new Uint32Array([0x9e3779b9, 0x243f6a88, 0xb7e15162, 0x1234567]);
const rotl = (x, k) => (x << k) | (x >>> (32 - k));
function next() {
  const r = Math.imul(rotl(Math.imul(s[1], 5), 7), 9) >>> 0;
  const t = s[1] << 9;
  s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3]; s[2] ^= t; s[3] = rotl(s[3], 11);
  return (r + 0.5) / 4294967296;
}
const fd = openSync(path, 'w');
const block = new Float32Array(1 << 22);
let walk = 0;
for (let done = 0; done < count; done += block.length) {
  const n = Math.min(block.length, count - done);
  for (let i = 0; i < n; i += 2) {
    const r = Math.sqrt(-2 * Math.log(next()));
    const a = 2 * Math.PI * next();
    walk += 1e-4 * r * Math.cos(a + 1);
    block[i] = 15 + walk + 0.5 * r * Math.cos(a);
    block[i + 1] = 15 + walk + 0.5 * r * Math.sin(a);
  }
  writeSync(fd, new Uint8Array(block.buffer, 0, n * 4));
}
closeSync(fd);
