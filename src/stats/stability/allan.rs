//! The Allan deviation from phase: non-overlapping (NIST SP 1065 eq. 7, on the phase decimated by m) and
//! overlapping (eq. 11): σ²(τ) = Σ (x[i+2m] − 2x[i+m] + x[i])² / (2τ²·terms), τ = m·τ0.

use super::{Estimate, Phase};

/// Σ of squared second differences at lag m over starts `i = 0, stride, 2·stride, …`, and their number.
pub(super) fn second_differences(p: &Phase, m: usize, stride: usize) -> (f64, u64) {
    let (mut sum, mut n) = (0.0, 0u64);
    let mut i = 0;
    while i + 2 * m < p.len() {
        if p.joined(i, i + 2 * m) {
            let d = p.x[i + 2 * m] - 2.0 * p.x[i + m] + p.x[i];
            sum += d * d;
            n += 1;
        }
        i += stride;
    }
    (sum, n)
}

fn deviation(p: &Phase, m: usize, stride: usize) -> Estimate {
    let (sum, n) = second_differences(p, m, stride);
    let tau = m as f64 * p.tau0;
    (n > 0).then(|| ((sum / (2.0 * tau * tau * n as f64)).sqrt(), n))
}

pub(super) fn adev(p: &Phase, m: usize) -> Estimate {
    deviation(p, m, m)
}

pub(super) fn oadev(p: &Phase, m: usize) -> Estimate {
    deviation(p, m, 1)
}
