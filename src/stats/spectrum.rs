//! The frequency domain: the one-sided power spectral density of a rate (or fractional frequency) by Welch's method,
//! and the deviation a PSD implies.
//!
//! - `psd`: Welch (1967), "The use of fast Fourier transform for the estimation of power spectra": segments of L
//!   samples overlapping by half, each with its mean removed and a Hann window w[n] = ½(1 − cos 2πn/L), averaged as
//!   S(f_k) = 2·|Σ w[n]x[n]e^{−2πikn/L}|² / (f_s·Σw²) at f_k = k·f_s/L (one-sided; DC and Nyquist not doubled) —
//!   the scaling of scipy.signal.welch's "density". A segment holding a missing sample is left out. EDF per bin
//!   (Percival & Walden 1993, eq. 292b): ν = 2K / (1 + 2·Σ_{j=1}^{K−1} (1 − j/K)·ρ²(j)), with ρ(1) = 1/6 for
//!   Hann at 50 % overlap and ρ(j ≥ 2) = 0; half that at DC and Nyquist, where the estimate has one degree of freedom
//!   a segment.
//! - `psd_to_deviation`: NIST SP 1065 eqs. 65–66, σ²(τ) = 2∫₀^∞ S_y(f)·sin⁴(πfτ)/(πfτ)² df for the Allan variance and
//!   2∫ S_y(f)·sin⁶(πfτ)/(πfτ)⁴ df for the modified one (as AllanTools' psd2allan), with S_y interpolated as a power
//!   law between the given frequencies (linearly where it is not positive).

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

use crate::OptionError;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Spectrum {
    /// Fourier frequencies (Hz), 0 … f_s/2.
    pub f: Vec<f64>,
    /// One-sided PSD, unit²/Hz.
    pub psd: Vec<f64>,
    /// Degrees of freedom of each value.
    pub edf: Vec<f64>,
    /// Segments averaged, and their length in samples.
    pub segments: usize,
    pub segment_length: usize,
}

/// Welch's PSD of `rate` sampled every `tau0` s, in `segments` half-overlapping segments (default 8).
pub fn psd(rate: &[f64], tau0: f64, segments: Option<usize>) -> Result<Spectrum, OptionError> {
    if !(tau0.is_finite() && tau0 > 0.0) {
        return Err(OptionError::new(
            "tau0",
            format!("must be a positive number of seconds (got {tau0})"),
        ));
    }
    let k = segments.unwrap_or(8);
    if k == 0 {
        return Err(OptionError::new("segments", "must be at least 1"));
    }
    // K segments of L overlapping by L/2 span (K + 1)·L/2 samples.
    let length = 2 * rate.len() / (k + 1);
    if length < 4 {
        return Err(OptionError::new(
            "segments",
            format!(
                "{k} segments of a record of {} samples are shorter than 4 samples each",
                rate.len()
            ),
        ));
    }
    let window: Vec<f64> = (0..length)
        .map(|n| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * n as f64 / length as f64).cos()))
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let fs = 1.0 / tau0;
    let fft = FftPlanner::new().plan_fft_forward(length);
    let bins = length / 2 + 1;
    let mut sum = vec![0.0; bins];
    let mut used = 0usize;
    let mut buffer = vec![Complex::new(0.0, 0.0); length];
    let hop = length / 2;
    let mut start = 0;
    while start + length <= rate.len() {
        let segment = &rate[start..start + length];
        start += hop;
        if segment.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let mean = segment.iter().sum::<f64>() / length as f64;
        for ((b, &x), &w) in buffer.iter_mut().zip(segment).zip(&window) {
            *b = Complex::new((x - mean) * w, 0.0);
        }
        fft.process(&mut buffer);
        for (s, b) in sum.iter_mut().zip(&buffer) {
            *s += b.norm_sqr();
        }
        used += 1;
    }
    if used == 0 {
        return Err(OptionError::new(
            "data",
            "every segment holds a missing sample: no PSD (use fewer segments, or fill the gaps)",
        ));
    }
    let nyquist = length % 2 == 0;
    let scale = 1.0 / (fs * power * used as f64);
    let rho1 = 1.0 / 6.0;
    let kf = used as f64;
    let edf = 2.0 * kf / (1.0 + 2.0 * (1.0 - 1.0 / kf).max(0.0) * rho1 * rho1);
    let mut out = Spectrum {
        segments: used,
        segment_length: length,
        ..Spectrum::default()
    };
    for (i, s) in sum.iter().enumerate() {
        let edge = i == 0 || (nyquist && i == bins - 1);
        out.f.push(i as f64 * fs / length as f64);
        out.psd.push(s * scale * if edge { 1.0 } else { 2.0 });
        out.edf.push(if edge { edf / 2.0 } else { edf });
    }
    Ok(out)
}

