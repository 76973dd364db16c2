//! The temperature effect on simulated gyros beside a temperature ramp: a N that rises with the temperature is
//! found with an honest σ, and a stationary gyro shows no effect but by chance.
#![cfg(not(target_arch = "wasm32"))]

use davar::stats::temperature::{temperature_effect, TemperatureEffect};
use davar::stats::{Davar, DavarConfig, TauGrid};

const TAU0: f64 = 0.01;
const SAMPLES: usize = 200_000;
const WINDOW: usize = 4000;
const STEP: usize = 1000;

/// A ramp from 20 to 80 °C over the record, and each window's mean of it (the ramp at its centre).
fn window_temperatures(windows: usize) -> Vec<f64> {
    let span = (SAMPLES - 1) as f64;
    (0..windows)
        .map(|k| 20.0 + 60.0 * ((k * STEP) as f64 + (WINDOW - 1) as f64 / 2.0) / span)
        .collect()
}

/// N of every window of a white gyro whose σ goes from `start` to `end` over the record, read off the −½ line
/// at τ0 (N = ADEV(τ0)·√τ0, IEEE-952 Annex C), and the temperature's effect on it.
fn effect(start: f64, end: f64, seed: u64) -> TemperatureEffect {
    let rate = davar::simulate::white_growing(SAMPLES, start, end, seed);
    let config = DavarConfig {
        taus: TauGrid::Octave,
        ..DavarConfig::new(TAU0, WINDOW, STEP)
    };
    let mut davar = Davar::new(&config).unwrap();
    davar.push(&rate).unwrap();
    let w = davar.finish();
    let taus = davar.m().len();
    let n: Vec<f64> = w.avar.chunks_exact(taus).map(|row| (row[0] * TAU0).sqrt()).collect();
    temperature_effect(&window_temperatures(n.len()), &n, WINDOW as u64, STEP as u64).unwrap()
}

#[test]
fn a_noise_that_rises_with_temperature_gives_back_its_slope() {
    // σ from 1 to 2 over 20 → 80 °C: N = σ·√τ0 rises by √τ0/60 per °C.
    let truth = TAU0.sqrt() / 60.0;
    let seeds = 200;
    let mut within = 0;
    let mut pulls = Vec::new();
    for seed in 0..seeds {
        let e = effect(1.0, 2.0, 1000 + seed);
        let pull = (e.slope - truth) / e.slope_err;
        pulls.push(pull);
        within += (pull.abs() <= 2.0) as u32;
        assert!(e.p < 1e-6 && e.rho > 0.5, "seed {seed}: {e:?}");
    }
    let rms = (pulls.iter().map(|p| p * p).sum::<f64>() / pulls.len() as f64).sqrt();
    let mean = pulls.iter().sum::<f64>() / pulls.len() as f64;
    eprintln!("slope within 2σ in {within} of {seeds} seeds; pull mean {mean:.3}, rms {rms:.3}");
    assert!(within * 100 >= 95 * seeds as u32, "within 2σ in {within} of {seeds}");
}

#[test]
fn a_stationary_gyro_beside_a_ramp_shows_an_effect_only_by_chance() {
    let seeds = 200;
    let (mut by_p, mut by_slope) = (0, 0);
    for seed in 0..seeds {
        let e = effect(1.0, 1.0, 5000 + seed);
        by_p += (e.p < 0.05) as u32;
        by_slope += (e.slope.abs() > 2.0 * e.slope_err) as u32;
        assert_eq!(e.independent, 50.0, "⌊196·1000/4000⌋ + 1");
    }
    // The slope's 2σ test is the nominal 4.6 % one; its count is shown beside the p-value's.
    eprintln!("significant at 5 %: by p in {by_p}, by |slope| > 2σ in {by_slope} of {seeds} seeds");
    assert!(by_p * 100 <= 5 * seeds as u32, "p < 0.05 in {by_p} of {seeds}");
}
