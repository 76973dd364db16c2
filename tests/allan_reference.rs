//! `allan()` against published values and hand-computed cases.

use davar::stats::{allan, AllanOptions, GapPolicy, TauGrid};

/// NIST's NBS14 data set: x0 = 1234567890, x[i+1] = 16807·x[i] mod 2147483647, y[i] = x[i]/2147483647.
fn nbs14_1000() -> Vec<f64> {
    let mut x: u64 = 1_234_567_890;
    (0..1000)
        .map(|_| {
            let y = x as f64 / 2_147_483_647.0;
            x = x * 16807 % 2_147_483_647;
            y
        })
        .collect()
}

fn opts(taus: TauGrid) -> AllanOptions {
    AllanOptions {
        taus,
        ..AllanOptions::new(1.0)
    }
}

#[test]
fn nbs14_overlapping_adev_matches_stable32() {
    let r = allan(&nbs14_1000(), &opts(TauGrid::Explicit(vec![1, 10, 100]))).unwrap();
    let published = [0.2922319, 0.09159953, 0.03241343];
    for (got, want) in r.adev.iter().zip(published) {
        assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
    }
    assert_eq!(r.terms, vec![999, 981, 801]);
    assert_eq!(r.tau, vec![1.0, 10.0, 100.0]);
}

#[test]
fn nbs14_confidence_intervals_bracket_the_estimate() {
    let r = allan(&nbs14_1000(), &opts(TauGrid::Octave)).unwrap();
    for i in 0..r.m.len() {
        assert!(
            r.adev_lo[i] < r.adev[i] && r.adev[i] < r.adev_hi[i],
            "m = {}",
            r.m[i]
        );
        assert!(r.edf[i] >= 1.0);
    }
    // Fewer degrees of freedom at long τ: wider relative intervals.
    let width = |i: usize| (r.adev_hi[i] - r.adev_lo[i]) / r.adev[i];
    assert!(width(r.m.len() - 1) > 5.0 * width(0));
}

#[test]
fn constant_input_has_zero_variance() {
    let r = allan(&[17.5; 64], &opts(TauGrid::Octave)).unwrap();
    assert_eq!(r.m, vec![1, 2, 4, 8, 16]);
    assert!(r.avar.iter().all(|&v| v == 0.0), "{:?}", r.avar);
}

#[test]
fn a_rate_ramp_gives_the_rate_ramp_term() {
    // w[j] = a·j·τ0 gives θ[k] = a·τ0²·k(k−1)/2, whose second difference over m is D = a·(mτ0)² for every
    // term, so AVAR = D²/(2τ²) = a²τ²/2 (the IEEE-952 rate ramp term with R = a).
    let (a, tau0) = (0.3, 0.5);
    let w: Vec<f64> = (0..200).map(|j| a * j as f64 * tau0).collect();
    let r = allan(
        &w,
        &AllanOptions {
            taus: TauGrid::All,
            ..AllanOptions::new(tau0)
        },
    )
    .unwrap();
    for (&tau, &avar) in r.tau.iter().zip(&r.avar) {
        let want = a * a * tau * tau / 2.0;
        assert!(
            (avar / want - 1.0).abs() < 1e-9,
            "τ = {tau}: {avar} vs {want}"
        );
    }
}

