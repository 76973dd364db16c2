//! The modified total family (NIST SP 1065 §5.2.12–13; Howe & Vernotte 1999): for each start n, the 3m points from
//! n have their linear trend removed (the slope between the means of their two halves) and are extended to 9m by
//! uninverted even reflection on both sides; the 6m second differences of m-point means of that extension are
//! averaged. MTOTDEV works on the phase (the modified Allan family), HTOTDEV on the frequency (the Hadamard family,
//! OHDEV itself at m = 1); TTOTDEV = τ/√3 · MTOTDEV.

use super::{Estimate, Phase};

/// Σ over the 6m starts j of (mean(x*[j..j+m]) − 2 mean(x*[j+m..j+2m]) + mean(x*[j+2m..j+3m]))², x* the 9m-point
/// reflected extension of `xs` (3m points) after removing its trend; `centre` shifts where the trend line is 0.
fn extended_second_differences(xs: &[f64], m: usize, centred: bool) -> f64 {
    let n = xs.len();
    let (half1, half2) = (n / 2, n.div_ceil(2));
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    // The two halves' means lie (3m+1)/2 points apart for odd 3m, 3m/2 for even.
    let distance = if n % 2 == 1 {
        (n + 1) as f64 / 2.0
    } else {
        n as f64 / 2.0
    };
    let slope = (mean(&xs[half2..]) - mean(&xs[..half1])) / distance;
    let origin = if centred { half1 as f64 } else { 0.0 };
    let detrended: Vec<f64> = xs
        .iter()
        .enumerate()
        .map(|(i, x)| x - slope * (i as f64 - origin))
        .collect();
    let at = |k: usize| -> f64 {
        // x* = reversed, as is, reversed: 9m points.
        let (block, i) = (k / n, k % n);
        if block == 1 {
            detrended[i]
        } else {
            detrended[n - 1 - i]
        }
    };
    let window = |from: usize| (from..from + m).map(at).sum::<f64>();
    let (mut a, mut b, mut c) = (window(0), window(m), window(2 * m));
    let mut sum = 0.0;
    for j in 0..6 * m {
        if j > 0 {
            // Slide the three m-point sums by one point.
            a += at(j + m - 1) - at(j - 1);
            b += at(j + 2 * m - 1) - at(j + m - 1);
            c += at(j + 3 * m - 1) - at(j + 2 * m - 1);
        }
        let d = (a - 2.0 * b + c) / m as f64;
        sum += d * d;
    }
    sum
}

pub(super) fn mtotdev(p: &Phase, m: usize) -> Estimate {
    let n = p.len();
    if m == 0 || n < 3 * m {
        return None;
    }
    let (mut total, mut terms) = (0.0, 0u64);
    for start in 0..=n - 3 * m {
        if !p.joined(start, start + 3 * m - 1) {
            continue;
        }
        total +=
            extended_second_differences(&p.x[start..start + 3 * m], m, false) / (6.0 * m as f64);
        terms += 1;
    }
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
    let (mut total, mut terms) = (0.0, 0u64);
    for start in 0..=y.len() - 3 * m {
        // Frequency samples start..start+3m come from phase points start..start+3m.
        if !p.joined(start, start + 3 * m) {
            continue;
        }
        total +=
            extended_second_differences(&y[start..start + 3 * m], m, true) / (6.0 * 6.0 * m as f64);
        terms += 1;
    }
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

/// EDF of the modified total variance (and TTOTDEV): NIST SP 1065 Table 8, edf = b·(N/m) − c, by α = 2 … −2.
pub(super) fn mtot_edf(alpha: i32, m: usize, points: usize) -> f64 {
    const TABLE8: [(f64, f64); 5] = [
        (1.90, 2.1),
        (1.20, 1.40),
        (1.10, 1.2),
        (0.85, 0.50),
        (0.75, 0.31),
    ];
    let (b, c) = TABLE8[(2 - alpha.clamp(-2, 2)) as usize];
    (b * points as f64 / m as f64 - c).max(1.0)
}
