// An independent DAVAR in plain JS, straight from the definitions in shared/DESIGN.md §1, to check the
// page's export against. Each term sums its 2m samples directly (no integrated signal, no recursion).

/** Seeded standard normal numbers (xorshift32 + Box–Muller): the test's own generator. */
export function gaussian(seed) {
  let s = seed >>> 0 || 1;
  const uniform = () => {
    s ^= s << 13; s >>>= 0;
    s ^= s >>> 17;
    s ^= s << 5; s >>>= 0;
    return (s + 0.5) / 4294967296;
  };
  return () => Math.sqrt(-2 * Math.log(uniform())) * Math.cos(2 * Math.PI * uniform());
}

export function octave(maxM) {
  const m = [];
  for (let v = 1; v <= maxM; v *= 2) m.push(v);
  return m;
}

export function decade(maxM) {
  const m = [];
  for (let p = 1; p <= maxM; p *= 10) for (const d of [1, 2, 4]) if (d * p <= maxM) m.push(d * p);
  return m;
}

/** Rows of the DAVAR CSV (DESIGN §3) for rate samples `w` (NaN = missing). */
export function davarRows(w, { tau0, window, step, grid, gaps = 'omit', minCoverage = 0.5 }) {
  const ms = grid(Math.floor(window / 2) - 1);
  const rows = [];
  for (let k = 0; k <= Math.floor((w.length - window) / step); k++) {
    const s = k * step;
    for (const m of ms) {
      const total = window - 2 * m + 1;
      let sum = 0;
      let valid = 0;
      for (let i = s; i < s + total; i++) {
        let first = 0;
        let second = 0;
        let missing = false;
        for (let j = 0; j < m; j++) {
          first += w[i + j];
          second += w[i + m + j];
          missing ||= Number.isNaN(w[i + j]) || Number.isNaN(w[i + m + j]);
        }
        if (missing) continue;
        const d = tau0 * (second - first); // θ[i+2m] − 2θ[i+m] + θ[i]
        sum += d * d;
        valid++;
      }
      const tau = m * tau0;
      const c = gaps === 'zero' ? total : valid;
      const nan = gaps === 'omit' && (valid === 0 || valid < minCoverage * total);
      const avar = nan ? NaN : sum / (2 * tau * tau * c);
      rows.push({ window: k, tCentre: (s + window / 2) * tau0, m, tau, avar, termsValid: valid, termsTotal: total });
    }
  }
  return rows;
}
