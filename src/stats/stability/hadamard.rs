//! The Hadamard deviation from phase, blind to a constant frequency drift: non-overlapping (NIST SP 1065 eq. 17,
//! on the phase decimated by m) and overlapping (eq. 18): σ²(τ) = Σ (x[i+3m] − 3x[i+2m] + 3x[i+m] − x[i])² /
//! (6τ²·terms).

use super::{Estimate, Phase};

fn deviation(p: &Phase, m: usize, stride: usize) -> Estimate {
    let (mut sum, mut n) = (0.0, 0u64);
    let mut i = 0;
    while i + 3 * m < p.len() {
        if p.joined(i, i + 3 * m) {
            let d = p.x[i + 3 * m] - 3.0 * p.x[i + 2 * m] + 3.0 * p.x[i + m] - p.x[i];
            sum += d * d;
            n += 1;
        }
        i += stride;
    }
    let tau = m as f64 * p.tau0;
    (n > 0).then(|| ((sum / (6.0 * tau * tau * n as f64)).sqrt(), n))
}

pub(super) fn hdev(p: &Phase, m: usize) -> Estimate {
    deviation(p, m, m)
}

pub(super) fn ohdev(p: &Phase, m: usize) -> Estimate {
    deviation(p, m, 1)
}
