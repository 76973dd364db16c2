//! How a per-window value (N, B, an ADEV at one τ) follows the temperature: the least-squares slope per °C with
//! its σ, and Spearman's rank correlation with its p-value.
//!
//! DAVAR windows overlap when the step is shorter than the window, and a value of overlapping windows is a moving
//! average of the same terms: its errors are correlated with the triangle autocorrelation max(0, 1 − k·step/W)
//! at a lag of k windows. For a smooth regressor (a temperature drifts over many windows) that inflates the
//! slope's variance by 1 + 2·Σ_k (1 − k·step/W) ≈ W/step, and the rank correlation has the evidence of the
//! independent (non-overlapping) windows only: ⌊(n − 1)·step/W⌋ + 1 of them.

use statrs::distribution::{ContinuousCDF, StudentsT};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemperatureEffect {
    /// d(value)/d(temperature), in the value's unit per °C, and its one-sigma error.
    pub slope: f64,
    pub slope_err: f64,
    /// Spearman's rank correlation over the windows, and its two-sided p-value from the independent windows.
    pub rho: f64,
    pub p: f64,
    /// The independent windows the p-value and the error count.
    pub independent: f64,
    /// Windows with both a temperature and a value.
    pub windows: usize,
}

/// The variance inflation of overlapping windows (window W, step s, both in samples): 1 + 2·Σ_{k≥1} (1 − k·s/W)⁺.
fn overlap_inflation(window: f64, step: f64) -> f64 {
    let lags = (window / step).ceil() as u64;
    1.0 + 2.0
        * (1..lags)
            .map(|k| (1.0 - k as f64 * step / window).max(0.0))
            .sum::<f64>()
}

/// Ranks, ties given their mean rank.
fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        let mean = (i + j) as f64 / 2.0 + 1.0;
        for &o in &order[i..=j] {
            ranks[o] = mean;
        }
        i = j + 1;
    }
    ranks
}

/// Pearson's correlation of two series.
fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    sxy / (sxx * syy).sqrt()
}

