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

/// The unit of a gyro's rate samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RateUnit {
    #[default]
    DegPerHour,
    DegPerSecond,
    RadPerSecond,
    MilliradPerSecond,
    MicroradPerSecond,
}

impl RateUnit {
    pub fn from_name(name: &str) -> Result<Self, crate::OptionError> {
        match name {
            "deg/h" => Ok(Self::DegPerHour),
            "deg/s" => Ok(Self::DegPerSecond),
            "rad/s" => Ok(Self::RadPerSecond),
            "mrad/s" => Ok(Self::MilliradPerSecond),
            "urad/s" => Ok(Self::MicroradPerSecond),
            other => Err(crate::OptionError::new(
                "unit",
                format!(
                    "unknown rate unit \"{other}\"; expected deg/h, deg/s, rad/s, mrad/s or urad/s"
                ),
            )),
        }
    }

    /// The unit as printed.
    pub fn label(self) -> &'static str {
        match self {
            Self::DegPerHour => "°/h",
            Self::DegPerSecond => "°/s",
            Self::RadPerSecond => "rad/s",
            Self::MilliradPerSecond => "mrad/s",
            Self::MicroradPerSecond => "µrad/s",
        }
    }

    /// One of this unit in °/h.
    pub fn in_deg_per_hour(self) -> f64 {
        let deg_per_rad = 180.0 / std::f64::consts::PI;
        match self {
            Self::DegPerHour => 1.0,
            Self::DegPerSecond => 3600.0,
            Self::RadPerSecond => deg_per_rad * 3600.0,
            Self::MilliradPerSecond => deg_per_rad * 3.6,
            Self::MicroradPerSecond => deg_per_rad * 3.6e-3,
        }
    }
}

/// `coefficients` = [Q, N, B, K, R] fitted to a rate in `unit` over τ in seconds. Every coefficient is linear in
/// the rate, so a rate unit scales them all alike before the hour conversions.
pub fn gyro_units(coefficients: [f64; 5], unit: RateUnit) -> GyroUnits {
    let [q, n, b, k, r] = coefficients.map(|c| c * unit.in_deg_per_hour());
    GyroUnits {
        q_arcsec: q,
        q_microrad: q / 3600.0 * std::f64::consts::PI / 180.0 * 1e6,
        n_deg_per_sqrt_h: n / 60.0,
        b_deg_per_h: b,
        k_deg_per_h_per_sqrt_h: k * 60.0,
        r_deg_per_h2: r * 3600.0,
    }
}

/// A rate unit by name, or `None` for "none": a dimensionless rate such as fractional frequency, whose terms are
/// shown in the fit's own units.
pub fn display_unit(name: &str) -> Result<Option<RateUnit>, crate::OptionError> {
    if name == "none" {
        Ok(None)
    } else {
        RateUnit::from_name(name).map(Some)
    }
}

/// [Q, N, B, K, R] as a datasheet prints them (see `gyro_units`), or unchanged for a dimensionless rate.
pub fn datasheet_values(coefficients: [f64; 5], unit: Option<RateUnit>) -> [f64; 5] {
    match unit {
        None => coefficients,
        Some(unit) => {
            let u = gyro_units(coefficients, unit);
            [
                u.q_arcsec,
                u.n_deg_per_sqrt_h,
                u.b_deg_per_h,
                u.k_deg_per_h_per_sqrt_h,
                u.r_deg_per_h2,
            ]
        }
    }
}

/// The units of `datasheet_values`.
pub fn datasheet_labels(unit: Option<RateUnit>) -> [&'static str; 5] {
    match unit {
        None => ["s", "√s", "1", "1/√s", "1/s"],
        Some(_) => ["arcsec", "°/√h", "°/h", "°/h/√h", "°/h²"],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_follow_the_hour() {
        // White rate noise σ = 1 °/h sampled at 100 Hz: N = σ·√τ0 = 0.1 (°/h)·√s = 0.1/60 °/√h.
        let u = gyro_units([3600.0, 0.1, 0.5, 1.0, 1.0], RateUnit::DegPerHour);
        assert_eq!(u.q_arcsec, 3600.0);
        assert!(
            (u.q_microrad - 17453.292520).abs() < 1e-5,
            "3600 arcsec = 1° = 17453.29 µrad"
        );
        assert!((u.n_deg_per_sqrt_h - 0.1 / 60.0).abs() < 1e-15);
        assert_eq!(u.b_deg_per_h, 0.5);
        assert_eq!(u.k_deg_per_h_per_sqrt_h, 60.0);
        assert_eq!(u.r_deg_per_h2, 3600.0);
        // A rate in °/s: the ADIS16405's N ≈ 0.039 (°/s)·√s is 2.3 °/√h.
        let s = gyro_units([0.0, 0.039, 0.0, 0.0, 0.0], RateUnit::DegPerSecond);
        assert!((s.n_deg_per_sqrt_h - 0.039 * 60.0).abs() < 1e-12);
        let r = gyro_units([0.0, 1.0, 0.0, 0.0, 0.0], RateUnit::RadPerSecond);
        assert!((r.n_deg_per_sqrt_h - 180.0 / std::f64::consts::PI * 60.0).abs() < 1e-9);
        assert_eq!(RateUnit::from_name("knots").unwrap_err().option, "unit");
        // Fractional frequency keeps the fit's own units; a rate unit gives the datasheet's.
        let c = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(datasheet_values(c, display_unit("none").unwrap()), c);
        let deg_s = datasheet_values(c, display_unit("deg/s").unwrap());
        assert!((deg_s[1] - 2.0 * 60.0).abs() < 1e-12 && (deg_s[2] - 3.0 * 3600.0).abs() < 1e-9);
        assert_eq!(datasheet_labels(None)[0], "s");
        assert_eq!(display_unit("furlong").unwrap_err().option, "unit");
    }
}
