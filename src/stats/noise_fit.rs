//! IEEE-952 noise terms fitted to an Allan variance curve (IEEE Std 952-1997, Annex C):
//! `σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π) B² + K²τ/3 + R²τ²/2`.
//!
//! The model is linear in the squares `p = (Q², N², B², K², R²)`, which must be non-negative: with five terms
//! every active set can be tried, and the non-negative least-squares optimum is the best feasible one. Each
//! point is weighted by the inverse variance of its AVAR estimate, `edf/(2σ²)²` (χ² statistics), or by
//! `1/σ⁴` when no EDF is given (relative residuals, scaled by the residual variance). Weighting by the measured
//! σ̂² would favour the points that happen to come out low, so σ² is taken from the model itself, refitted
//! a few times (iteratively reweighted least squares), starting from the measured values.

use crate::OptionError;

/// The five terms, in the order of every array here.
pub const TERMS: [&str; 5] = ["Q", "N", "B", "K", "R"];

/// `σ²(τ)` contributed by a unit `p_j` (IEEE-952 Annex C, Table C.1 in terms of AVAR).
pub fn basis(term: usize, tau: f64) -> f64 {
    match term {
        0 => 3.0 / (tau * tau),
        1 => 1.0 / tau,
        2 => 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI,
        3 => tau / 3.0,
        _ => tau * tau / 2.0,
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct NoiseFit {
    /// Q (unit·s), N (unit·√s), B (unit), K (unit/√s), R (unit/s) for a rate in `unit`, τ in seconds.
    pub coefficients: [f64; 5],
    /// One-sigma uncertainty of each coefficient.
    pub errors: [f64; 5],
    /// The model's AVAR at each τ of the input.
    pub fitted: Vec<f64>,
}

/// A weighted least-squares problem over the usable points.
struct Problem {
    tau: Vec<f64>,
    avar: Vec<f64>,
    /// Whether the weights are absolute inverse variances (from the EDF).
    absolute: bool,
    /// Per term j, `√w_i · basis(j, τ_i)`, and its norm; `√w_i · avar_i`. Set by `weigh`, shared by every
    /// active set's solve.
    columns: [Vec<f64>; 5],
    norms: [f64; 5],
    rhs: Vec<f64>,
}

/// Solution of the problem restricted to `set` (bit j = term j): coefficients p, their covariance, and the
/// weighted squared residual.
struct Solution {
    p: [f64; 5],
    covariance: [[f64; 5]; 5],
    residual: f64,
}

impl Problem {
    fn new(tau: Vec<f64>, avar: Vec<f64>, absolute: bool) -> Self {
        Self {
            tau,
            avar,
            absolute,
            columns: Default::default(),
            norms: [0.0; 5],
            rhs: Vec::new(),
        }
    }

    /// Sets the weights `w_i` (inverse variances of the points).
    fn weigh(&mut self, weight: &[f64]) {
        let sw: Vec<f64> = weight.iter().map(|w| w.sqrt()).collect();
        for (j, column) in self.columns.iter_mut().enumerate() {
            *column = sw
                .iter()
                .zip(&self.tau)
                .map(|(s, &t)| s * basis(j, t))
                .collect();
            self.norms[j] = column.iter().map(|v| v * v).sum::<f64>().sqrt();
        }
        self.rhs = sw.iter().zip(&self.avar).map(|(s, a)| s * a).collect();
    }

    /// Unconstrained weighted least squares on the terms of `set`, by Householder QR of the weighted,
    /// column-equilibrated design matrix (the basis spans many decades of τ, so normal equations would not do).
    fn solve(&self, set: &[usize]) -> Option<Solution> {
        let (n, k) = (self.tau.len(), set.len());
        if k == 0 || n < k {
            return None;
        }
        let mut scale = [0.0; 5];
        for (s, &j) in scale.iter_mut().zip(set) {
            *s = self.norms[j];
            if !(*s > 0.0 && s.is_finite()) {
                return None;
            }
        }
        // One buffer: the k scaled columns (column c at c·n), the right-hand side, the Householder vector.
        let mut buffer = vec![0.0; (k + 2) * n];
        let (a, rest) = buffer.split_at_mut(k * n);
        let (b, v) = rest.split_at_mut(n);
        for ((col, &j), s) in a.chunks_exact_mut(n).zip(set).zip(scale) {
            col.iter_mut()
                .zip(&self.columns[j])
                .for_each(|(x, c)| *x = c / s);
        }
        b.copy_from_slice(&self.rhs);
        // Householder QR, column by column; R is kept in the upper part of `a`.
        for c in 0..k {
            let norm = (c..n)
                .map(|i| a[c * n + i] * a[c * n + i])
                .sum::<f64>()
                .sqrt();
            if norm < 1e-12 {
                return None; // the terms are not independent on these points
            }
            let alpha = if a[c * n + c] > 0.0 { -norm } else { norm };
            let v = &mut v[..n - c];
            v.copy_from_slice(&a[c * n + c..(c + 1) * n]);
            v[0] -= alpha;
            let vv: f64 = v.iter().map(|x| x * x).sum();
            let reflect = |col: &mut [f64]| {
                let dot: f64 = (c..n).map(|i| v[i - c] * col[i]).sum();
                let f = 2.0 * dot / vv;
                (c..n).for_each(|i| col[i] -= f * v[i - c]);
            };
            for col in a.chunks_exact_mut(n).skip(c) {
                reflect(col);
            }
            reflect(b);
        }
        // Back substitution R y = Qᵀb, then R⁻¹ for the covariance (R⁻¹R⁻ᵀ in scaled units).
        let r = |row: usize, col: usize| a[col * n + row];
        let mut y = [0.0; 5];
        for row in (0..k).rev() {
            y[row] = (b[row] - (row + 1..k).map(|c| r(row, c) * y[c]).sum::<f64>()) / r(row, row);
        }
        let mut r_inv = [[0.0; 5]; 5];
        for col in 0..k {
            r_inv[col][col] = 1.0 / r(col, col);
            for row in (0..col).rev() {
                r_inv[row][col] = -(row + 1..=col)
                    .map(|c| r(row, c) * r_inv[c][col])
                    .sum::<f64>()
                    / r(row, row);
            }
        }
        let residual: f64 = b[k..].iter().map(|x| x * x).sum();
        let mut sol = Solution {
            p: [0.0; 5],
            covariance: [[0.0; 5]; 5],
            residual,
        };
        for (a_i, &ja) in set.iter().enumerate() {
            sol.p[ja] = y[a_i] / scale[a_i];
            for (b_i, &jb) in set.iter().enumerate() {
                let cov: f64 = (0..k).map(|c| r_inv[a_i][c] * r_inv[b_i][c]).sum();
                sol.covariance[ja][jb] = cov / (scale[a_i] * scale[b_i]);
            }
        }
        Some(sol)
    }
}

/// Rounds of reweighting by the model (the first uses the measured AVAR).
const REWEIGHTINGS: usize = 4;

impl Problem {
    /// Whether the solution on `set` is the non-negative least-squares optimum over `allowed`: feasible, and no
    /// term left out could lower the residual by entering (its gradient `a_jᵀ(Ap − b)` is not negative; the
    /// Kuhn–Tucker conditions, Lawson & Hanson, Solving Least Squares Problems, 1974, Theorem 23.4).
    fn is_optimal(&self, set: &[usize], solution: &Solution, allowed: &[usize]) -> bool {
        if set.iter().any(|&j| solution.p[j] < 0.0) {
            return false;
        }
        let residual: Vec<f64> = (0..self.tau.len())
            .map(|i| {
                set.iter()
                    .map(|&j| self.columns[j][i] * solution.p[j])
                    .sum::<f64>()
                    - self.rhs[i]
            })
            .collect();
        let norm = residual.iter().map(|r| r * r).sum::<f64>().sqrt();
        allowed.iter().filter(|j| !set.contains(j)).all(|&j| {
            let gradient: f64 = self.columns[j]
                .iter()
                .zip(&residual)
                .map(|(a, r)| a * r)
                .sum();
            gradient >= -1e-9 * self.norms[j] * norm
        })
    }
}

/// The non-negative least-squares optimum over the subsets of `allowed`: the `hint` (the active set of a
/// neighbouring problem) when it passes the optimality test, else the best feasible solution of every subset.
fn best_feasible(
    problem: &Problem,
    allowed: &[usize],
    hint: Option<&[usize]>,
) -> Option<(Vec<usize>, Solution)> {
    if let Some(set) = hint {
        if let Some(solution) = problem.solve(set) {
            if problem.is_optimal(set, &solution, allowed) {
                return Some((set.to_vec(), solution));
            }
        }
    }
    (1u32..1 << allowed.len())
        .filter_map(|mask| {
            let set: Vec<usize> = allowed
                .iter()
                .enumerate()
                .filter(|(b, _)| mask >> b & 1 == 1)
                .map(|(_, &j)| j)
                .collect();
            problem
                .solve(&set)
                .filter(|s| set.iter().all(|&j| s.p[j] >= 0.0))
                .map(|s| (set, s))
        })
        .min_by(|a, b| a.1.residual.total_cmp(&b.1.residual))
}

/// Fits the enabled terms (`enabled[j]` for Q, N, B, K, R) to `avar` at `tau`. Points with a non-finite or
/// non-positive AVAR (or EDF) are left out.
pub fn fit_noise(
    tau: &[f64],
    avar: &[f64],
    edf: Option<&[f64]>,
    enabled: [bool; 5],
) -> Result<NoiseFit, OptionError> {
    fit_noise_from(tau, avar, edf, enabled, None).map(|(fit, _)| fit)
}

/// `fit_noise`, trying first the terms of `hint` (a neighbouring curve's fit, as for consecutive DAVAR
/// windows); also returns the terms the fit kept.
pub(crate) fn fit_noise_from(
    tau: &[f64],
    avar: &[f64],
    edf: Option<&[f64]>,
    enabled: [bool; 5],
    hint: Option<&[usize]>,
) -> Result<(NoiseFit, Vec<usize>), OptionError> {
    if tau.len() != avar.len() || edf.is_some_and(|e| e.len() != tau.len()) {
        return Err(OptionError::new(
            "tau",
            "tau, avar (and edf) must have the same length",
        ));
    }
    if !enabled.iter().any(|&e| e) {
        return Err(OptionError::new(
            "terms",
            "choose at least one of Q, N, B, K, R",
        ));
    }
    let usable = |i: usize| {
        tau[i].is_finite()
            && tau[i] > 0.0
            && avar[i].is_finite()
            && avar[i] > 0.0
            && edf.is_none_or(|e| e[i].is_finite() && e[i] > 0.0)
    };
    let points: Vec<usize> = (0..tau.len()).filter(|&i| usable(i)).collect();
    if points.is_empty() {
        return Err(OptionError::new(
            "avar",
            "no point with a finite, positive AVAR to fit",
        ));
    }
    let mut problem = Problem::new(
        points.iter().map(|&i| tau[i]).collect(),
        points.iter().map(|&i| avar[i]).collect(),
        edf.is_some(),
    );
    let dof = |i: usize| edf.map_or(1.0, |e| e[points[i]] / 2.0);
    let allowed: Vec<usize> = (0..5).filter(|&j| enabled[j]).collect();
    let mut variance: Vec<f64> = problem.avar.clone();
    let mut best = None;
    for _ in 0..REWEIGHTINGS {
        let weight: Vec<f64> = (0..points.len())
            .map(|i| dof(i) / (variance[i] * variance[i]))
            .collect();
        problem.weigh(&weight);
        let round_hint = best
            .as_ref()
            .map(|(set, _): &(Vec<usize>, Solution)| &set[..])
            .or(hint);
        let Some((set, solution)) = best_feasible(&problem, &allowed, round_hint) else {
            break;
        };
        let model: Vec<f64> = problem
            .tau
            .iter()
            .map(|&t| (0..5).map(|j| solution.p[j] * basis(j, t)).sum())
            .collect();
        // Where the model vanishes (a term-less stretch), keep the measured value as the variance.
        variance = model
            .iter()
            .zip(&problem.avar)
            .map(|(&m, &a)| if m > 0.0 { m } else { a })
            .collect();
        best = Some((set, solution));
    }
    let best = best.ok_or_else(|| {
        OptionError::new(
            "avar",
            "the points do not determine any of the chosen terms",
        )
    })?;
    let (set, solution) = best;
    let dof = problem.tau.len().saturating_sub(set.len());
    // With relative weights the covariance is scaled by the residual variance.
    let variance_scale = if problem.absolute {
        1.0
    } else if dof > 0 {
        solution.residual / dof as f64
    } else {
        f64::NAN
    };
    // Terms left at zero: the one-sigma room the data leave for them, from the fit that includes them.
    let full = problem.solve(&allowed);
    let mut fit = NoiseFit {
        coefficients: [0.0; 5],
        errors: [0.0; 5],
        fitted: Vec::with_capacity(tau.len()),
    };
    for j in 0..5 {
        if !enabled[j] {
            continue;
        }
        let c = solution.p[j].sqrt();
        fit.coefficients[j] = c;
        fit.errors[j] = if set.contains(&j) {
            // Delta method on c = √p.
            (solution.covariance[j][j] * variance_scale).sqrt() / (2.0 * c)
        } else {
            full.as_ref().map_or(f64::NAN, |f| {
                (f.covariance[j][j] * variance_scale).sqrt().sqrt()
            })
        };
    }
    fit.fitted = tau
        .iter()
        .map(|&t| (0..5).map(|j| solution.p[j] * basis(j, t)).sum())
        .collect();
    Ok((fit, set))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(c: [f64; 5], tau: f64) -> f64 {
        (0..5).map(|j| c[j] * c[j] * basis(j, tau)).sum()
    }

    fn taus() -> Vec<f64> {
        (0..40).map(|i| 0.01 * 1.4f64.powi(i)).collect()
    }

    #[test]
    fn exact_curves_give_back_their_terms_alone_and_together() {
        let tau = taus();
        let cases = [
            [0.5, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.7, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.3, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.02, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1e-3],
            [0.05, 0.7, 0.3, 0.02, 1e-4],
        ];
        for c in cases {
            let avar: Vec<f64> = tau.iter().map(|&t| model(c, t)).collect();
            let fit = fit_noise(&tau, &avar, None, [true; 5]).unwrap();
            for j in 0..5 {
                assert!(
                    (fit.coefficients[j] - c[j]).abs()
                        <= 1e-6 * c.iter().cloned().fold(0.0, f64::max),
                    "{c:?}: {:?}",
                    fit.coefficients
                );
            }
            for (f, a) in fit.fitted.iter().zip(&avar) {
                assert!((f / a - 1.0).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn terms_can_be_switched_off_and_bad_input_is_named() {
        let tau = taus();
        let avar: Vec<f64> = tau
            .iter()
            .map(|&t| model([0.0, 0.7, 0.3, 0.0, 0.0], t))
            .collect();
        let fit = fit_noise(&tau, &avar, None, [false, true, false, false, false]).unwrap();
        assert_eq!(fit.coefficients[2], 0.0);
        assert!(
            fit.coefficients[1] > 0.7,
            "N absorbs what B would have explained"
        );
        assert_eq!(
            fit_noise(&tau, &avar[1..], None, [true; 5])
                .unwrap_err()
                .option,
            "tau"
        );
        assert_eq!(
            fit_noise(&tau, &avar, None, [false; 5]).unwrap_err().option,
            "terms"
        );
        assert_eq!(
            fit_noise(&[1.0], &[f64::NAN], None, [true; 5])
                .unwrap_err()
                .option,
            "avar"
        );
    }
}

/// The classic readings off an ADEV curve that datasheets quote (IEEE Std 952-1997, Annex C): the angle random
/// walk read on the −½ slope at τ = 1 s, and the bias instability as the flat minimum over 0.664 (= √(2 ln2/π)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineReadings {
    /// σ(τ = 1 s)·√(1 s), log-log interpolated (NaN when the curve does not span 1 s), in unit·√s.
    pub arw: f64,
    /// min σ / 0.664, in the rate's unit, and the τ of that minimum.
    pub bias_instability: f64,
    pub bias_tau: f64,
}

pub fn line_readings(tau: &[f64], adev: &[f64]) -> LineReadings {
    let points: Vec<(f64, f64)> = tau
        .iter()
        .zip(adev)
        .filter(|(t, a)| t.is_finite() && **t > 0.0 && a.is_finite() && **a > 0.0)
        .map(|(&t, &a)| (t, a))
        .collect();
    let arw = points
        .windows(2)
        .find(|p| p[0].0 <= 1.0 && 1.0 <= p[1].0)
        .map_or(f64::NAN, |p| {
            let ((t0, a0), (t1, a1)) = (p[0], p[1]);
            if t1 == t0 {
                return a0;
            }
            let f = (1.0f64.ln() - t0.ln()) / (t1.ln() - t0.ln());
            (a0.ln() + f * (a1.ln() - a0.ln())).exp()
        });
    let (bias_tau, minimum) = points
        .iter()
        .copied()
        .fold((f64::NAN, f64::INFINITY), |best, p| {
            if p.1 < best.1 {
                p
            } else {
                best
            }
        });
    let flat = (2.0 * std::f64::consts::LN_2 / std::f64::consts::PI).sqrt();
    LineReadings {
        arw,
        bias_instability: if minimum.is_finite() {
            minimum / flat
        } else {
            f64::NAN
        },
        bias_tau,
    }
}

#[cfg(test)]
mod line_tests {
    use super::*;

    #[test]
    fn readings_off_a_white_plus_flicker_curve() {
        // σ² = N²/τ + (2 ln2/π) B², N = 0.1, B = 0.02: σ(1 s) ≈ N, and the flat floor is B·0.664.
        let tau: Vec<f64> = (0..40).map(|i| 0.01 * 1.5f64.powi(i)).collect();
        let adev: Vec<f64> = tau
            .iter()
            .map(|t| (0.01 / t + 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI * 4e-4).sqrt())
            .collect();
        let r = line_readings(&tau, &adev);
        let exact = (0.01f64 + 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI * 4e-4).sqrt();
        assert!((r.arw / exact - 1.0).abs() < 1e-3, "{} vs {exact}", r.arw);
        assert!(
            (r.bias_instability / 0.02 - 1.0).abs() < 0.02,
            "{}",
            r.bias_instability
        );
        assert_eq!(
            r.bias_tau,
            *tau.last().unwrap(),
            "a flat curve keeps falling towards its floor"
        );
        assert!(line_readings(&[10.0, 20.0], &[1.0, 0.5]).arw.is_nan());
    }
}
