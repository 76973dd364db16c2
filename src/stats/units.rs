//! The unit of each channel, and the IEEE-952 / IEEE-1293 coefficients in the units datasheets print.
//!
//! `fit_noise` returns Q in u·s, N in u·√s, B in u, K in u/√s and R in u/s for samples in a unit u, τ in seconds.
//!
//! - Gyros (IEEE Std 952-1997, Annex C), u in °/h: since 1 s = 1/3600 h, (°/h)·s = 1/3600 ° = 1 arcsec;
//!   (°/h)·√s = °/√h / 60; (°/h)/√s = 60 °/h/√h; (°/h)/s = 3600 °/h². The noise density is N itself:
//!   (°/h)·√s = °/h/√Hz.
//! - Accelerometers (IEEE Std 1293-1998, Annex C: velocity quantization Q, velocity random walk N, bias
//!   instability B, acceleration random walk K, acceleration ramp R), u in m/s²: (m/s²)·s = m/s;
//!   (m/s²)·√s = m/s/√s = 60 m/s/√h; B in µg = B / (9.80665·10⁻⁶ m/s²); (m/s²)/√s = m/s^{5/2} = 3600^{3/2}
//!   m/s/h^{3/2}; (m/s²)/s = m/s³ = 3600² m/s/h². The noise density is N in µg/√Hz: (m/s²)·√s = (m/s²)/√Hz.

use crate::OptionError;

/// Standard gravity (CGPM 1901, and IEEE Std 1293's g), m/s².
pub const STANDARD_GRAVITY: f64 = 9.80665;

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
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        match ChannelUnit::from_name(name)? {
            ChannelUnit::Rate(unit) => Ok(unit),
            _ => Err(OptionError::new(
                "unit",
                format!("\"{name}\" is not a rate unit; expected {RATE_NAMES}"),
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

    /// One of this unit in rad/s.
    pub fn in_rad_per_second(self) -> f64 {
        let rad_per_deg = std::f64::consts::PI / 180.0;
        match self {
            Self::DegPerHour => rad_per_deg / 3600.0,
            Self::DegPerSecond => rad_per_deg,
            Self::RadPerSecond => 1.0,
            Self::MilliradPerSecond => 1e-3,
            Self::MicroradPerSecond => 1e-6,
        }
    }
}

/// The unit of an accelerometer's samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccelUnit {
    G,
    MilliG,
    MicroG,
    MeterPerSecond2,
}

impl AccelUnit {
    pub fn label(self) -> &'static str {
        match self {
            Self::G => "g",
            Self::MilliG => "mg",
            Self::MicroG => "µg",
            Self::MeterPerSecond2 => "m/s²",
        }
    }

    /// One of this unit in m/s².
    pub fn in_meter_per_second2(self) -> f64 {
        match self {
            Self::G => STANDARD_GRAVITY,
            Self::MilliG => STANDARD_GRAVITY * 1e-3,
            Self::MicroG => STANDARD_GRAVITY * 1e-6,
            Self::MeterPerSecond2 => 1.0,
        }
    }
}

/// What a channel measures, as its unit says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A rate: a gyro, or a dimensionless rate such as fractional frequency.
    Gyro,
    Accelerometer,
    /// Carried beside the others, averaged per window, not analysed.
    Temperature,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Gyro => "gyro",
            Self::Accelerometer => "accel",
            Self::Temperature => "temperature",
        }
    }
}

/// The unit of one channel (shared/DESIGN.md §2c).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelUnit {
    /// "none": a dimensionless rate; its terms stay in the fit's own units.
    Dimensionless,
    Rate(RateUnit),
    Accel(AccelUnit),
    /// "degC".
    Celsius,
}

const RATE_NAMES: &str = "deg/h, deg/s, rad/s, mrad/s, urad/s or none";

impl Default for ChannelUnit {
    fn default() -> Self {
        Self::Rate(RateUnit::DegPerHour)
    }
}

