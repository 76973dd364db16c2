//! What the samples of a record are (shared/DESIGN.md §2b) and their conversion to the rate the engine takes.
//!
//! `rate` w[j] as it is; `increment` Δθ[j] (an IMU's angle per sample): w[j] = Δθ[j]/τ0; `angle` θ[j] (unit·s,
//! accumulated): w[j] = (θ[j+1] − θ[j])/τ0, one sample fewer, and a missing angle invalidates the two rates beside
//! it. Clock users' names: "frequency" is a rate, "phase" an angle (NIST SP 1065 eq. 5, y = Δx/τ0).

use crate::OptionError;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputKind {
    #[default]
    Rate,
    Angle,
    Increment,
}

impl InputKind {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        match name {
            "rate" | "frequency" => Ok(Self::Rate),
            "angle" | "phase" => Ok(Self::Angle),
            "increment" => Ok(Self::Increment),
            other => Err(OptionError::new(
                "input",
                format!(
                    "unknown input kind \"{other}\"; expected rate, angle, increment, frequency or phase"
                ),
            )),
        }
    }
}

/// Streaming conversion to rate: chunks of any size give the same rates as the whole record.
#[derive(Debug, Clone)]
pub struct ToRate {
    kind: InputKind,
    tau0: f64,
    /// The last angle of the previous chunk (angle input).
    previous: Option<f64>,
}

impl ToRate {
    pub fn new(kind: InputKind, tau0: f64) -> Self {
        Self {
            kind,
            tau0,
            previous: None,
        }
    }

    /// The rates of `samples`; for `Rate` the input itself, borrowed.
    pub fn convert<'a>(&mut self, samples: &'a [f64]) -> std::borrow::Cow<'a, [f64]> {
        use std::borrow::Cow;
        match self.kind {
            InputKind::Rate => Cow::Borrowed(samples),
            InputKind::Increment => Cow::Owned(samples.iter().map(|d| d / self.tau0).collect()),
            InputKind::Angle => {
                let mut out = Vec::with_capacity(samples.len());
                for &theta in samples {
                    if let Some(before) = self.previous {
                        out.push((theta - before) / self.tau0);
                    }
                    self.previous = Some(theta);
                }
                Cow::Owned(out)
            }
        }
    }
}

/// A whole record converted to rate.
pub fn to_rate(samples: &[f64], kind: InputKind, tau0: f64) -> std::borrow::Cow<'_, [f64]> {
    ToRate::new(kind, tau0).convert(samples)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate;
    use crate::stats::{allan, AllanOptions, Davar, DavarConfig};

    #[test]
    fn the_same_motion_gives_the_same_adev_from_any_kind() {
        let tau0 = 0.01;
        let rate = simulate::white(20_000, 3.0, 11);
        let increments: Vec<f64> = rate.iter().map(|w| w * tau0).collect();
        let angle: Vec<f64> = std::iter::once(0.0)
            .chain(increments.iter().scan(0.0, |s, d| {
                *s += d;
                Some(*s)
            }))
            .collect();
        let adev = |samples: &[f64], input: InputKind| {
            allan(
                samples,
                &AllanOptions {
                    input,
                    ..AllanOptions::new(tau0)
                },
            )
            .unwrap()
            .adev
        };
        let reference = adev(&rate, InputKind::Rate);
        for (samples, kind) in [
            (&increments, InputKind::Increment),
            (&angle, InputKind::Angle),
        ] {
            for (a, b) in adev(samples, kind).iter().zip(&reference) {
                assert!((a / b - 1.0).abs() < 1e-9, "{kind:?}: {a} vs {b}");
            }
        }
        // Davar, angle input fed in uneven chunks: the same windows as the rate.
        let cfg = DavarConfig::new(tau0, 2000, 500);
        let from_rate = Davar::run(&cfg, &rate).unwrap();
        let mut d = Davar::new(&DavarConfig {
            input: InputKind::Angle,
            ..cfg
        })
        .unwrap();
        for chunk in angle.chunks(777) {
            d.push(chunk).unwrap();
        }
        let from_angle = d.finish();
        assert_eq!(from_angle.count(), from_rate.count());
        for (a, b) in from_angle.avar.iter().zip(&from_rate.avar) {
            assert!((a / b - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_missing_angle_invalidates_the_rates_beside_it() {
        let rates = to_rate(&[0.0, 1.0, f64::NAN, 3.0, 4.0], InputKind::Angle, 1.0);
        assert_eq!(rates[0], 1.0);
        assert!(rates[1].is_nan() && rates[2].is_nan());
        assert_eq!(rates[3], 1.0);
        assert_eq!(InputKind::from_name("phase").unwrap(), InputKind::Angle);
        assert_eq!(InputKind::from_name("frequency").unwrap(), InputKind::Rate);
        assert_eq!(InputKind::from_name("speed").unwrap_err().option, "input");
    }
}
