//! The estimator family of Stable32 and AllanTools (NIST SP 1065, "Handbook of Frequency Stability Analysis",
//! Riley 2008), each in its own file, on the phase (angle) record: `x[j]`, `j = 0..N−1`, `x[j+1] − x[j] = w[j]·τ0`.
//! `stability()` gives one estimator at the requested averaging factors, with its term counts, the noise type
//! at each τ and confidence intervals from the estimator's own EDF.

mod allan;
mod comparison;
mod extension;
mod folded;
mod hadamard;
mod modified;
mod parabolic;
mod theo1;
mod tie;
mod total;
mod total_modified;

pub use comparison::{gcodev, three_cornered_hat, Codeviation, ThreeCorneredHat};

use crate::stats::uncertainty::edf::{
    edf_greenhall, identify_noise, CiModel, Variance, ALLAN, CONFIDENCE, HADAMARD, MODIFIED_ALLAN, OVERLAPPING_ALLAN,
    OVERLAPPING_HADAMARD,
};
use super::input::{to_rate, InputKind};
use super::taus::TauGrid;
use super::GapPolicy;
use crate::OptionError;

/// The estimators `stability()` computes (Stable32's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimator {
    Adev,
    Oadev,
    Mdev,
    Tdev,
    Hdev,
    Ohdev,
    Totdev,
    Mtotdev,
    Ttotdev,
    Htotdev,
    Theo1,
    /// Thêo1's hybrid with the Allan deviation (NIST SP 1065 §5.2.16).
    Theoh,
    /// The parabolic deviation.
    Pdev,
    Mtie,
    Tierms,
}

impl Estimator {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        Ok(match name {
            "adev" => Self::Adev,
            "oadev" => Self::Oadev,
            "mdev" => Self::Mdev,
            "tdev" => Self::Tdev,
            "hdev" => Self::Hdev,
            "ohdev" => Self::Ohdev,
            "totdev" => Self::Totdev,
            "mtotdev" => Self::Mtotdev,
            "ttotdev" => Self::Ttotdev,
            "htotdev" => Self::Htotdev,
            "theo1" => Self::Theo1,
            "theoh" => Self::Theoh,
            "pdev" => Self::Pdev,
            "mtie" => Self::Mtie,
            "tierms" => Self::Tierms,
            other => {
                return Err(OptionError::new(
                    "estimator",
                    format!("unknown estimator \"{other}\"; expected adev, oadev, mdev, tdev, hdev, ohdev, totdev, mtotdev, ttotdev, htotdev, theo1, theoh, pdev, mtie or tierms"),
                ))
            }
        })
    }

    /// The largest averaging factor with at least one term for `n` phase points.
    fn max_m(self, n: usize) -> usize {
        let n = n.max(1);
        match self {
            Self::Adev | Self::Oadev | Self::Totdev | Self::Pdev => (n - 1) / 2,
            Self::Mdev | Self::Tdev | Self::Mtotdev | Self::Ttotdev => n / 3,
            Self::Hdev | Self::Ohdev | Self::Htotdev => (n - 1) / 3,
            Self::Mtie | Self::Tierms | Self::Theo1 | Self::Theoh => n - 1,
        }
    }

    /// Terms at averaging factor m of a record of `n` phase points without gaps (Stable32's N for its B1 ratio).
    fn terms(self, n: usize, m: usize) -> u64 {
        let decimated = (n.saturating_sub(1)) / m.max(1) + 1;
        (match self {
            Self::Adev => decimated.saturating_sub(2),
            Self::Oadev => n.saturating_sub(2 * m),
            Self::Pdev => n.saturating_sub(2 * m.max(1)),
            Self::Mdev | Self::Tdev | Self::Mtotdev | Self::Ttotdev => {
                (n + 1).saturating_sub(3 * m)
            }
            Self::Htotdev => n.saturating_sub(3 * m),
            Self::Hdev => decimated.saturating_sub(3),
            Self::Ohdev => n.saturating_sub(3 * m),
            Self::Totdev => n.saturating_sub(2),
            Self::Mtie => n,
            Self::Tierms => n.saturating_sub(m),
            Self::Theo1 => n.saturating_sub(m) * (m / 2),
            // The Allan part's; the Thêo1 part is counted by theo1's own terms where it is used.
            Self::Theoh => n.saturating_sub(2 * m),
        }) as u64
    }

    /// The variance whose Greenhall EDF the interval uses.
    fn variance(self) -> Option<Variance> {
        match self {
            Self::Adev => Some(ALLAN),
            Self::Oadev => Some(OVERLAPPING_ALLAN),
            // PVAR is a least-squares (parabolic) weighting of the phase, close to MVAR's triangular one: its
            // EDF is taken as MVAR's (Vernotte et al. 2016 find the two within a few % for every noise type).
            Self::Mdev | Self::Tdev | Self::Pdev => Some(MODIFIED_ALLAN),
            Self::Hdev => Some(HADAMARD),
            Self::Ohdev => Some(OVERLAPPING_HADAMARD),
            // The total family and Thêo1 have published EDFs of their own (`interval_edf`).
            _ => None,
        }
    }
}

