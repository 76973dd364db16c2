//! Clocks compared pairwise. The Groslambert codeviation (Lantz, Calosso, Rubiola & Vernotte 2019, "KLTS: a
//! rigorous method to compute the confidence intervals for the three-cornered hat and for Groslambert covariance",
//! arXiv:1904.05849; as AllanTools' `gcodev`): the overlapping Allan covariance of two phase records measured
//! against a common clock, Σ d₁[i]·d₂[i] / (2τ²·terms) with d the second differences at lag m; it is the common
//! clock's Allan variance, free of the two measurements' own (uncorrelated) noise. The three-cornered hat (Riley,
//! "Handbook of Frequency Stability Analysis", NIST SP 1065 §7.3): from the three pairs' variances,
//! σ²_A = ½(σ²_AB + σ²_CA − σ²_BC) and its cyclic permutations, a negative variance shown as zero.

use super::{stability, Phase, StabilityOptions, StabilityResult};
use crate::stats::input::to_rate;
use crate::OptionError;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Codeviation {
    pub m: Vec<u32>,
    pub tau: Vec<f64>,
    /// √|covariance|, as AllanTools gives it, and the covariance itself (negative where the records anticorrelate).
    pub dev: Vec<f64>,
    pub covariance: Vec<f64>,
    pub terms: Vec<u64>,
}

fn phase_of(data: &[f64], opts: &StabilityOptions) -> Phase {
    Phase::from_rate(&to_rate(data, opts.input, opts.tau0), opts.tau0, opts.gaps)
}

/// The Groslambert codeviation of two records of one length (phase, or what `opts.input` says).
pub fn gcodev(a: &[f64], b: &[f64], opts: &StabilityOptions) -> Result<Codeviation, OptionError> {
    if a.len() != b.len() {
        return Err(OptionError::new(
            "data",
            format!("the two records must have one length (got {} and {})", a.len(), b.len()),
        ));
    }
    // The checks of the options and data, and the τ grid, are the overlapping Allan deviation's.
    let grid = stability(
        a,
        &StabilityOptions {
            estimator: super::Estimator::Oadev,
            ci: false,
            ..opts.clone()
        },
    )?;
    let (p, q) = (phase_of(a, opts), phase_of(b, opts));
    let mut out = Codeviation::default();
    for &m in &grid.m {
        let m = m as usize;
        let (mut sum, mut n) = (0.0, 0u64);
        for i in 0..p.len().saturating_sub(2 * m) {
            if p.joined(i, i + 2 * m) && q.joined(i, i + 2 * m) {
                let d1 = p.x[i + 2 * m] - 2.0 * p.x[i + m] + p.x[i];
                let d2 = q.x[i + 2 * m] - 2.0 * q.x[i + m] + q.x[i];
                sum += d1 * d2;
                n += 1;
            }
        }
        if n == 0 {
            continue;
        }
        let tau = m as f64 * opts.tau0;
        let covariance = sum / (2.0 * tau * tau * n as f64);
        out.m.push(m as u32);
        out.tau.push(tau);
        out.dev.push(covariance.abs().sqrt());
        out.covariance.push(covariance);
        out.terms.push(n);
    }
    Ok(out)
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct ThreeCorneredHat {
    pub m: Vec<u32>,
    pub tau: Vec<f64>,
    /// Each clock's deviation (0 where its variance came out negative).
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
}

/// Each of three clocks' deviation from their pairwise records A−B, B−C, C−A, by `opts.estimator`.
pub fn three_cornered_hat(
    ab: &[f64],
    bc: &[f64],
    ca: &[f64],
    opts: &StabilityOptions,
) -> Result<ThreeCorneredHat, OptionError> {
    let run = |x: &[f64]| -> Result<StabilityResult, OptionError> {
        stability(x, &StabilityOptions { ci: false, ..opts.clone() })
    };
    let (rab, rbc, rca) = (run(ab)?, run(bc)?, run(ca)?);
    let mut out = ThreeCorneredHat::default();
    for (i, &m) in rab.m.iter().enumerate() {
        let (Some(j), Some(k)) = (
            rbc.m.iter().position(|&x| x == m),
            rca.m.iter().position(|&x| x == m),
        ) else {
            continue;
        };
        let (vab, vbc, vca) = (rab.dev[i].powi(2), rbc.dev[j].powi(2), rca.dev[k].powi(2));
        let dev = |v: f64| (0.5 * v).max(0.0).sqrt();
        out.m.push(m);
        out.tau.push(rab.tau[i]);
        out.a.push(dev(vab + vca - vbc));
        out.b.push(dev(vab + vbc - vca));
        out.c.push(dev(vbc + vca - vab));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::white;
    use crate::stats::{Estimator, InputKind};

    fn phase(rate: &[f64]) -> Vec<f64> {
        std::iter::once(0.0)
            .chain(rate.iter().scan(0.0, |x, w| {
                *x += w;
                Some(*x)
            }))
            .collect()
    }

    #[test]
    fn three_clocks_are_told_apart() {
        // Clocks of white FM with σ 1, 2 and 4: each pair's difference carries two of them.
        let n = 20_000;
        let [a, b, c] = [(1.0, 1), (2.0, 2), (4.0, 3)].map(|(s, seed)| white(n, s, seed));
        let diff = |x: &[f64], y: &[f64]| phase(&x.iter().zip(y).map(|(p, q)| p - q).collect::<Vec<_>>());
        let opts = StabilityOptions {
            input: InputKind::Angle,
            ..StabilityOptions::new(1.0, Estimator::Oadev)
        };
        let hat = three_cornered_hat(&diff(&a, &b), &diff(&b, &c), &diff(&c, &a), &opts).unwrap();
        // At m = 1 white FM's ADEV is σ (τ0 = 1).
        for (got, want) in [(hat.a[0], 1.0), (hat.b[0], 2.0), (hat.c[0], 4.0)] {
            assert!((got / want - 1.0).abs() < 0.1, "{got} vs {want}");
        }
        // The codeviation of A−B and C−B is clock B's Allan deviation, free of A's and C's noise.
        let g = gcodev(&diff(&a, &b), &diff(&c, &b), &opts).unwrap();
        assert!((g.dev[0] / 2.0 - 1.0).abs() < 0.1, "{}", g.dev[0]);
        assert!(g.covariance[0] > 0.0);
        let anti = gcodev(&diff(&a, &b), &diff(&b, &c), &opts).unwrap();
        assert!(anti.covariance[0] < 0.0 && anti.dev[0] > 0.0, "B enters the pairs with opposite signs");
        assert_eq!(gcodev(&[0.0; 10], &[0.0; 9], &opts).unwrap_err().option, "data");
    }
}
