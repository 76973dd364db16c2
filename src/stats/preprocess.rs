//! Preprocessing before any deviation, as Stable32 offers it (W. Riley, "Handbook of Frequency Stability Analysis",
//! NIST SP 1065 §8.1–8.3, and Stable32's Drift and Check functions), each step applied in order and logged with
//! what it removed:
//!
//! - `Offset`: the mean frequency removed (on phase: the least-squares line).
//! - `Drift`: a frequency drift model fitted by least squares and removed: linear y = a + b·t, quadratic
//!   y = a + b·t + c·t², log y = a·ln(b·t + 1) + c, diffusion y = a + b·√(t + c) (SP 1065 §8.3); on phase, the
//!   quadratic x = a + b·t + c·t², which is a linear frequency drift. The log and diffusion models are linear in
//!   two coefficients and searched over the third; each coefficient's σ is from the residuals and the Jacobian,
//!   s²·(JᵀJ)⁻¹.
//! - `Outliers`: frequency values with |y − median| > k·MAD/0.6745 (MAD = median |y − median|; 0.6745 makes it the
//!   σ of Gaussian data) become missing samples, counted and listed (on phase: the phase point after the
//!   outlying frequency). The median needs the whole record: this is an operation on a record held in memory.
//! - `Average`: non-overlapping means of `factor` samples (τ0 × factor; a mean with a missing sample is missing);
//!   on phase, every factor-th point.
//!
//! Time is t = j·τ0 from the first sample.

use super::input::InputKind;
use crate::OptionError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriftModel {
    Linear,
    Quadratic,
    Log,
    Diffusion,
}

