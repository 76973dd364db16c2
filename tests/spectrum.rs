//! Welch's PSD on simulated power-law noises: each bin's 95 % interval from its EDF holds the true h_α·f^α in
//! 95 % of seeds; and the deviation the true PSD implies is the record's Allan deviation.
#![cfg(not(target_arch = "wasm32"))]

use davar::simulate::white;
use davar::stats::spectrum::{psd, psd_to_deviation, DeviationKind};
use statrs::distribution::{ChiSquared, ContinuousCDF};

const TAU0: f64 = 0.01;

/// Seeds whose interval at bins `bins` holds `truth(f)`, out of `seeds`, for records made by `record(seed)`.
fn coverage(record: impl Fn(u64) -> Vec<f64>, truth: impl Fn(f64) -> f64, bins: &[usize], seeds: u64) -> (u32, u32) {
    let (mut held, mut tried) = (0, 0);
    for seed in 0..seeds {
        let s = psd(&record(seed), TAU0, Some(15)).unwrap();
        for &b in bins {
            let chi = ChiSquared::new(s.edf[b]).unwrap();
            let (lo, hi) = (s.edf[b] * s.psd[b] / chi.inverse_cdf(0.975), s.edf[b] * s.psd[b] / chi.inverse_cdf(0.025));
            let t = truth(s.f[b]);
            held += (lo <= t && t <= hi) as u32;
            tried += 1;
        }
    }
    (held, tried)
}

#[test]
fn power_law_noises_are_given_back_within_their_intervals() {
    let sigma = 1.5;
    let n = 1 << 15;
    // White FM: S_y = h₀ = 2σ²τ0.
    let h0 = 2.0 * sigma * sigma * TAU0;
    let (held, tried) = coverage(|seed| white(n, sigma, 100 + seed), |_| h0, &[100, 700, 1500], 200);
    eprintln!("white FM: h₀ within its 95 % interval at {held} of {tried}");
    assert!(held * 100 >= 95 * tried, "{held} of {tried}");
    // Random-walk FM (white noise summed): S_y = 2σ²τ0 / (2 sin πfτ0)², h₋₂/f² at f ≪ f_s with h₋₂ = σ²/(2π²τ0).
    let walk = |seed: u64| {
        white(n, sigma, 500 + seed)
            .iter()
            .scan(0.0, |x, w| {
                *x += w;
                Some(*x)
            })
            .collect::<Vec<f64>>()
    };
    let rw = |f: f64| h0 / (2.0 * (std::f64::consts::PI * f * TAU0).sin()).powi(2);
    let (held, tried) = coverage(walk, rw, &[40, 100, 400], 200);
    eprintln!("random-walk FM: h₋₂/f² within its 95 % interval at {held} of {tried}");
    assert!(held * 100 >= 95 * tried, "{held} of {tried}");
}

#[test]
fn the_deviation_of_the_true_psd_is_the_records_allan_deviation() {
    // White FM of σ at τ0: the Allan deviation is σ·√(τ0/τ), from the PSD h₀ = 2σ²τ0 up to the Nyquist frequency
    // (a sampled record has no power beyond it).
    let f: Vec<f64> = (0..=5000).map(|i| i as f64 * 0.01).collect();
    let s = vec![2.0 * TAU0; f.len()];
    let taus = [0.1, 1.0, 10.0];
    let from_psd = psd_to_deviation(&f, &s, &taus, DeviationKind::Allan).unwrap();
    for (d, &t) in from_psd.iter().zip(&taus) {
        let want = (TAU0 / t).sqrt();
        assert!((d / want - 1.0).abs() < 0.02, "τ {t}: {d} vs {want}");
    }
}