/// The effect of `temperature` (one mean per window) on `values` (one per window) for windows of `window`
/// samples every `step` samples; windows where either is NaN are left out.
pub fn temperature_effect(
    temperature: &[f64],
    values: &[f64],
    window: u64,
    step: u64,
) -> Result<TemperatureEffect, crate::OptionError> {
    if temperature.len() != values.len() {
        return Err(crate::OptionError::new(
            "values",
            format!(
                "one value per window: {} temperatures, {} values",
                temperature.len(),
                values.len()
            ),
        ));
    }
    if window == 0 || step == 0 {
        return Err(crate::OptionError::new(
            "window",
            "window and step must be positive numbers of samples",
        ));
    }
    let (t, v): (Vec<f64>, Vec<f64>) = temperature
        .iter()
        .zip(values)
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .map(|(t, v)| (*t, *v))
        .unzip();
    let n = t.len();
    let (w, s) = (window as f64, step as f64);
    // Windows whose starts lie W or more apart share no sample.
    let independent = if n == 0 {
        0.0
    } else {
        ((n - 1) as f64 * s / w).floor() + 1.0
    }
    .min(n as f64);
    let mut effect = TemperatureEffect {
        slope: f64::NAN,
        slope_err: f64::NAN,
        rho: f64::NAN,
        p: f64::NAN,
        independent,
        windows: n,
    };
    if n < 3 {
        return Ok(effect);
    }
    let nf = n as f64;
    let (mt, mv) = (t.iter().sum::<f64>() / nf, v.iter().sum::<f64>() / nf);
    let sxx: f64 = t.iter().map(|x| (x - mt) * (x - mt)).sum();
    if sxx > 0.0 {
        let sxy: f64 = t.iter().zip(&v).map(|(x, y)| (x - mt) * (y - mv)).sum();
        let slope = sxy / sxx;
        let residual: f64 = t
            .iter()
            .zip(&v)
            .map(|(x, y)| {
                let r = y - mv - slope * (x - mt);
                r * r
            })
            .sum();
        let inflation = if step < window {
            overlap_inflation(w, s)
        } else {
            1.0
        };
        effect.slope = slope;
        effect.slope_err = (residual / (nf - 2.0) / sxx * inflation).sqrt();
    }
    let rho = correlation(&ranks(&t), &ranks(&v));
    if rho.is_finite() {
        effect.rho = rho;
        let dof = independent - 2.0;
        effect.p = if dof < 1.0 {
            1.0
        } else if rho.abs() >= 1.0 {
            0.0
        } else {
            let statistic = rho * (dof / (1.0 - rho * rho)).sqrt();
            StudentsT::new(0.0, 1.0, dof)
                .map(|d| 2.0 * d.sf(statistic.abs()))
                .unwrap_or(f64::NAN)
        };
    }
    Ok(effect)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_gives_its_slope_and_overlap_counts_once() {
        let t: Vec<f64> = (0..50).map(|i| 20.0 + i as f64 * 0.5).collect();
        let v: Vec<f64> = t.iter().map(|x| 3.0 + 0.2 * x).collect();
        let e = temperature_effect(&t, &v, 1000, 1000).unwrap();
        assert!((e.slope - 0.2).abs() < 1e-12 && e.slope_err < 1e-12);
        assert_eq!((e.rho, e.p, e.independent), (1.0, 0.0, 50.0));
        // Windows a quarter of a window apart: 50 of them hold ⌊49/4⌋ + 1 = 13 independent ones.
        assert_eq!(temperature_effect(&t, &v, 1000, 250).unwrap().independent, 13.0);
        // 1 + 2·(0.75 + 0.5 + 0.25) = 4 = W/step.
        assert!((overlap_inflation(1000.0, 250.0) - 4.0).abs() < 1e-12);
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
        let gaps = [f64::NAN, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(temperature_effect(&gaps, &[1.0, 2.0, f64::NAN, 6.0, 8.0], 10, 10).unwrap().windows, 3);
        assert_eq!(temperature_effect(&t, &v[1..], 10, 10).unwrap_err().option, "values");
        assert!(temperature_effect(&t[..2], &v[..2], 10, 10).unwrap().slope.is_nan());
    }

    #[test]
    fn windows_binned_by_temperature_average_their_variance() {
        // Two τ; windows at 20, 21, 29 and 30 °C in two bins of 5 °C.
        let t = [20.0, 21.0, f64::NAN, 29.0, 30.0];
        let avar = [1.0, 4.0, 9.0, 16.0, 7.0, 7.0, 4.0, f64::NAN, 16.0, 1.0];
        let (centres, adev) = by_temperature(&t, &avar, 2, 2);
        assert_eq!(centres, [22.5, 27.5]);
        assert_eq!(adev[0], 5f64.sqrt()); // (1 + 9) / 2
        assert_eq!(adev[1], 10f64.sqrt()); // (4 + 16) / 2
        assert_eq!(adev[2], 10f64.sqrt()); // (4 + 16) / 2
        assert_eq!(adev[3], 1.0); // the NaN left out
        assert!(by_temperature(&[f64::NAN], &[1.0], 1, 4).0.is_empty());
    }
}

/// The DAVAR by temperature instead of time: the windows (`avar` rows of `taus`, one `temperature` each) put in
/// `bins` equal temperature bins over the range they span, each bin's AVAR the mean of its windows' at each τ
/// (NaN where a bin has none at a τ). Returns the bins' centres and their ADEV, row-major `[bin][tau]`.
pub fn by_temperature(temperature: &[f64], avar: &[f64], taus: usize, bins: usize) -> (Vec<f64>, Vec<f64>) {
    let finite: Vec<f64> = temperature.iter().copied().filter(|t| t.is_finite()).collect();
    if finite.is_empty() || taus == 0 || bins == 0 || avar.len() != temperature.len() * taus {
        return (Vec::new(), Vec::new());
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bins = if hi > lo { bins } else { 1 };
    let width = if hi > lo { (hi - lo) / bins as f64 } else { 1.0 };
    let mut sum = vec![0.0; bins * taus];
    let mut count = vec![0u32; bins * taus];
    for (row, &t) in avar.chunks_exact(taus).zip(temperature) {
        if !t.is_finite() {
            continue;
        }
        let bin = (((t - lo) / width) as usize).min(bins - 1);
        for (j, &v) in row.iter().enumerate() {
            if v.is_finite() {
                sum[bin * taus + j] += v;
                count[bin * taus + j] += 1;
            }
        }
    }
    let centres = (0..bins).map(|b| lo + (b as f64 + 0.5) * width).collect();
    let adev = sum
        .iter()
        .zip(&count)
        .map(|(s, &n)| if n > 0 { (s / n as f64).sqrt() } else { f64::NAN })
        .collect();
    (centres, adev)
}

/// The mean of a carried channel (a temperature) over each DAVAR window, as its samples stream: windows of
/// `window` samples every `step`, NaN samples left out (NaN where a window has none). The samples are summed in
/// blocks of gcd(window, step), and each window's sum slides by the blocks entering and leaving, recomputed from
/// its blocks every `RESUM_WINDOWS` windows so that rounding cannot build up.
pub struct WindowMeans {
    per_window: u64,
    per_step: u64,
    block: u64,
    /// Complete blocks from `first_block` on: (sum, valid samples).
    blocks: std::collections::VecDeque<(f64, u64)>,
    first_block: u64,
    filling: (f64, u64),
    in_block: u64,
    next_window: u64,
    /// The sum over the last window emitted, and the windows since it was recomputed.
    sum: (f64, u64),
    slid: u32,
    means: Vec<f64>,
}

const RESUM_WINDOWS: u32 = 1024;

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl WindowMeans {
    pub fn new(window: u64, step: u64) -> Self {
        let block = gcd(window.max(1), step.max(1));
        Self {
            per_window: window.max(1) / block,
            per_step: step.max(1) / block,
            block,
            blocks: std::collections::VecDeque::new(),
            first_block: 0,
            filling: (0.0, 0),
            in_block: 0,
            next_window: 0,
            sum: (0.0, 0),
            slid: RESUM_WINDOWS,
            means: Vec::new(),
        }
    }

    pub fn push(&mut self, samples: &[f64]) {
        for &x in samples {
            if x.is_finite() {
                self.filling.0 += x;
                self.filling.1 += 1;
            }
            self.in_block += 1;
            if self.in_block == self.block {
                self.blocks.push_back(std::mem::take(&mut self.filling));
                self.in_block = 0;
                self.emit();
            }
        }
    }

    fn emit(&mut self) {
        loop {
            let start = self.next_window * self.per_step;
            let end = start + self.per_window;
            if end > self.first_block + self.blocks.len() as u64 {
                return;
            }
            let at = |b: u64| self.blocks[(b - self.first_block) as usize];
            let slides = self.next_window > 0 && self.per_step < self.per_window && self.slid < RESUM_WINDOWS;
            if slides {
                for b in start - self.per_step..start {
                    self.sum.0 -= at(b).0;
                    self.sum.1 -= at(b).1;
                }
                for b in end - self.per_step..end {
                    self.sum.0 += at(b).0;
                    self.sum.1 += at(b).1;
                }
                self.slid += 1;
            } else {
                self.sum = (start..end).fold((0.0, 0), |s, b| (s.0 + at(b).0, s.1 + at(b).1));
                self.slid = 0;
            }
            self.means.push(if self.sum.1 > 0 {
                self.sum.0 / self.sum.1 as f64
            } else {
                f64::NAN
            });
            // Keep the window just emitted's blocks: the next slides off its first ones.
            while self.first_block < start {
                self.blocks.pop_front();
                self.first_block += 1;
            }
            self.next_window += 1;
        }
    }

    /// The means of the windows completed since the last take, in window order.
    pub fn take(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.means)
    }
}

#[cfg(test)]
mod window_mean_tests {
    use super::*;

    #[test]
    fn window_means_equal_the_direct_means_for_any_chunking() {
        let x: Vec<f64> = (0..20_000)
            .map(|i| if i % 97 == 5 { f64::NAN } else { 20.0 + (i as f64 * 0.01).sin() + i as f64 * 1e-3 })
            .collect();
        for (window, step) in [(1000, 30), (1000, 1), (300, 300), (200, 500), (1001, 7)] {
            let direct: Vec<f64> = (0..)
                .map(|k| k * step)
                .take_while(|s| s + window <= x.len())
                .map(|s| {
                    let valid: Vec<f64> = x[s..s + window].iter().copied().filter(|v| v.is_finite()).collect();
                    valid.iter().sum::<f64>() / valid.len() as f64
                })
                .collect();
            for chunk in [1, 333, x.len()] {
                let mut means = WindowMeans::new(window as u64, step as u64);
                let mut got = Vec::new();
                for part in x.chunks(chunk) {
                    means.push(part);
                    got.extend(means.take());
                }
                assert_eq!(got.len(), direct.len(), "W {window} step {step}");
                for (a, b) in got.iter().zip(&direct) {
                    assert!((a - b).abs() < 1e-11, "W {window} step {step}: {a} vs {b}");
                }
            }
        }
        let mut empty = WindowMeans::new(10, 10);
        empty.push(&[f64::NAN; 10]);
        assert!(empty.take()[0].is_nan());
    }
}
