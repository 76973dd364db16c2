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
    let mut welch = WelchStream::new(length, tau0, 1);
    welch.push(rate);
    welch.spectrum().ok_or_else(|| {
        OptionError::new(
            "data",
            "every segment holds a missing sample: no PSD (use fewer segments, or fill the gaps)",
        )
    })
}

/// Welch's averaging as the samples stream: every `stride`-th half-overlapping segment of `length` samples (every
/// one for a stride of 1) is transformed and its periodogram added. At most one segment's samples are held, and
/// samples no segment taken covers are passed over without a copy.
pub struct WelchStream {
    length: usize,
    tau0: f64,
    stride: u64,
    window: Vec<f64>,
    power: f64,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    /// Samples of the next segment taken, from its start on.
    pending: Vec<f64>,
    /// That segment's number (a multiple of the stride), and the samples seen.
    next: u64,
    position: u64,
    sum: Vec<f64>,
    used: usize,
    buffer: Vec<Complex<f64>>,
}

impl WelchStream {
    pub fn new(length: usize, tau0: f64, stride: u64) -> Self {
        let length = length.max(4);
        let window: Vec<f64> = (0..length)
            .map(|n| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * n as f64 / length as f64).cos()))
            .collect();
        Self {
            power: window.iter().map(|w| w * w).sum(),
            window,
            fft: FftPlanner::new().plan_fft_forward(length),
            length,
            tau0,
            stride: stride.max(1),
            pending: Vec::with_capacity(length),
            next: 0,
            position: 0,
            sum: vec![0.0; length / 2 + 1],
            used: 0,
            buffer: vec![Complex::new(0.0, 0.0); length],
        }
    }

    pub fn push(&mut self, mut samples: &[f64]) {
        let hop = (self.length / 2) as u64;
        while !samples.is_empty() {
            let start = self.next * hop;
            if self.pending.is_empty() && self.position < start {
                let skip = (start - self.position).min(samples.len() as u64) as usize;
                samples = &samples[skip..];
                self.position += skip as u64;
                continue;
            }
            let take = (self.length - self.pending.len()).min(samples.len());
            self.pending.extend_from_slice(&samples[..take]);
            samples = &samples[take..];
            self.position += take as u64;
            if self.pending.len() == self.length {
                self.add_segment();
                self.next += self.stride;
                // The next segment taken starts stride·hop later: inside this one only for a stride of 1.
                let offset = (self.stride * hop) as usize;
                if offset < self.length {
                    self.pending.drain(..offset);
                } else {
                    self.pending.clear();
                }
            }
        }
    }

    /// The periodogram of the full segment held, unless it holds a missing sample.
    fn add_segment(&mut self) {
        let segment = &self.pending[..self.length];
        if segment.iter().any(|v| !v.is_finite()) {
            return;
        }
        let mean = segment.iter().sum::<f64>() / self.length as f64;
        for ((b, &x), &w) in self.buffer.iter_mut().zip(segment).zip(&self.window) {
            *b = Complex::new((x - mean) * w, 0.0);
        }
        self.fft.process(&mut self.buffer);
        for (s, b) in self.sum.iter_mut().zip(&self.buffer) {
            *s += b.norm_sqr();
        }
        self.used += 1;
    }

    /// The PSD of the segments so far; None before the first.
    pub fn spectrum(&self) -> Option<Spectrum> {
        if self.used == 0 {
            return None;
        }
        let (length, bins) = (self.length, self.sum.len());
        let fs = 1.0 / self.tau0;
        let nyquist = length % 2 == 0;
        let scale = 1.0 / (fs * self.power * self.used as f64);
        // Neighbouring segments overlap by half (correlation 1/6 with Hann); a stride of 2 or more leaves none.
        let rho1 = if self.stride == 1 { 1.0 / 6.0 } else { 0.0 };
        let kf = self.used as f64;
        let edf = 2.0 * kf / (1.0 + 2.0 * (1.0 - 1.0 / kf).max(0.0) * rho1 * rho1);
        let mut out = Spectrum {
            segments: self.used,
            segment_length: length,
            ..Spectrum::default()
        };
        for (i, s) in self.sum.iter().enumerate() {
            let edge = i == 0 || (nyquist && i == bins - 1);
            out.f.push(i as f64 * fs / length as f64);
            out.psd.push(s * scale * if edge { 1.0 } else { 2.0 });
            out.edf.push(if edge { edf / 2.0 } else { edf });
        }
        Some(out)
    }
}

