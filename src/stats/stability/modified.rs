//! The modified Allan deviation (NIST SP 1065 eq. 14): Mod σ²(τ) = Σ_j (Σ_{i=j}^{j+m−1} (x[i+2m] − 2x[i+m] + x[i]))² /
//! (2m²τ²·terms), terms = N − 3m + 1; and the time deviation (eq. 16), σ_x(τ) = τ/√3 · Mod σ(τ), in the phase unit.

use super::{Estimate, Phase};
use crate::stats::summation::CompensatedSum;

pub(super) fn mdev(p: &Phase, m: usize) -> Estimate {
    let n = p.len();
    if n < 3 * m + 1 {
        return None;
    }
    let second = |i: usize| p.x[i + 2 * m] - 2.0 * p.x[i + m] + p.x[i];
    // The inner sum over m consecutive second differences slides by one each step (compensated, so that its
    // rounding does not build up over the record).
    let mut inner = CompensatedSum::default();
    for i in 0..m {
        inner.add(second(i));
    }
    let (mut sum, mut terms) = (0.0, 0u64);
    for j in 0..=n - 3 * m {
        if j > 0 {
            inner.add(-second(j - 1));
            inner.add(second(j + m - 1));
        }
        // The m second differences from j span phase points j … j + 3m − 1.
        if p.joined(j, j + 3 * m - 1) {
            let v = inner.value();
            sum += v * v;
            terms += 1;
        }
    }
    let tau = m as f64 * p.tau0;
    let mf = m as f64;
    (terms > 0).then(|| {
        (
            (sum / (2.0 * mf * mf * tau * tau * terms as f64)).sqrt(),
            terms,
        )
    })
}

pub(super) fn tdev(p: &Phase, m: usize) -> Estimate {
    let tau = m as f64 * p.tau0;
    mdev(p, m).map(|(dev, terms)| (tau / 3f64.sqrt() * dev, terms))
}
