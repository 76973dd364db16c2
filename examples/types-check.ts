// Compile-only check that the package's types describe every export (tsc --noEmit, strict): each call is typed,
// and each @ts-expect-error line must stay an error, which it would not be if a type decayed to `any`.
import {
  allan, AllanStream, Davar, davarIntervals, findEvents, fitNoise, fitWindows, fogExample, GapFinder, gyroUnits,
  lastPanic, lineReadings, Reader, simulateGyro, wasmMemoryBytes,
} from 'davar';
import type { AllanResult, DavarWindows, Events, NoiseFit, ReadReport } from 'davar';
import { analyse, type AnalysisEvent } from 'davar/stream';

const rate: Float64Array = simulateGyro({ samples: 10_000, tau0: 0.01, N: 0.1, seed: 1 });
const curve: AllanResult = allan(rate, { tau0: 0.01, taus: [1, 2, 4], gaps: 'omit', minCoverage: 0.5, ci: true });
const fit: NoiseFit = fitNoise(curve.tau, curve.avar, { edf: curve.edf, terms: ['N', 'B'] });
const errN: number = fit.err.N;
const units: number = gyroUnits(fit.Q, fit.N, fit.B, fit.K, fit.R).N_deg_per_sqrt_h;
const readings: number = lineReadings(curve.tau, curve.adev).biasInstability;

const davar = new Davar({ tau0: 0.01, window: 1000, step: 100, taus: 'octave', algorithm: 'fast' });
const completed: number = davar.push(rate);
const batch: DavarWindows = davar.take();
const rest: DavarWindows = davar.finish();
const m: Uint32Array = davar.m;
davar.free();
const fits: Float64Array = fitWindows(curve.tau, curve.m, batch.avar, batch.termsValid).coefficients;
const events: Events = findEvents(rest.tCentre, m, rest.avar, rest.termsValid, 1000);
const kinds: ('variance' | 'drift' | 'lost data')[] = events.kind;
const bounds: Float64Array = davarIntervals(m, rest.avar, rest.termsValid, 0.95).adevHi;

const reader = new Reader({ format: 'text', column: ['gx', 1], timeColumn: 't' });
const samples: Float64Array = reader.push(new Uint8Array(fogExample(1).subarray(0, 1000)));
const report: ReadReport = reader.report();
const tau0: number | undefined = report.tau0;
reader.free();
const stream = new AllanStream({ tau0: 0.01, maxM: 64 });
stream.push(rate);
const whole: AllanResult = stream.result();
const gaps = new GapFinder();
gaps.push(rate);
const lost: Float64Array = gaps.events(0.01).start;
const memory: number = wasmMemoryBytes();
const panic: string = lastPanic();

async function follow(path: string): Promise<number> {
  let windows = 0;
  for await (const event of analyse(path, { tau0: 0.0025, window: 4000, step: 1000, column: [0, 'gy'] })) {
    const e: AnalysisEvent = event;
    if (e.type === 'windows') windows += e.count;
    if (e.type === 'done') return e.samples + windows;
  }
  return windows;
}

async function followStream(stream: AsyncIterable<Uint8Array>): Promise<number> {
  let total = 0;
  for await (const e of analyse(stream, { tau0: 0.01, window: 1000, step: 100, format: 'f32le' })) {
    if (e.type === 'progress') total = e.total;
  }
  return total;
}

// @ts-expect-error an unknown τ grid name
allan(rate, { tau0: 0.01, taus: 'weekly' });
// @ts-expect-error tau0 is required
new Davar({ window: 1000, step: 100 });
// @ts-expect-error a result field that does not exist
curve.sigma;
// @ts-expect-error not a reader format
new Reader({ format: 'csv' });
// @ts-expect-error the helper's options are checked too
analyse('x.f32', { tau0: 1, window: 10, step: 1, algorithm: 'fast' });

export const used = [followStream, completed, errN, units, readings, fits, kinds, bounds, samples, tau0, whole, lost, memory, panic, follow];