impl ChannelUnit {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        Ok(match name {
            "none" => Self::Dimensionless,
            "deg/h" => Self::Rate(RateUnit::DegPerHour),
            "deg/s" => Self::Rate(RateUnit::DegPerSecond),
            "rad/s" => Self::Rate(RateUnit::RadPerSecond),
            "mrad/s" => Self::Rate(RateUnit::MilliradPerSecond),
            "urad/s" => Self::Rate(RateUnit::MicroradPerSecond),
            "g" => Self::Accel(AccelUnit::G),
            "mg" => Self::Accel(AccelUnit::MilliG),
            "ug" => Self::Accel(AccelUnit::MicroG),
            "m/s2" => Self::Accel(AccelUnit::MeterPerSecond2),
            "degC" => Self::Celsius,
            other => {
                return Err(OptionError::new(
                    "unit",
                    format!(
                        "unknown unit \"{other}\"; expected a rate unit ({RATE_NAMES}), an acceleration unit \
                         (g, mg, ug, m/s2) or degC"
                    ),
                ))
            }
        })
    }

    /// The name `from_name` takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dimensionless => "none",
            Self::Rate(RateUnit::DegPerHour) => "deg/h",
            Self::Rate(RateUnit::DegPerSecond) => "deg/s",
            Self::Rate(RateUnit::RadPerSecond) => "rad/s",
            Self::Rate(RateUnit::MilliradPerSecond) => "mrad/s",
            Self::Rate(RateUnit::MicroradPerSecond) => "urad/s",
            Self::Accel(AccelUnit::G) => "g",
            Self::Accel(AccelUnit::MilliG) => "mg",
            Self::Accel(AccelUnit::MicroG) => "ug",
            Self::Accel(AccelUnit::MeterPerSecond2) => "m/s2",
            Self::Celsius => "degC",
        }
    }

    /// The unit as printed ("dimensionless" for none).
    pub fn label(self) -> &'static str {
        match self {
            Self::Dimensionless => "dimensionless",
            Self::Rate(u) => u.label(),
            Self::Accel(u) => u.label(),
            Self::Celsius => "°C",
        }
    }

    pub fn kind(self) -> Kind {
        match self {
            Self::Dimensionless | Self::Rate(_) => Kind::Gyro,
            Self::Accel(_) => Kind::Accelerometer,
            Self::Celsius => Kind::Temperature,
        }
    }

    /// The unit a channel's coefficients are shown in, refused for a temperature (which has none).
    pub fn analysed(name: &str) -> Result<Self, OptionError> {
        let unit = Self::from_name(name)?;
        if unit == Self::Celsius {
            return Err(OptionError::new(
                "unit",
                "degC is a temperature: it is carried beside the rates and has no noise terms",
            ));
        }
        Ok(unit)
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

/// [Q, N, B, K, R] as a datasheet prints them: for a gyro `gyro_units`' arcsec, °/√h, °/h, °/h/√h, °/h²; for
/// an accelerometer (IEEE Std 1293) m/s, m/s/√h, µg, m/s/h^{3/2}, m/s/h²; unchanged for a dimensionless rate or a
/// temperature.
pub fn datasheet_values(coefficients: [f64; 5], unit: ChannelUnit) -> [f64; 5] {
    match unit {
        ChannelUnit::Dimensionless | ChannelUnit::Celsius => coefficients,
        ChannelUnit::Rate(unit) => {
            let u = gyro_units(coefficients, unit);
            [
                u.q_arcsec,
                u.n_deg_per_sqrt_h,
                u.b_deg_per_h,
                u.k_deg_per_h_per_sqrt_h,
                u.r_deg_per_h2,
            ]
        }
        ChannelUnit::Accel(unit) => {
            let [q, n, b, k, r] = coefficients.map(|c| c * unit.in_meter_per_second2());
            [
                q,
                n * 60.0,
                b / (STANDARD_GRAVITY * 1e-6),
                k * 3600f64.powf(1.5),
                r * 3600.0 * 3600.0,
            ]
        }
    }
}

/// The units of `datasheet_values`.
pub fn datasheet_labels(unit: ChannelUnit) -> [&'static str; 5] {
    match unit {
        ChannelUnit::Dimensionless | ChannelUnit::Celsius => ["s", "√s", "1", "1/√s", "1/s"],
        ChannelUnit::Rate(_) => ["arcsec", "°/√h", "°/h", "°/h/√h", "°/h²"],
        ChannelUnit::Accel(_) => ["m/s", "m/s/√h", "µg", "m/s/h^3/2", "m/s/h²"],
    }
}

/// The white-noise density of N (in u·√s for samples in `unit`), and its unit: a gyro's in °/h/√Hz, an
/// accelerometer's in µg/√Hz, a dimensionless rate's in 1/√Hz.
pub fn noise_density(n: f64, unit: ChannelUnit) -> (f64, &'static str) {
    match unit {
        ChannelUnit::Dimensionless | ChannelUnit::Celsius => (n, "1/√Hz"),
        ChannelUnit::Rate(u) => (n * u.in_deg_per_hour(), "°/h/√Hz"),
        ChannelUnit::Accel(u) => (
            n * u.in_meter_per_second2() / (STANDARD_GRAVITY * 1e-6),
            "µg/√Hz",
        ),
    }
}

/// The unit a header name suggests (`_dps`, `_g`, `angular_velocity`, `linear_acceleration`, `temp`, …), for a
/// guess the user may change; None where the name says nothing (a sensor's name alone, `gyro_x`, says no unit).
pub fn guess_from_name(name: &str) -> Option<ChannelUnit> {
    let n = name.to_ascii_lowercase();
    let has = |parts: &[&str]| parts.iter().any(|p| n.contains(p));
    let ends = |parts: &[&str]| parts.iter().any(|p| n.ends_with(p));
    if has(&["temp", "degc"]) {
        return Some(ChannelUnit::Celsius);
    }
    if has(&["dps", "deg/s", "deg_s", "deg_per_s"]) {
        return Some(ChannelUnit::Rate(RateUnit::DegPerSecond));
    }
    if has(&["dph", "deg/h", "deg_h", "deg_per_h"]) {
        return Some(ChannelUnit::Rate(RateUnit::DegPerHour));
    }
    if has(&["mrad/s", "mrad_s"]) {
        return Some(ChannelUnit::Rate(RateUnit::MilliradPerSecond));
    }
    if has(&["rad/s", "rad_s", "angular_velocity"]) {
        return Some(ChannelUnit::Rate(RateUnit::RadPerSecond));
    }
    if ends(&["_mg", "(mg)", "[mg]"]) {
        return Some(ChannelUnit::Accel(AccelUnit::MilliG));
    }
    if ends(&["_ug", "(ug)", "[ug]", "_µg"]) {
        return Some(ChannelUnit::Accel(AccelUnit::MicroG));
    }
    if ends(&["_g", "(g)", "[g]"]) {
        return Some(ChannelUnit::Accel(AccelUnit::G));
    }
    if has(&["m/s2", "m/s^2", "mps2", "m_s2", "linear_acceleration"]) {
        return Some(ChannelUnit::Accel(AccelUnit::MeterPerSecond2));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_follow_the_hour() {
        // White rate noise σ = 1 °/h sampled at 100 Hz: N = σ·√τ0 = 0.1 (°/h)·√s = 0.1/60 °/√h.
        let u = gyro_units([3600.0, 0.1, 0.5, 1.0, 1.0], RateUnit::DegPerHour);
        assert!((u.q_arcsec - 3600.0).abs() < 1e-9);
        assert!(
            (u.q_microrad - 17453.292520).abs() < 1e-5,
            "3600 arcsec = 1° = 17453.29 µrad"
        );
        assert!((u.n_deg_per_sqrt_h - 0.1 / 60.0).abs() < 1e-15);
        assert!((u.b_deg_per_h - 0.5).abs() < 1e-15);
        assert!((u.k_deg_per_h_per_sqrt_h - 60.0).abs() < 1e-12);
        assert!((u.r_deg_per_h2 - 3600.0).abs() < 1e-9);
        // A rate in °/s: the ADIS16405's N ≈ 0.039 (°/s)·√s is 2.3 °/√h.
        let s = gyro_units([0.0, 0.039, 0.0, 0.0, 0.0], RateUnit::DegPerSecond);
        assert!((s.n_deg_per_sqrt_h - 0.039 * 60.0).abs() < 1e-12);
        let r = gyro_units([0.0, 1.0, 0.0, 0.0, 0.0], RateUnit::RadPerSecond);
        assert!((r.n_deg_per_sqrt_h - 180.0 / std::f64::consts::PI * 60.0).abs() < 1e-9);
        assert_eq!(RateUnit::from_name("knots").unwrap_err().option, "unit");
        assert_eq!(RateUnit::from_name("g").unwrap_err().option, "unit");
        // Fractional frequency keeps the fit's own units; a rate unit gives the datasheet's.
        let c = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(
            datasheet_values(c, ChannelUnit::from_name("none").unwrap()),
            c
        );
        let deg_s = datasheet_values(c, ChannelUnit::from_name("deg/s").unwrap());
        assert!((deg_s[1] - 2.0 * 60.0).abs() < 1e-12 && (deg_s[2] - 3.0 * 3600.0).abs() < 1e-9);
        assert_eq!(datasheet_labels(ChannelUnit::Dimensionless)[0], "s");
        assert_eq!(ChannelUnit::from_name("furlong").unwrap_err().option, "unit");
    }

    #[test]
    fn accelerometer_terms_by_hand() {
        // N = 1e-3 g·√s: 1e-3 · 9.80665 m/s² · √s = 9.80665e-3 m/s/√s; × √3600 s/√h = 0.588399 m/s/√h;
        // as a density 1e-3 g/√Hz = 1000 µg/√Hz.
        let g = ChannelUnit::from_name("g").unwrap();
        let v = datasheet_values([2e-3, 1e-3, 50e-6, 1e-5, 1e-7], g);
        assert!((v[0] - 2e-3 * 9.80665).abs() < 1e-15, "Q in m/s");
        assert!((v[1] - 0.588399).abs() < 1e-12, "N in m/s/√h: {}", v[1]);
        assert!((v[2] - 50.0).abs() < 1e-9, "B in µg: {}", v[2]);
        // K = 1e-5 g/√s = 9.80665e-5 m/s^(5/2); 1 m/s^(5/2) = 3600^1.5 = 216000 m/s/h^(3/2).
        assert!((v[3] - 9.80665e-5 * 216000.0).abs() < 1e-9, "K: {}", v[3]);
        // R = 1e-7 g/s = 9.80665e-7 m/s³; 1 m/s³ = 3600² m/s/h².
        assert!((v[4] - 9.80665e-7 * 12_960_000.0).abs() < 1e-9, "R: {}", v[4]);
        let (density, label) = noise_density(1e-3, g);
        assert!((density - 1000.0).abs() < 1e-9 && label == "µg/√Hz");
        // The same noise in mg, µg and m/s² gives the same datasheet values.
        for (name, per_g) in [("mg", 1e3), ("ug", 1e6), ("m/s2", 9.80665)] {
            let w = datasheet_values(
                [2e-3, 1e-3, 50e-6, 1e-5, 1e-7].map(|c| c * per_g),
                ChannelUnit::from_name(name).unwrap(),
            );
            for j in 0..5 {
                assert!((w[j] / v[j] - 1.0).abs() < 1e-12, "{name} term {j}");
            }
        }
        assert_eq!(datasheet_labels(g)[1], "m/s/√h");
        assert_eq!(g.kind(), Kind::Accelerometer);
        // A gyro's density: N (°/h)·√s is °/h/√Hz as it stands; 1 (°/s)·√s is 3600 °/h/√Hz.
        let (d, l) = noise_density(1.0, ChannelUnit::Rate(RateUnit::DegPerSecond));
        assert!((d - 3600.0).abs() < 1e-9 && l == "°/h/√Hz");
        assert_eq!(ChannelUnit::analysed("degC").unwrap_err().option, "unit");
    }

    #[test]
    fn names_suggest_units() {
        let guess = |n: &str| guess_from_name(n).map(ChannelUnit::name);
        assert_eq!(guess("gyro_x_dps"), Some("deg/s"));
        assert_eq!(guess("acc_x_g"), Some("g"));
        assert_eq!(guess("angular_velocity.x"), Some("rad/s"));
        assert_eq!(guess("linear_acceleration_z"), Some("m/s2"));
        assert_eq!(guess("Temperature"), Some("degC"));
        assert_eq!(guess("accel_y_mg"), Some("mg"));
        assert_eq!(guess("time"), None);
        // A sensor's name alone says nothing of its unit.
        assert_eq!(guess("gyro_x"), None);
        assert_eq!(guess("accel_z"), None);
        for unit in ["none", "deg/h", "deg/s", "rad/s", "mrad/s", "urad/s", "g", "mg", "ug", "m/s2", "degC"] {
            assert_eq!(ChannelUnit::from_name(unit).unwrap().name(), unit);
        }
    }
}