#[derive(Debug, Clone)]
pub struct StabilityOptions {
    pub tau0: f64,
    pub estimator: Estimator,
    pub input: InputKind,
    pub taus: TauGrid,
    pub ci: bool,
    pub confidence: f64,
    pub ci_model: CiModel,
    pub gaps: GapPolicy,
    /// Remove the noise-dependent bias of HTOTDEV and Thêo1 (TheoBR), as Stable32 does by default.
    pub bias_correction: bool,
}

impl StabilityOptions {
    pub fn new(tau0: f64, estimator: Estimator) -> Self {
        Self {
            tau0,
            estimator,
            input: InputKind::Rate,
            taus: TauGrid::Octave,
            ci: true,
            confidence: CONFIDENCE,
            ci_model: CiModel::Exact,
            gaps: GapPolicy::Omit,
            bias_correction: true,
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct StabilityResult {
    pub m: Vec<u32>,
    pub tau: Vec<f64>,
    /// The deviation; TDEV, MTIE and TIE rms in the angle (phase) unit, the others in the rate unit.
    pub dev: Vec<f64>,
    pub terms: Vec<u64>,
    pub edf: Vec<f64>,
    pub dev_lo: Vec<f64>,
    pub dev_hi: Vec<f64>,
    pub alpha: Vec<i32>,
}

/// The phase record with its missing rate samples: `missing[j]` counts those among `w[0..j)`, so phase points
/// `a < b` are joined by valid data exactly when `missing[a] == missing[b]`.
pub(crate) struct Phase {
    pub x: Vec<f64>,
    pub missing: Vec<u32>,
    pub tau0: f64,
}

impl Phase {
    fn from_rate(rate: &[f64], tau0: f64, gaps: GapPolicy) -> Self {
        let mut x = Vec::with_capacity(rate.len() + 1);
        let mut missing = Vec::with_capacity(rate.len() + 1);
        let (mut at, mut lost) = (0.0, 0u32);
        x.push(at);
        missing.push(lost);
        for &w in rate {
            if w.is_nan() {
                // "zero" counts a lost sample as a zero rate (the paper's improved DAVAR), "omit" drops the terms
                // that span it.
                if gaps == GapPolicy::Omit {
                    lost += 1;
                }
            } else {
                at += w * tau0;
            }
            x.push(at);
            missing.push(lost);
        }
        Self { x, missing, tau0 }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// No rate sample is missing between phase points `a ≤ b`.
    #[inline]
    pub fn joined(&self, a: usize, b: usize) -> bool {
        self.missing[a] == self.missing[b]
    }
}

/// The EDF of `estimator`'s interval at averaging factor m of `points` phase points with `terms` terms: NaN for
/// MTIE and TIE rms, which have none.
fn interval_edf(
    estimator: Estimator,
    alpha: i32,
    m: usize,
    points: usize,
    terms: u64,
    model: CiModel,
) -> f64 {
    match estimator {
        Estimator::Totdev => total::edf(alpha, m, points, terms, model),
        Estimator::Mtotdev | Estimator::Ttotdev => {
            total_modified::mtot_edf(alpha, m, points, terms, model)
        }
        Estimator::Htotdev => total_modified::htot_edf(alpha, m, points, terms, model),
        Estimator::Theo1 => theo1::edf(alpha, m, points),
        Estimator::Theoh if m as f64 >= theoh_break(points) => theo1::edf(alpha, m, points),
        Estimator::Theoh => Estimator::Oadev.variance().map_or(f64::NAN, |v| {
            edf_greenhall(alpha, v, m as u32, terms, model)
        }),
        _ => estimator.variance().map_or(f64::NAN, |v| {
            edf_greenhall(alpha, v, m as u32, terms, model)
        }),
    }
}

/// TheoH's break (NIST SP 1065 §5.2.16): the Allan deviation for τ < k, TheoBR for 0.75·m·τ0 ≥ k, where k is
/// the largest τ (in τ0) not beyond a tenth of the record; returned in averaging factors of Thêo1 (k / 0.75).
fn theoh_break(points: usize) -> f64 {
    (0.1 * points.saturating_sub(1) as f64).floor() / 0.75
}

/// One estimator's value at averaging factor m: the deviation and the number of terms it used.
type Estimate = Option<(f64, u64)>;

/// `opts.estimator` of `data` at the grid's averaging factors (NIST SP 1065 §5.2).
///
/// A rate ramp swamps the Allan deviation at long τ; the Hadamard deviation does not see it:
/// ```
/// use davar::simulate::white;
/// use davar::stats::{stability, Estimator, StabilityOptions};
///
/// let rate: Vec<f64> = white(20_000, 1.0, 2).iter().enumerate().map(|(i, w)| w + 1e-3 * i as f64).collect();
/// let run = |estimator| stability(&rate, &StabilityOptions::new(1.0, estimator)).unwrap();
/// let (allan, hadamard) = (run(Estimator::Oadev), run(Estimator::Ohdev));
/// let at = |r: &davar::stats::StabilityResult, m: u32| r.dev[r.m.iter().position(|&x| x == m).unwrap()];
/// assert!(at(&allan, 2048) > 10.0 * at(&hadamard, 2048));
/// assert!((at(&hadamard, 2048) / (2048f64).powf(-0.5) - 1.0).abs() < 0.5); // white noise's own slope
/// ```
pub fn stability(data: &[f64], opts: &StabilityOptions) -> Result<StabilityResult, OptionError> {
    if !(opts.tau0.is_finite() && opts.tau0 > 0.0) {
        return Err(OptionError::new(
            "tau0",
            format!("must be a positive number of seconds (got {})", opts.tau0),
        ));
    }
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return Err(OptionError::new(
            "confidence",
            format!("must be between 0 and 1 (got {})", opts.confidence),
        ));
    }
    if let Some((i, v)) = data.iter().enumerate().find(|(_, v)| v.is_infinite()) {
        return Err(OptionError::new(
            "data",
            format!("sample {i} is {v}: use NaN for a missing sample"),
        ));
    }
    let rate = to_rate(data, opts.input, opts.tau0);
    let phase = Phase::from_rate(&rate, opts.tau0, opts.gaps);
    let limit = opts.estimator.max_m(phase.len());
    // Thêo1's bias removal is one factor for the whole record.
    let theo_bias = (matches!(opts.estimator, Estimator::Theo1 | Estimator::Theoh)
        && opts.bias_correction)
        .then(|| theo1::bias_factor(&phase))
        .flatten();
    // TheoH: the Allan deviation at the short τ (m below a tenth of the record), TheoBR at the long ones.
    let k = (0.1 * phase.len().saturating_sub(1) as f64).floor();
    let allan_part = |m: usize| (m as f64) < k;
    let grid = opts.taus.resolve(limit.max(1) as u32)?;
    let mut out = StabilityResult::default();
    for m in grid.into_iter().filter(|&m| m as usize <= limit) {
        let mi = m as usize;
        let estimate: Estimate = match opts.estimator {
            Estimator::Adev => allan::adev(&phase, mi),
            Estimator::Oadev => allan::oadev(&phase, mi),
            Estimator::Mdev => modified::mdev(&phase, mi),
            Estimator::Tdev => modified::tdev(&phase, mi),
            Estimator::Hdev => hadamard::hdev(&phase, mi),
            Estimator::Ohdev => hadamard::ohdev(&phase, mi),
            Estimator::Totdev => total::totdev(&phase, mi),
            Estimator::Mtotdev => total_modified::mtotdev(&phase, mi),
            Estimator::Ttotdev => total_modified::ttotdev(&phase, mi),
            Estimator::Htotdev => total_modified::htotdev(&phase, mi),
            Estimator::Theo1 => theo1::theo1(&phase, mi),
            Estimator::Theoh if allan_part(mi) => allan::oadev(&phase, mi),
            Estimator::Theoh if mi as f64 >= theoh_break(phase.len()) => theo1::theo1(&phase, mi),
            Estimator::Theoh => None,
            Estimator::Pdev => parabolic::pdev(&phase, mi),
            Estimator::Mtie => tie::mtie(&phase, mi),
            Estimator::Tierms => tie::tierms(&phase, mi),
        };
        let Some((dev, terms)) = estimate else {
            continue;
        };
        let counted = |m: usize| opts.estimator.terms(phase.len(), m);
        let alpha = identify_noise(&rate, mi, opts.ci_model, &counted).unwrap_or(0);
        let dev = match opts.estimator {
            Estimator::Htotdev if opts.bias_correction && mi > 1 => {
                dev / (1.0 - total_modified::htot_bias(alpha)).sqrt()
            }
            Estimator::Theo1 if opts.bias_correction => dev * theo_bias.unwrap_or(1.0).sqrt(),
            Estimator::Theoh if opts.bias_correction && !allan_part(mi) => {
                dev * theo_bias.unwrap_or(1.0).sqrt()
            }
            _ => dev,
        };
        let edf = if opts.ci {
            interval_edf(opts.estimator, alpha, mi, phase.len(), terms, opts.ci_model)
        } else {
            f64::NAN
        };
        let (lo, hi) = if edf.is_finite() {
            let (lo, hi) = crate::stats::uncertainty::edf::adev_interval(dev * dev, edf, opts.confidence);
            (lo, hi)
        } else {
            (f64::NAN, f64::NAN)
        };
        out.m.push(m);
        // Thêo1 at averaging factor m looks at τ = 0.75·m·τ0.
        let theo = opts.estimator == Estimator::Theo1
            || (opts.estimator == Estimator::Theoh && !allan_part(mi));
        let tau_factor = if theo { 0.75 } else { 1.0 };
        out.tau.push(tau_factor * m as f64 * opts.tau0);
        out.dev.push(dev);
        out.terms.push(terms);
        out.edf.push(edf);
        out.dev_lo.push(lo);
        out.dev_hi.push(hi);
        out.alpha.push(alpha);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate;
    use crate::stats::{allan, AllanOptions};

    fn run(data: &[f64], estimator: Estimator, taus: TauGrid) -> StabilityResult {
        stability(
            data,
            &StabilityOptions {
                taus,
                ..StabilityOptions::new(0.01, estimator)
            },
        )
        .unwrap()
    }

    /// The published EDFs of the total family and Thêo1 predict the scatter of each estimate over independent
    /// white-FM records: a χ² variable's relative variance is 2/edf.
    #[test]
    fn the_published_edfs_predict_the_scatter_over_records() {
        for (estimator, m) in [
            (Estimator::Totdev, 32),
            (Estimator::Mtotdev, 32),
            (Estimator::Htotdev, 32),
            (Estimator::Theo1, 100),
        ] {
            let (mut values, mut edfs) = (Vec::new(), Vec::new());
            for seed in 0..300 {
                let rate = simulate::white(1000, 1.0, 1000 + seed);
                let r = stability(
                    &rate,
                    &StabilityOptions {
                        taus: TauGrid::Explicit(vec![m]),
                        bias_correction: false,
                        ..StabilityOptions::new(0.01, estimator)
                    },
                )
                .unwrap();
                values.push(r.dev[0].powi(2));
                // At the true noise type (white FM, α = 0), whatever a record's noise identification says.
                edfs.push(interval_edf(
                    estimator,
                    0,
                    m as usize,
                    1001,
                    r.terms[0],
                    CiModel::Exact,
                ));
            }
            let n = values.len() as f64;
            let mean = values.iter().sum::<f64>() / n;
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
            let observed = 2.0 * mean * mean / var;
            let predicted = edfs.iter().sum::<f64>() / n;
            assert!(
                (observed / predicted - 1.0).abs() < 0.25,
                "{estimator:?} at m {m}: edf {predicted:.1} predicted, {observed:.1} observed"
            );
        }
    }

    #[test]
    fn the_overlapping_allan_deviation_is_allan_s() {
        let rate = simulate::white(5000, 2.0, 3);
        let s = run(&rate, Estimator::Oadev, TauGrid::Octave);
        let a = allan(&rate, &AllanOptions::new(0.01)).unwrap();
        assert_eq!(s.m, a.m);
        for i in 0..s.m.len() {
            assert!((s.dev[i] / a.adev[i] - 1.0).abs() < 1e-12, "m {}", s.m[i]);
            assert_eq!(s.terms[i], a.terms[i] as u64);
            assert!((s.edf[i] / a.edf[i] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn each_estimator_keeps_its_defining_relation() {
        // White rate noise σ: ADEV = MDEV·(something) differ, but TDEV = τ/√3·MDEV exactly; and a rate ramp leaves
        // the Hadamard deviation alone while the Allan deviation grows with it.
        let mut rate = simulate::white(30_000, 1.0, 4);
        let grid = TauGrid::Explicit(vec![1, 10, 100, 1000]);
        let mdev = run(&rate, Estimator::Mdev, grid.clone());
        let tdev = run(&rate, Estimator::Tdev, grid.clone());
        for i in 0..mdev.m.len() {
            let tau = mdev.tau[i];
            assert!((tdev.dev[i] / (tau / 3f64.sqrt() * mdev.dev[i]) - 1.0).abs() < 1e-12);
        }
        let before = (
            run(&rate, Estimator::Ohdev, grid.clone()),
            run(&rate, Estimator::Oadev, grid.clone()),
        );
        rate.iter_mut()
            .enumerate()
            .for_each(|(j, w)| *w += 1e-3 * j as f64);
        let after = (
            run(&rate, Estimator::Ohdev, grid.clone()),
            run(&rate, Estimator::Oadev, grid.clone()),
        );
        let last = before.0.m.len() - 1;
        assert!(
            (after.0.dev[last] / before.0.dev[last] - 1.0).abs() < 1e-6,
            "Hadamard ignores a ramp"
        );
        assert!(
            after.1.dev[last] > 10.0 * before.1.dev[last],
            "Allan does not"
        );
    }

    #[test]
    fn the_total_family_keeps_its_relations() {
        let rate = simulate::white(3000, 1.0, 8);
        let grid = TauGrid::Explicit(vec![1, 2, 8, 32]);
        let mtot = run(&rate, Estimator::Mtotdev, grid.clone());
        let ttot = run(&rate, Estimator::Ttotdev, grid.clone());
        for i in 0..mtot.m.len() {
            assert!((ttot.dev[i] / (mtot.tau[i] / 3f64.sqrt() * mtot.dev[i]) - 1.0).abs() < 1e-12);
        }
        // HTOTDEV is OHDEV at m = 1; elsewhere the bias correction is an option, and only scales it.
        let htot = run(&rate, Estimator::Htotdev, grid.clone());
        let ohdev = run(&rate, Estimator::Ohdev, grid.clone());
        assert_eq!(htot.dev[0], ohdev.dev[0]);
        let raw = stability(
            &rate,
            &StabilityOptions {
                taus: grid,
                bias_correction: false,
                ..StabilityOptions::new(0.01, Estimator::Htotdev)
            },
        )
        .unwrap();
        assert!(raw.dev[1..]
            .iter()
            .zip(&htot.dev[1..])
            .all(|(r, h)| r < h && h / r < 1.2));
        // On white noise the modified total agrees with MDEV to its scatter once m is past the few points whose
        // trend removal takes much of a 3m-point subsequence (at m = 1 it is about 0.7 MDEV, as Stable32's too).
        let mdev = run(&rate, Estimator::Mdev, TauGrid::Explicit(vec![1, 2, 8, 32]));
        for i in 2..mdev.m.len() {
            assert!(
                (mtot.dev[i] / mdev.dev[i] - 1.0).abs() < 0.25,
                "m {}",
                mdev.m[i]
            );
        }
    }

    #[test]
    fn time_interval_errors_of_a_known_phase() {
        // Phase 0, 1, 3, 2, 5 (angle input): MTIE over 2 points is the largest step, 3; over all 5 points, 5.
        let phase = [0.0, 1.0, 3.0, 2.0, 5.0];
        let opts = |estimator| StabilityOptions {
            input: InputKind::Angle,
            taus: TauGrid::Explicit(vec![1, 4]),
            ..StabilityOptions::new(1.0, estimator)
        };
        let mtie = stability(&phase, &opts(Estimator::Mtie)).unwrap();
        assert_eq!(mtie.dev, vec![3.0, 5.0]);
        let tierms = stability(&phase, &opts(Estimator::Tierms)).unwrap();
        // Lag 1: differences 1, 2, −1, 3 → √(15/4); lag 4: 5.
        assert!((tierms.dev[0] - (15.0f64 / 4.0).sqrt()).abs() < 1e-12);
        assert_eq!((tierms.dev[1], tierms.terms[1]), (5.0, 1));
        assert!(
            mtie.dev_lo.iter().all(|v| v.is_nan()),
            "no interval for MTIE"
        );
    }

    #[test]
    fn gaps_are_omitted_or_zeroed_and_bad_options_named() {
        let mut rate = simulate::white(4000, 1.0, 5);
        rate[1000..1100].iter_mut().for_each(|w| *w = f64::NAN);
        let omit = run(&rate, Estimator::Adev, TauGrid::Explicit(vec![1, 10]));
        let zero = stability(
            &rate,
            &StabilityOptions {
                gaps: GapPolicy::Zero,
                taus: TauGrid::Explicit(vec![1, 10]),
                ..StabilityOptions::new(0.01, Estimator::Adev)
            },
        )
        .unwrap();
        assert!(omit.terms[0] < zero.terms[0] && omit.dev.iter().all(|v| v.is_finite()));
        assert!(zero.dev[0] > omit.dev[0] * 0.9);
        let e = Estimator::from_name("theo2").unwrap_err();
        assert!(e.to_string().contains("unknown estimator \"theo2\""), "{e}");
        assert_eq!(
            Estimator::from_name("allan").unwrap_err().option,
            "estimator"
        );
        let e = stability(&rate, &StabilityOptions::new(0.0, Estimator::Adev)).unwrap_err();
        assert_eq!(e.option, "tau0");
    }
}
