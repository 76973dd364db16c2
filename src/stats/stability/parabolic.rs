//! The parabolic deviation (Vernotte, Lenczner, Bourgeois & Rubiola 2016, "The parabolic variance (PVAR): a
//! wavelet variance based on the least-square fit", IEEE TUFFC 63(4); as AllanTools' `pdev`):
//! PVAR(τ) = 72 / (M·m⁴·τ²) · Σ_{i=0}^{M−1} [Σ_{k=0}^{m−1} ((m−1)/2 − k)(x[i+k] − x[i+k+m])]², M = N − 2m, τ = m·τ0;
//! at m = 1 it is the overlapping Allan deviation.
//!
//! The inner sum A_i slides in O(1) a step: with y_j = x[j] − x[j+m], h = (m−1)/2 and S_i = Σ_{k<m} y_{i+k},
//! A_{i+1} = A_i − (h + 1)·y_i + S_i − h·y_{i+m} and S_{i+1} = S_i − y_i + y_{i+m} (both compensated).

use super::{allan, Estimate, Phase};
use crate::stats::summation::CompensatedSum;

pub(super) fn pdev(p: &Phase, m: usize) -> Estimate {
    if m == 1 {
        return allan::oadev(p, 1);
    }
    let n = p.len();
    if n < 2 * m + 1 {
        return None;
    }
    let starts = n - 2 * m;
    let y = |j: usize| p.x[j] - p.x[j + m];
    let h = (m as f64 - 1.0) / 2.0;
    let (mut a, mut s) = (CompensatedSum::default(), CompensatedSum::default());
    for k in 0..m {
        a.add((h - k as f64) * y(k));
        s.add(y(k));
    }
    let (mut sum, mut terms) = (0.0, 0u64);
    for i in 0..starts {
        if i > 0 {
            let (leaving, entering) = (y(i - 1), y(i - 1 + m));
            a.add(-(h + 1.0) * leaving);
            a.add(s.value());
            a.add(-h * entering);
            s.add(-leaving);
            s.add(entering);
        }
        // Term i spans phase points i … i + 2m − 1.
        if p.joined(i, i + 2 * m - 1) {
            let v = a.value();
            sum += v * v;
            terms += 1;
        }
    }
    let tau = m as f64 * p.tau0;
    let m4 = (m as f64).powi(4);
    (terms > 0).then(|| ((72.0 * sum / (terms as f64 * m4 * tau * tau)).sqrt(), terms))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate;
    use crate::stats::GapPolicy;

    /// The definition as written, every inner sum from scratch.
    fn reference(x: &[f64], tau0: f64, m: usize) -> f64 {
        let starts = x.len() - 2 * m;
        let h = (m as f64 - 1.0) / 2.0;
        let sum: f64 = (0..starts)
            .map(|i| {
                let a: f64 = (0..m).map(|k| (h - k as f64) * (x[i + k] - x[i + k + m])).sum();
                a * a
            })
            .sum();
        let tau = m as f64 * tau0;
        (72.0 * sum / (starts as f64 * (m as f64).powi(4) * tau * tau)).sqrt()
    }

    #[test]
    fn the_sliding_sum_equals_the_definition() {
        // A large frequency offset on white noise: the sliding sums must not lose the noise to the offset.
        let rate: Vec<f64> = simulate::white(3000, 1.0, 4).iter().map(|w| w + 1e3).collect();
        let p = Phase::from_rate(&rate, 0.5, GapPolicy::Omit);
        for m in [2, 3, 7, 64, 500, 1499] {
            let (got, terms) = pdev(&p, m).unwrap();
            let want = reference(&p.x, 0.5, m);
            assert!((got / want - 1.0).abs() < 1e-9, "m {m}: {got} vs {want}");
            assert_eq!(terms as usize, p.len() - 2 * m);
        }
        assert_eq!(pdev(&p, 1), allan::oadev(&p, 1));
        assert!(pdev(&p, 1501).is_none());
    }

    #[test]
    fn white_frequency_noise_falls_as_the_allan_deviation_does() {
        // PVAR of white FM is (3/5)·(2/3)… of AVAR's level, with the same τ^(−1/2) slope: compare two τ.
        let rate = simulate::white(200_000, 1.0, 8);
        let p = Phase::from_rate(&rate, 1.0, GapPolicy::Omit);
        let (a, b) = (pdev(&p, 16).unwrap().0, pdev(&p, 256).unwrap().0);
        assert!(((a / b) / 4.0 - 1.0).abs() < 0.1, "slope −½: {}", a / b);
    }
}
