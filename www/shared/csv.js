// The DAVAR CSV (shared/DESIGN.md §3) row by row, shared by the page's export and the command line's, so that both
// write the same bytes: `window,t_centre_s,m,tau_s,avar,adev,terms_valid,terms_total`, one row per (window, τ).
// @ts-check

export const DAVAR_CSV_HEADER = 'window,t_centre_s,m,tau_s,avar,adev,terms_valid,terms_total';

/**
 * The terms a full window holds at m (W + 1 angle points: N − 2m second differences, N − 3m third differences,
 * N − 3m + 1 modified sums).
 * @param {{ window: number, estimator?: string }} options
 * @param {number} m
 */
function termsPerWindow(options, m) {
  const estimator = options.estimator || 'avar';
  return options.window + 1 - (estimator === 'avar' ? 2 * m : estimator === 'hvar' ? 3 * m : 3 * m - 1);
}

/**
 * Row (i, j) of the CSV: window i (of the windows' arrays `w`) at τ j of the grid (`m`, `tau`).
 * @param {{ k: ArrayLike<number>, tCentre: ArrayLike<number>, avar: ArrayLike<number>, adev: ArrayLike<number>, termsValid: ArrayLike<number> }} w
 * @param {number} i @param {number} j
 * @param {ArrayLike<number>} m @param {ArrayLike<number>} tau
 * @param {{ window: number, estimator?: string }} options
 */
export function davarCsvRow(w, i, j, m, tau, options) {
  const cell = i * m.length + j;
  return `${w.k[i]},${w.tCentre[i]},${m[j]},${tau[j]},${w.avar[cell]},${w.adev[cell]},${w.termsValid[cell]},${termsPerWindow(options, m[j])}`;
}
