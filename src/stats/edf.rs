//! Equivalent degrees of freedom and χ² confidence intervals of the overlapping Allan variance.

use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Two-sided probability of the interval reported as `adevLo..adevHi` (one sigma of a normal law).
pub const CONFIDENCE: f64 = 0.683;

/// EDF of the overlapping AVAR for white rate noise (angle random walk, the dominant gyro noise at short τ):
/// Howe, Allan & Barnes (1981), NIST SP 1065 Table 5, `edf = [3(N−1)/2m − 2(N−2)/N]·4m²/(4m²+5)`,
/// with `N` phase points; with gaps, `N = C + 2m` from the `C` valid terms.
pub fn edf_white_rate(m: u32, valid_terms: u64) -> f64 {
    if valid_terms == 0 {
        return f64::NAN;
    }
    let m = m as f64;
    let n = valid_terms as f64 + 2.0 * m;
    let edf =
        (3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * 4.0 * m * m / (4.0 * m * m + 5.0);
    // With very few terms the formula can dip below one degree of freedom, which a single term always has.
    edf.max(1.0)
}

/// The `CONFIDENCE` interval of σ from σ̂² and its EDF: `σ̂²·edf/χ²_{(1±p)/2}(edf)` (NIST SP 1065 eq. 42).
pub fn adev_interval(avar: f64, edf: f64) -> (f64, f64) {
    if !(avar.is_finite() && edf.is_finite() && edf > 0.0) {
        return (f64::NAN, f64::NAN);
    }
    let chi2 = match ChiSquared::new(edf) {
        Ok(d) => d,
        Err(_) => return (f64::NAN, f64::NAN),
    };
    let upper_tail = chi2.inverse_cdf((1.0 + CONFIDENCE) / 2.0);
    let lower_tail = chi2.inverse_cdf((1.0 - CONFIDENCE) / 2.0);
    (
        (avar * edf / upper_tail).sqrt(),
        (avar * edf / lower_tail).sqrt(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edf_grows_with_terms_and_shrinks_with_m() {
        assert!(edf_white_rate(1, 1000) > edf_white_rate(1, 100));
        assert!(edf_white_rate(1, 1000) > edf_white_rate(10, 1000));
        // NIST SP 1065 example magnitude: N = 1001, m = 1 → about 2/3 of 3(N−1)/2 ≈ 1500 minus small terms.
        let e = edf_white_rate(1, 999);
        assert!(
            (e - (1500.0 - 2.0 * 999.0 / 1001.0) * 4.0 / 9.0).abs() < 1e-9,
            "{e}"
        );
    }

    #[test]
    fn interval_brackets_the_estimate_and_narrows_with_edf() {
        let (lo, hi) = adev_interval(4.0, 10.0);
        assert!(lo < 2.0 && 2.0 < hi);
        let (lo2, hi2) = adev_interval(4.0, 1000.0);
        assert!(hi2 - lo2 < hi - lo);
        // Large edf: relative half-width ≈ 1/√(2·edf).
        assert!(((hi2 - lo2) / 2.0 / 2.0 - 1.0 / (2000f64).sqrt()).abs() < 2e-3);
        assert!(adev_interval(f64::NAN, 3.0).0.is_nan());
    }
}