#[test]
fn a_square_wave_by_hand() {
    // w = 1, -1, 1, -1, …, τ0 = 1: D_1[i] = w[i+1] − w[i] = ±2, so AVAR(1) = 4/2 = 2; D_2[i] = 0.
    let w: Vec<f64> = (0..20)
        .map(|j| if j % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let r = allan(&w, &opts(TauGrid::Explicit(vec![1, 2]))).unwrap();
    assert_eq!(r.avar, vec![2.0, 0.0]);
    assert_eq!(r.terms, vec![19, 17]);
}

#[test]
fn missing_samples_follow_the_gap_policy() {
    let mut w: Vec<f64> = (0..20)
        .map(|j| if j % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    w[10] = f64::NAN;
    // m = 1: terms i = 9 and 10 use w[10]; 17 of 19 remain.
    let omit = allan(&w, &opts(TauGrid::Explicit(vec![1]))).unwrap();
    assert_eq!((omit.avar[0], omit.terms[0]), (2.0, 17));
    let zero = allan(
        &w,
        &AllanOptions {
            gaps: GapPolicy::Zero,
            ..opts(TauGrid::Explicit(vec![1]))
        },
    )
    .unwrap();
    assert!((zero.avar[0] - 2.0 * 17.0 / 19.0).abs() < 1e-15);
    // Below the coverage threshold the omit policy answers NaN, never a number from too little data.
    let mut sparse = vec![f64::NAN; 20];
    sparse[0] = 1.0;
    sparse[1] = 2.0;
    let r = allan(&sparse, &opts(TauGrid::Explicit(vec![1]))).unwrap();
    assert!(r.avar[0].is_nan() && r.adev_lo[0].is_nan());
    let r = allan(
        &sparse,
        &AllanOptions {
            min_coverage: 0.0,
            ..opts(TauGrid::Explicit(vec![1]))
        },
    )
    .unwrap();
    assert_eq!((r.avar[0], r.terms[0]), (0.5, 1));
}

#[test]
fn impossible_options_name_the_option() {
    assert_eq!(
        allan(&[1.0; 10], &AllanOptions::new(0.0))
            .unwrap_err()
            .option,
        "tau0"
    );
    assert_eq!(
        allan(
            &[1.0; 10],
            &AllanOptions {
                min_coverage: 2.0,
                ..AllanOptions::new(1.0)
            }
        )
        .unwrap_err()
        .option,
        "minCoverage"
    );
    assert_eq!(
        allan(&[1.0; 3], &AllanOptions::new(1.0))
            .unwrap_err()
            .option,
        "taus"
    );
}

/// Over 1000 seeded records, how often the 68.3 % interval at each m contains the true ADEV; asserts it lies in
/// `range` (of 1000).
fn assert_covers_within(
    ms: &[u32],
    range: std::ops::RangeInclusive<u32>,
    record: impl Fn(u64) -> Vec<f64>,
    true_adev: impl Fn(f64) -> f64,
) {
    let mut covered = vec![0u32; ms.len()];
    for seed in 0..1000 {
        let r = allan(&record(seed), &opts(TauGrid::Explicit(ms.to_vec()))).unwrap();
        for (j, &m) in ms.iter().enumerate() {
            let truth = true_adev(m as f64);
            if r.adev_lo[j] <= truth && truth <= r.adev_hi[j] {
                covered[j] += 1;
            }
        }
    }
    for (j, &c) in covered.iter().enumerate() {
        assert!(
            range.contains(&c),
            "m = {}: covered in {c} of 1000 runs",
            ms[j]
        );
    }
}

/// 65–71.6 % of 1000.
fn assert_covers(ms: &[u32], record: impl Fn(u64) -> Vec<f64>, true_adev: impl Fn(f64) -> f64) {
    assert_covers_within(ms, 650..=716, record, true_adev);
}

#[test]
fn the_68_percent_interval_covers_the_true_adev_of_white_noise_in_68_percent_of_runs() {
    // White rate noise σ = 1 at τ0 = 1: true AVAR(m) = 1/m. 1000 seeded records of 1000 samples.
    let white = |seed| davar::simulate::white(1000, 1.0, seed);
    assert_covers(&[1, 4, 16], white, |m| (1.0 / m).sqrt());
    // At m = 32 and 64 only 31 and 15 blocks remain, and the noise type read from so few blocks (each τ on its
    // own, as Stable32 does) takes white rate noise for angle noise in some records: their narrower interval
    // costs coverage.
    assert_covers_within(&[32, 64], 600..=716, white, |m| (1.0 / m).sqrt());
}

#[test]
fn the_68_percent_interval_covers_the_true_adev_of_a_rate_random_walk_in_68_percent_of_runs() {
    // w[j] = Σ ε, ε ~ N(0, 1), τ0 = 1: the exact overlapping AVAR is (2m² + 1)/(6m). At m = 1 the second
    // differences are the independent steps themselves, which no continuous noise model describes (coverage
    // there is 72 %, the interval slightly wide); from m = 2 on the walk is a walk.
    let walk = |seed: u64| {
        let mut sum = 0.0;
        davar::simulate::white(1000, 1.0, 10_000 + seed)
            .into_iter()
            .map(|e| {
                sum += e;
                sum
            })
            .collect()
    };
    assert_covers(&[2, 4, 16, 64], walk, |m| {
        ((2.0 * m * m + 1.0) / (6.0 * m)).sqrt()
    });
}