impl DriftModel {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        Ok(match name {
            "linear" => Self::Linear,
            "quadratic" => Self::Quadratic,
            "log" => Self::Log,
            "diffusion" => Self::Diffusion,
            other => {
                return Err(OptionError::new(
                    "model",
                    format!("unknown drift model \"{other}\"; expected linear, quadratic, log or diffusion"),
                ))
            }
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Quadratic => "quadratic",
            Self::Log => "log",
            Self::Diffusion => "diffusion",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    Offset,
    Drift(DriftModel),
    Outliers { k: f64 },
    Average { factor: usize },
}

/// What a step removed.
#[derive(Debug, Clone, PartialEq)]
pub enum Logged {
    Offset { mean: f64 },
    /// The model's coefficients a, b, c (c absent for linear) and their one-sigma errors.
    Drift { model: DriftModel, coefficients: Vec<f64>, sigma: Vec<f64> },
    Outliers { k: f64, median: f64, mad: f64, threshold: f64, indices: Vec<usize> },
    Average { factor: usize, tau0: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Preprocessed {
    pub data: Vec<f64>,
    pub tau0: f64,
    pub log: Vec<Logged>,
}

/// The record of `input` kind (rate, frequency, increment as rates; angle, phase as phase) through `steps`.
pub fn preprocess(data: &[f64], tau0: f64, input: InputKind, steps: &[Step]) -> Result<Preprocessed, OptionError> {
    if !(tau0.is_finite() && tau0 > 0.0) {
        return Err(OptionError::new("tau0", format!("must be a positive number of seconds (got {tau0})")));
    }
    let phase = matches!(input, InputKind::Angle);
    // Increments are rates times τ0: every step acts on them alike but averaging, which sums them.
    let increments = matches!(input, InputKind::Increment);
    let mut out = Preprocessed { data: data.to_vec(), tau0, log: Vec::new() };
    for step in steps {
        let logged = match *step {
            Step::Offset if phase => {
                let fit = least_squares(&out.data, out.tau0, DriftModel::Linear)?;
                remove(&mut out.data, out.tau0, &fit);
                Logged::Offset { mean: fit.coefficients[1] }
            }
            Step::Offset => {
                let finite: Vec<f64> = out.data.iter().copied().filter(|v| v.is_finite()).collect();
                if finite.is_empty() {
                    return Err(OptionError::new("steps", "offset: the record has no sample"));
                }
                let mean = finite.iter().sum::<f64>() / finite.len() as f64;
                out.data.iter_mut().for_each(|v| *v -= mean);
                Logged::Offset { mean }
            }
            Step::Drift(model) => {
                if phase && model != DriftModel::Quadratic {
                    return Err(OptionError::new(
                        "model",
                        format!(
                            "drift \"{}\" is a frequency model: on phase data the quadratic removes a linear frequency drift",
                            model.name()
                        ),
                    ));
                }
                let fit = least_squares(&out.data, out.tau0, model)?;
                remove(&mut out.data, out.tau0, &fit);
                Logged::Drift { model, coefficients: fit.coefficients, sigma: fit.sigma }
            }
            Step::Outliers { k } => {
                if !(k.is_finite() && k > 0.0) {
                    return Err(OptionError::new("k", format!("must be a positive number of MADs (got {k})")));
                }
                outliers(&mut out.data, out.tau0, k, phase)?
            }
            Step::Average { factor } => {
                if factor == 0 {
                    return Err(OptionError::new("factor", "must be a whole number ≥ 1"));
                }
                out.data = if phase {
                    out.data.iter().step_by(factor).copied().collect()
                } else {
                    let scale = if increments { factor as f64 } else { 1.0 };
                    out.data
                        .chunks_exact(factor)
                        .map(|c| scale * c.iter().sum::<f64>() / factor as f64)
                        .collect()
                };
                out.tau0 *= factor as f64;
                Logged::Average { factor, tau0: out.tau0 }
            }
        };
        out.log.push(logged);
    }
    Ok(out)
}

struct Fit {
    model: DriftModel,
    coefficients: Vec<f64>,
    sigma: Vec<f64>,
}

impl Fit {
    fn at(&self, t: f64) -> f64 {
        model_at(self.model, &self.coefficients, t)
    }
}

fn model_at(model: DriftModel, c: &[f64], t: f64) -> f64 {
    match model {
        DriftModel::Linear => c[0] + c[1] * t,
        DriftModel::Quadratic => c[0] + c[1] * t + c[2] * t * t,
        DriftModel::Log => c[0] * (c[1] * t + 1.0).ln() + c[2],
        DriftModel::Diffusion => c[0] + c[1] * (t + c[2]).sqrt(),
    }
}

fn remove(data: &mut [f64], tau0: f64, fit: &Fit) {
    for (j, v) in data.iter_mut().enumerate() {
        *v -= fit.at(j as f64 * tau0);
    }
}

/// Solves the normal equations of `columns` (each a basis over the points) against `y`: the coefficients, the
/// residual sum of squares and (JᵀJ)⁻¹; None where they are singular.
fn linear_fit(columns: &[Vec<f64>], y: &[f64]) -> Option<(Vec<f64>, f64, Vec<Vec<f64>>)> {
    let p = columns.len();
    let mut a = vec![vec![0.0; 2 * p]; p];
    let mut rhs = vec![0.0; p];
    for i in 0..p {
        for j in 0..p {
            a[i][j] = columns[i].iter().zip(&columns[j]).map(|(x, z)| x * z).sum();
        }
        a[i][p + i] = 1.0;
        rhs[i] = columns[i].iter().zip(y).map(|(x, z)| x * z).sum();
    }
    // Gauss–Jordan with partial pivoting on [JᵀJ | I].
    let mut b = rhs;
    for col in 0..p {
        let pivot = (col..p).max_by(|&r, &s| a[r][col].abs().total_cmp(&a[s][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let d = a[col][col];
        a[col].iter_mut().for_each(|v| *v /= d);
        b[col] /= d;
        for r in 0..p {
            if r != col {
                let f = a[r][col];
                let row = a[col].clone();
                a[r].iter_mut().zip(&row).for_each(|(v, w)| *v -= f * w);
                b[r] -= f * b[col];
            }
        }
    }
    let inverse: Vec<Vec<f64>> = a.iter().map(|row| row[p..].to_vec()).collect();
    let residual = (0..y.len())
        .map(|i| {
            let model: f64 = (0..p).map(|j| b[j] * columns[j][i]).sum();
            (y[i] - model).powi(2)
        })
        .sum();
    Some((b, residual, inverse))
}

/// The coefficients' σ from the residual variance and the Jacobian's (JᵀJ)⁻¹ at the fit.
fn sigmas(jacobian: &[Vec<f64>], residual: f64, points: usize) -> Vec<f64> {
    let p = jacobian.len();
    let s2 = residual / (points.saturating_sub(p).max(1)) as f64;
    let zeros = vec![0.0; points];
    match linear_fit(jacobian, &zeros) {
        Some((_, _, inverse)) => (0..p).map(|i| (s2 * inverse[i][i]).sqrt()).collect(),
        None => vec![f64::NAN; p],
    }
}

fn least_squares(data: &[f64], tau0: f64, model: DriftModel) -> Result<Fit, OptionError> {
    let (t, y): (Vec<f64>, Vec<f64>) = data
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .map(|(j, v)| (j as f64 * tau0, *v))
        .unzip();
    let needed = match model {
        DriftModel::Linear => 2,
        _ => 3,
    };
    if t.len() <= needed {
        return Err(OptionError::new(
            "steps",
            format!("drift {}: the record has {} samples, too few to fit it", model.name(), t.len()),
        ));
    }
    let singular = || OptionError::new("steps", format!("drift {}: the fit is singular on this record", model.name()));
    let ones = vec![1.0; t.len()];
    let fit = |coefficients: Vec<f64>, jacobian: Vec<Vec<f64>>, residual: f64| Fit {
        model,
        sigma: sigmas(&jacobian, residual, t.len()),
        coefficients,
    };
    match model {
        DriftModel::Linear | DriftModel::Quadratic => {
            let mut columns = vec![ones, t.clone()];
            if model == DriftModel::Quadratic {
                columns.push(t.iter().map(|x| x * x).collect());
            }
            let (c, residual, inverse) = linear_fit(&columns, &y).ok_or_else(singular)?;
            let s2 = residual / (t.len() - columns.len()) as f64;
            let sigma = (0..c.len()).map(|i| (s2 * inverse[i][i]).sqrt()).collect();
            Ok(Fit { model, coefficients: c, sigma })
        }
        DriftModel::Log => {
            // y = a·ln(b·t + 1) + c: for each b the best a, c are linear; b searched on a log scale, then refined.
            let span = t.last().copied().unwrap_or(1.0).max(tau0);
            let at = |b: f64| {
                let column: Vec<f64> = t.iter().map(|x| (b * x + 1.0).ln()).collect();
                linear_fit(&[column, ones.clone()], &y).map(|(c, r, _)| (r, c))
            };
            let b = search(|lb| at(lb.exp()).map_or(f64::INFINITY, |(r, _)| r), (1e-3 / span).ln(), (1e6 / span).ln()).exp();
            let (residual, c) = at(b).ok_or_else(singular)?;
            let (a, c0) = (c[0], c[1]);
            let jacobian = vec![
                t.iter().map(|x| (b * x + 1.0).ln()).collect(),
                t.iter().map(|x| a * x / (b * x + 1.0)).collect(),
                ones.clone(),
            ];
            Ok(fit(vec![a, b, c0], jacobian, residual))
        }
        DriftModel::Diffusion => {
            // y = a + b·√(t + c), c ≥ 0: for each c the best a, b are linear; c searched on a log scale.
            let span = t.last().copied().unwrap_or(1.0).max(tau0);
            let at = |c: f64| {
                let column: Vec<f64> = t.iter().map(|x| (x + c).sqrt()).collect();
                linear_fit(&[ones.clone(), column], &y).map(|(k, r, _)| (r, k))
            };
            let c = search(|lc| at(lc.exp()).map_or(f64::INFINITY, |(r, _)| r), (1e-6 * span).ln(), (1e3 * span).ln()).exp();
            let (residual, k) = at(c).ok_or_else(singular)?;
            let (a, b) = (k[0], k[1]);
            let jacobian = vec![
                ones.clone(),
                t.iter().map(|x| (x + c).sqrt()).collect(),
                t.iter().map(|x| b / (2.0 * (x + c).sqrt())).collect(),
            ];
            Ok(fit(vec![a, b, c], jacobian, residual))
        }
    }
}

/// The minimum of `f` over [lo, hi]: a grid of 64 points, then golden-section search around the best.
fn search(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let n = 64;
    let x = |i: usize| lo + (hi - lo) * i as f64 / n as f64;
    let best = (0..=n).min_by(|&i, &j| f(x(i)).total_cmp(&f(x(j)))).unwrap_or(0);
    let (mut a, mut b) = (x(best.saturating_sub(1)), x((best + 1).min(n)));
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    (a + b) / 2.0
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

fn outliers(data: &mut [f64], tau0: f64, k: f64, phase: bool) -> Result<Logged, OptionError> {
    let frequency: Vec<f64> = if phase {
        data.windows(2).map(|w| (w[1] - w[0]) / tau0).collect()
    } else {
        data.to_vec()
    };
    let mut finite: Vec<f64> = frequency.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return Err(OptionError::new("steps", "outliers: the record has no sample"));
    }
    let med = median(&mut finite);
    let mut deviations: Vec<f64> = finite.iter().map(|v| (v - med).abs()).collect();
    let mad = median(&mut deviations);
    let threshold = k * mad / 0.6745;
    let indices: Vec<usize> = frequency
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite() && (*v - med).abs() > threshold)
        .map(|(j, _)| j)
        .collect();
    for &j in &indices {
        data[if phase { j + 1 } else { j }] = f64::NAN;
    }
    Ok(Logged::Outliers { k, median: med, mad, threshold, indices })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(data: &[f64], input: InputKind, steps: &[Step]) -> Preprocessed {
        preprocess(data, 0.5, input, steps).unwrap()
    }

    #[test]
    fn exact_drifts_are_removed_with_their_coefficients() {
        let t = |j: usize| j as f64 * 0.5;
        let cases: [(DriftModel, Vec<f64>, Box<dyn Fn(f64) -> f64>); 4] = [
            (DriftModel::Linear, vec![3.0, 0.25], Box::new(|t| 3.0 + 0.25 * t)),
            (DriftModel::Quadratic, vec![1.0, -0.5, 0.01], Box::new(|t| 1.0 - 0.5 * t + 0.01 * t * t)),
            (DriftModel::Log, vec![2.0, 0.3, 1.5], Box::new(|t| 2.0 * (0.3 * t + 1.0).ln() + 1.5)),
            (DriftModel::Diffusion, vec![-1.0, 0.7, 20.0], Box::new(|t| -1.0 + 0.7 * (t + 20.0).sqrt())),
        ];
        for (model, want, f) in cases {
            // A little alternating noise so that the σ are finite.
            let y: Vec<f64> = (0..2000).map(|j| f(t(j)) + if j % 2 == 0 { 1e-6 } else { -1e-6 }).collect();
            let out = run(&y, InputKind::Rate, &[Step::Drift(model)]);
            let Logged::Drift { coefficients, sigma, .. } = &out.log[0] else { panic!() };
            for (i, (g, w)) in coefficients.iter().zip(&want).enumerate() {
                assert!((g - w).abs() <= 1e-4 * w.abs().max(1.0), "{model:?} coefficient {i}: {g} vs {w}");
                assert!(sigma[i].is_finite() && sigma[i] < 1e-3 * w.abs().max(1.0), "{model:?} σ {i}: {}", sigma[i]);
            }
            assert!(out.data.iter().all(|v| v.abs() < 1e-5), "{model:?} leaves only the noise");
        }
        // On phase, the quadratic is a linear frequency drift; the others are refused.
        let x: Vec<f64> = (0..500).map(|j| 2.0 + 0.1 * t(j) + 0.003 * t(j) * t(j)).collect();
        let out = run(&x, InputKind::Angle, &[Step::Drift(DriftModel::Quadratic)]);
        assert!(out.data.iter().all(|v| v.abs() < 1e-9));
        assert_eq!(preprocess(&x, 0.5, InputKind::Angle, &[Step::Drift(DriftModel::Log)]).unwrap_err().option, "model");
    }

    #[test]
    fn offset_outliers_and_averaging() {
        let mut y: Vec<f64> = crate::simulate::white(10_000, 1.0, 3).iter().map(|v| v + 7.0).collect();
        for (j, v) in [(17, 40.0), (5000, -30.0), (9999, 12.0)] {
            y[j] = v;
        }
        y[300] = f64::NAN;
        let out = run(&y, InputKind::Rate, &[Step::Offset, Step::Outliers { k: 5.0 }, Step::Average { factor: 10 }]);
        let Logged::Offset { mean } = out.log[0] else { panic!() };
        assert!((mean - 7.0).abs() < 0.05);
        let Logged::Outliers { indices, .. } = &out.log[1] else { panic!() };
        assert_eq!(indices, &[17, 5000, 9999]);
        assert_eq!((out.data.len(), out.tau0), (1000, 5.0));
        assert!(out.data[1].is_nan() && out.data[30].is_nan() && out.data[500].is_nan() && out.data[2].is_finite());
        assert_eq!(out.log[2], Logged::Average { factor: 10, tau0: 5.0 });
        // Increments average to their sum over the longer interval.
        let inc = run(&[1.0, 2.0, 3.0, 4.0], InputKind::Increment, &[Step::Average { factor: 2 }]);
        assert_eq!(inc.data, [3.0, 7.0]);
        assert_eq!(preprocess(&y, 0.5, InputKind::Rate, &[Step::Average { factor: 0 }]).unwrap_err().option, "factor");
    }

    #[test]
    fn clean_white_noise_has_no_outliers_at_five_mads() {
        let seeds = 200;
        let flagged = (0..seeds)
            .filter(|&seed| {
                let y = crate::simulate::white(10_000, 1.0, 700 + seed);
                let out = run(&y, InputKind::Rate, &[Step::Outliers { k: 5.0 }]);
                matches!(&out.log[0], Logged::Outliers { indices, .. } if !indices.is_empty())
            })
            .count();
        assert!(flagged * 100 <= seeds as usize, "{flagged} of {seeds} clean records flagged");
    }
}
