// The long-record benchmark's analysis, shared by the Node and Chromium runs and the record writer.
export const RECORD = { samples: 288_000_000, tau0: 1 / 400 };

/** `count` distinct m from 1 to W/2 − 1, evenly spaced in log τ (each at least one above the last). */
function logGrid(window, count) {
  const top = window / 2 - 1;
  const m = [];
  for (let i = 0; i < count; i++) {
    const wanted = Math.round(Math.exp((Math.log(top) * i) / (count - 1)));
    m.push(Math.max(wanted, i === 0 ? 1 : m[i - 1] + 1));
  }
  return m;
}

export const streamSettings = {
  tau0: RECORD.tau0, window: 400_000, step: 4_000, taus: logGrid(400_000, 32),
};