/// Which deviation `psd_to_deviation` gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviationKind {
    Allan,
    Modified,
}

impl DeviationKind {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        match name {
            "adev" => Ok(Self::Allan),
            "mdev" => Ok(Self::Modified),
            other => Err(OptionError::new(
                "kind",
                format!("unknown kind \"{other}\"; expected adev or mdev"),
            )),
        }
    }

    /// |H(f)|² of the deviation at x = πfτ, and its average over the oscillation (for x ≫ 1: sin⁴ → 3/8, sin⁶ → 5/16).
    fn kernel(self, x: f64) -> f64 {
        if x < 1e-4 {
            // sin x / x → 1: sin⁴x/x² → x², sin⁶x/x⁴ → x².
            return x * x;
        }
        let s = x.sin();
        match self {
            Self::Allan => s.powi(4) / (x * x),
            Self::Modified => s.powi(6) / x.powi(4),
        }
    }

    fn averaged_kernel(self, x: f64) -> f64 {
        match self {
            Self::Allan => 0.375 / (x * x),
            Self::Modified => 0.3125 / x.powi(4),
        }
    }
}

/// Past this many oscillations of the kernel (fτ), it is replaced by its average: the rest of the oscillation adds
/// O(1/(fτ)) of the part beyond, which itself falls as 1/(fτ)².
const AVERAGED_BEYOND: f64 = 200.0;
/// Simpson steps per oscillation of the kernel.
const STEPS_PER_CYCLE: f64 = 24.0;

/// S_y at `f` between grid points i and i + 1: a power law through them where both are positive, else a line.
fn interpolate(f: &[f64], s: &[f64], i: usize, x: f64) -> f64 {
    let (f0, f1, s0, s1) = (f[i], f[i + 1], s[i], s[i + 1]);
    if f0 > 0.0 && s0 > 0.0 && s1 > 0.0 {
        let slope = (s1 / s0).ln() / (f1 / f0).ln();
        s0 * (x / f0).powf(slope)
    } else {
        s0 + (s1 - s0) * (x - f0) / (f1 - f0)
    }
}