/// The power law S(f) ∝ f^α the PSD follows over each decade of frequency (least squares of log S against log f,
/// DC left out): `(f_lo, f_hi, α)`; decades with fewer than 4 bins are skipped.
pub fn power_law_slopes(f: &[f64], psd: &[f64]) -> Vec<(f64, f64, f64)> {
    let points: Vec<(f64, f64)> = f
        .iter()
        .zip(psd)
        .filter(|(f, s)| **f > 0.0 && **s > 0.0)
        .map(|(f, s)| (f.log10(), s.log10()))
        .collect();
    let Some((first, last)) = points.first().zip(points.last()) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut decade = first.0.floor();
    while decade < last.0 {
        let inside: Vec<&(f64, f64)> = points.iter().filter(|p| p.0 >= decade && p.0 < decade + 1.0).collect();
        if inside.len() >= 4 {
            let n = inside.len() as f64;
            let (mx, my) = (inside.iter().map(|p| p.0).sum::<f64>() / n, inside.iter().map(|p| p.1).sum::<f64>() / n);
            let sxy: f64 = inside.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let sxx: f64 = inside.iter().map(|p| (p.0 - mx).powi(2)).sum();
            if sxx > 0.0 {
                let lo = inside[0].0.max(decade);
                let hi = inside[inside.len() - 1].0;
                out.push((10f64.powf(lo), 10f64.powf(hi), sxy / sxx));
            }
        }
        decade += 1.0;
    }
    out
}

/// The power-law noise a PSD slope α of a rate (or fractional frequency) is, rounded to the nearest of the five
/// (SP 1065 Table 5: S_y ∝ f^α; for a gyro's rate α = 0 is angle random walk, −2 rate random walk).
pub fn noise_of_slope(alpha: f64) -> &'static str {
    match alpha.round().clamp(-2.0, 2.0) as i32 {
        2 => "white PM (white angle noise)",
        1 => "flicker PM",
        0 => "white FM (angle random walk)",
        -1 => "flicker FM (bias instability)",
        _ => "random-walk FM (rate random walk)",
    }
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
        // Streamed in any pieces, the same spectrum; every other segment: half of them, no overlap in the EDF.
        let mut streamed = WelchStream::new(s.segment_length, 0.01, 1);
        for piece in x.chunks(777) {
            streamed.push(piece);
        }
        assert_eq!(streamed.spectrum().unwrap(), s);
        let mut sparse = WelchStream::new(s.segment_length, 0.01, 2);
        sparse.push(&x);
        let sparse = sparse.spectrum().unwrap();
        assert_eq!((sparse.segments, sparse.edf[5]), (8, 16.0));
    }

    #[test]
    fn slopes_read_the_power_law() {
        let f: Vec<f64> = (0..=4000).map(|i| i as f64 * 0.025).collect();
        let s: Vec<f64> = f.iter().map(|&x| 3.0 * x.powi(-2)).collect();
        let slopes = power_law_slopes(&f, &s);
        assert!(!slopes.is_empty() && slopes.iter().all(|(_, _, a)| (a + 2.0).abs() < 1e-9), "{slopes:?}");
        assert_eq!(noise_of_slope(-1.9), "random-walk FM (rate random walk)");
        assert_eq!(noise_of_slope(0.2), "white FM (angle random walk)");
    }
}
