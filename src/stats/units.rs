//! IEEE-952 coefficients from a rate in °/h (τ in seconds) to the units gyro datasheets use.
//!
//! `fit_noise` returns Q in (°/h)·s, N in (°/h)·√s, B in °/h, K in (°/h)/√s and R in (°/h)/s. Since
//! 1 s = 1/3600 h: (°/h)·s = 1/3600 ° = 1 arcsec; (°/h)·√s = °/√h / 60; (°/h)/√s = 60 °/h/√h; (°/h)/s = 3600 °/h².

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroUnits {
    pub q_arcsec: f64,
    pub q_microrad: f64,
    pub n_deg_per_sqrt_h: f64,
    pub b_deg_per_h: f64,
    pub k_deg_per_h_per_sqrt_h: f64,
    pub r_deg_per_h2: f64,
}

/// `coefficients` = [Q, N, B, K, R] fitted to a rate in °/h over τ in seconds.
pub fn gyro_units(coefficients: [f64; 5]) -> GyroUnits {
    let [q, n, b, k, r] = coefficients;
    GyroUnits {
        q_arcsec: q,
        q_microrad: q / 3600.0 * std::f64::consts::PI / 180.0 * 1e6,
        n_deg_per_sqrt_h: n / 60.0,
        b_deg_per_h: b,
        k_deg_per_h_per_sqrt_h: k * 60.0,
        r_deg_per_h2: r * 3600.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_follow_the_hour() {
        // White rate noise σ = 1 °/h sampled at 100 Hz: N = σ·√τ0 = 0.1 (°/h)·√s = 0.1/60 °/√h.
        let u = gyro_units([3600.0, 0.1, 0.5, 1.0, 1.0]);
        assert_eq!(u.q_arcsec, 3600.0);
        assert!(
            (u.q_microrad - 17453.292520).abs() < 1e-5,
            "3600 arcsec = 1° = 17453.29 µrad"
        );
        assert!((u.n_deg_per_sqrt_h - 0.1 / 60.0).abs() < 1e-15);
        assert_eq!(u.b_deg_per_h, 0.5);
        assert_eq!(u.k_deg_per_h_per_sqrt_h, 60.0);
        assert_eq!(u.r_deg_per_h2, 3600.0);
    }
}