/// σ(τ) at each τ from the one-sided PSD `psd` (unit²/Hz) given at increasing frequencies `f` (Hz); the integral
/// covers f[0] … f[last].
pub fn psd_to_deviation(
    f: &[f64],
    psd: &[f64],
    taus: &[f64],
    kind: DeviationKind,
) -> Result<Vec<f64>, OptionError> {
    if f.len() != psd.len() || f.len() < 2 {
        return Err(OptionError::new(
            "psd",
            "give f and psd of one length, at least two frequencies",
        ));
    }
    if f.windows(2).any(|w| !(w[1] > w[0])) || f[0] < 0.0 {
        return Err(OptionError::new(
            "f",
            "the frequencies must be ≥ 0 and strictly increasing",
        ));
    }
    if let Some(v) = psd.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(OptionError::new(
            "psd",
            format!("a PSD value must be finite and ≥ 0 (got {v})"),
        ));
    }
    if let Some(t) = taus.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
        return Err(OptionError::new("taus", format!("a τ must be positive (got {t})")));
    }
    Ok(taus
        .iter()
        .map(|&tau| {
            let mut total = 0.0;
            for i in 0..f.len() - 1 {
                let (a, b) = (f[i], f[i + 1]);
                let averaged = a * tau >= AVERAGED_BEYOND;
                let kernel = |x: f64| {
                    if averaged {
                        kind.averaged_kernel(x)
                    } else {
                        kind.kernel(x)
                    }
                };
                // Steps to follow the kernel's oscillation (or, where averaged, its 1/x² fall) and the power law.
                let cycles = if averaged { 0.0 } else { (b - a) * tau };
                let spread = if a > 0.0 { (b / a).ln().abs() } else { 1.0 };
                let steps = ((cycles * STEPS_PER_CYCLE).ceil() as usize)
                    .max((spread * 8.0).ceil() as usize)
                    .clamp(2, 1 << 20);
                let steps = steps + steps % 2;
                let h = (b - a) / steps as f64;
                let mut sum = 0.0;
                for j in 0..=steps {
                    let x = a + j as f64 * h;
                    let weight = if j == 0 || j == steps {
                        1.0
                    } else if j % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    sum += weight * interpolate(f, psd, i, x) * kernel(std::f64::consts::PI * x * tau);
                }
                total += sum * h / 3.0;
            }
            (2.0 * total).sqrt()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// S_y = h·f^α on a log grid from 1e-6 to 1e3 Hz.
    fn power_law(h: f64, alpha: f64) -> (Vec<f64>, Vec<f64>) {
        let f: Vec<f64> = (0..=4500).map(|i| 1e-6 * 10f64.powf(i as f64 / 500.0)).collect();
        let s = f.iter().map(|&x| h * x.powf(alpha)).collect();
        (f, s)
    }

    #[test]
    fn the_integral_gives_the_closed_forms() {
        // NIST SP 1065 Table 11: white FM σ² = h₀/(2τ); flicker FM 2·ln2·h₋₁; random-walk FM (2π²/3)·h₋₂·τ.
        let taus = [1.0, 10.0, 100.0];
        let cases: [(f64, Box<dyn Fn(f64) -> f64>); 3] = [
            (0.0, Box::new(|t| 1e-20 / (2.0 * t))),
            (-1.0, Box::new(|_| 2.0 * std::f64::consts::LN_2 * 1e-20)),
            (-2.0, Box::new(|t| 2.0 * std::f64::consts::PI.powi(2) / 3.0 * 1e-20 * t)),
        ];
        for (alpha, closed) in cases {
            let (f, s) = power_law(1e-20, alpha);
            let got = psd_to_deviation(&f, &s, &taus, DeviationKind::Allan).unwrap();
            for (g, &t) in got.iter().zip(&taus) {
                let want = closed(t).sqrt();
                assert!((g / want - 1.0).abs() < 1e-3, "α {alpha} τ {t}: {g} vs {want}");
            }
        }
        // The modified Allan variance of white FM at large m: h₀/(4τ) (SP 1065 Table 11, Mod σ² = h₀/(4τ)).
        let (f, s) = power_law(1e-20, 0.0);
        let m = psd_to_deviation(&f, &s, &[10.0], DeviationKind::Modified).unwrap()[0];
        assert!((m / (1e-20f64 / 40.0).sqrt() - 1.0).abs() < 1e-3, "{m}");
        assert!(psd_to_deviation(&f[..1], &s[..1], &[1.0], DeviationKind::Allan).is_err());
        assert_eq!(DeviationKind::from_name("hdev").unwrap_err().option, "kind");
    }

    #[test]
    fn a_white_record_has_the_level_its_variance_says() {
        // White noise of variance σ² at f_s: S = 2σ²/f_s one-sided.
        let x = crate::simulate::white(1 << 16, 2.0, 5);
        let s = psd(&x, 0.01, Some(15)).unwrap();
        assert_eq!(s.segments, 15);
        let level = 2.0 * 4.0 * 0.01;
        let band = &s.psd[10..s.psd.len() - 10];
        let mean = band.iter().sum::<f64>() / band.len() as f64;
        assert!((mean / level - 1.0).abs() < 0.02, "{mean} vs {level}");
        assert!((s.edf[5] - 30.0 / (1.0 + 2.0 * (14.0 / 15.0) / 36.0)).abs() < 1e-9);
        assert_eq!(s.edf[0], s.edf[5] / 2.0);
        assert!(psd(&x[..5], 0.01, Some(8)).is_err());
        let mut gappy = x.clone();
        gappy[100] = f64::NAN;
        assert_eq!(psd(&gappy, 0.01, Some(15)).unwrap().segments, 14);
    }
}
