//! The modified total family (NIST SP 1065 §5.2.12–13; Howe & Vernotte 1999): for each start n, the 3m points from
//! n have their linear trend removed (the slope between the means of their two halves) and are extended to 9m by
//! uninverted even reflection on both sides; the 6m second differences of m-point means of that extension are
//! averaged. MTOTDEV works on the phase (the modified Allan family), HTOTDEV on the frequency (the Hadamard family,
//! OHDEV itself at m = 1); TTOTDEV = τ/√3 · MTOTDEV.

use super::{folded, Estimate, Phase};
use crate::stats::uncertainty::edf::{edf_greenhall, CiModel, MODIFIED_ALLAN, OVERLAPPING_HADAMARD};

pub(super) fn mtotdev(p: &Phase, m: usize) -> Estimate {
    let n = p.len();
    if m == 0 || n < 3 * m {
        return None;
    }
    let (sum, terms) = folded::sum_over_starts(&p.x, m, |start| p.joined(start, start + 3 * m - 1));
    let total = sum / (6.0 * m as f64);
    let tau = m as f64 * p.tau0;
    (terms > 0).then(|| ((total / (2.0 * tau * tau * terms as f64)).sqrt(), terms))
}

pub(super) fn ttotdev(p: &Phase, m: usize) -> Estimate {
    let tau = m as f64 * p.tau0;
    mtotdev(p, m).map(|(dev, terms)| (tau / 3f64.sqrt() * dev, terms))
}

pub(super) fn htotdev(p: &Phase, m: usize) -> Estimate {
    if m == 1 {
        return super::hadamard::ohdev(p, 1);
    }
    let n = p.len();
    if n < 3 * m + 1 {
        return None;
    }
    let y: Vec<f64> = p.x.windows(2).map(|w| (w[1] - w[0]) / p.tau0).collect();
    // Frequency samples start..start+3m come from phase points start..start+3m.
    let (sum, terms) = folded::sum_over_starts(&y, m, |start| p.joined(start, start + 3 * m));
    let total = sum / (6.0 * 6.0 * m as f64);
    (terms > 0).then(|| ((total / terms as f64).sqrt(), terms))
}

/// The relative bias of the Hadamard total variance against the Hadamard variance, HTOT = (1 − a)·HVAR, by noise
/// type (Howe, Beard, Greenhall & Riley, "A total estimator of the Hadamard function used for GPS operations",
/// PTTI 2000): white, flicker and random-walk FM; none for angle noises.
pub(super) fn htot_bias(alpha: i32) -> f64 {
    match alpha {
        0 => 0.005,
        -1 => 0.149,
        a if a <= -2 => 0.229,
        _ => 0.0,
    }
}

/// EDF of the modified total variance (and TTOTDEV), edf = b·(N/m) − c by α = 2 … −2, N phase points: NIST
/// SP 1065 Table 8. The Stable32 model does what Stable32 does (W. J. Riley's EDF library, `ModTotvarEDF`, 2000),
/// which its printed bounds follow: the coefficients D. A. Howe revised in 2000, for m > 8 only; up to m = 8 the
/// modified Allan variance's EDF.
pub(super) fn mtot_edf(alpha: i32, m: usize, points: usize, terms: u64, model: CiModel) -> f64 {
    const TABLE8: [(f64, f64); 5] = [
        (1.90, 2.1),
        (1.20, 1.40),
        (1.10, 1.2),
        (0.85, 0.50),
        (0.75, 0.31),
    ];
    const HOWE_2000: [(f64, f64); 5] = [
        (2.16, 2.28),
        (1.73, 2.99),
        (1.33, 1.89),
        (0.92, 0.76),
        (0.79, 0.37),
    ];
    let table = match model {
        CiModel::Stable32 if m <= 8 => {
            return edf_greenhall(alpha, MODIFIED_ALLAN, m as u32, terms, model)
        }
        CiModel::Stable32 => HOWE_2000,
        CiModel::Exact => TABLE8,
    };
    let (b, c) = table[(2 - alpha.clamp(-2, 2)) as usize];
    (b * points as f64 / m as f64 - c).max(1.0)
}

/// EDF of the Hadamard total variance: edf = (T/τ)/(b0 + b1·τ/T) for the rate noises at τ ≥ 16τ0 (Howe & Tasset,
/// "ThêoH: a hybrid, high-confidence statistic that improves on the Allan deviation", Metrologia 43 (2006), Table
/// I), T = (N − 1)τ0; elsewhere the overlapping Hadamard variance's, which the total one never falls below.
pub(super) fn htot_edf(alpha: i32, m: usize, points: usize, terms: u64, model: CiModel) -> f64 {
    let coefficients = match alpha {
        0 => Some((0.559, 1.004)),
        -1 => Some((0.868, 1.140)),
        a if a <= -2 => Some((0.938, 1.696)),
        _ => None,
    };
    match coefficients {
        Some((b0, b1)) if m >= 16 => {
            let spans = points.saturating_sub(1) as f64 / m as f64;
            (spans / (b0 + b1 / spans)).max(1.0)
        }
        _ => edf_greenhall(alpha, OVERLAPPING_HADAMARD, m as u32, terms, model),
    }
}
