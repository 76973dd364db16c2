//! Numerical edge cases, each with its asserted result, through `allan()` and both DAVAR engines.

use davar::simulate::{self, Gaussian};
use davar::stats::{
    allan, Algorithm, AllanOptions, Davar, DavarConfig, DavarWindows, GapPolicy, InputKind, TauGrid,
};

fn both(rate: &[f64], window: usize, step: usize, gaps: GapPolicy) -> [DavarWindows; 2] {
    [Algorithm::Fast, Algorithm::Classical].map(|algorithm| {
        let cfg = DavarConfig {
            algorithm,
            gaps,
            taus: TauGrid::All,
            ..DavarConfig::new(0.01, window, step)
        };
        Davar::run(&cfg, rate).unwrap()
    })
}

#[test]
fn constant_input_is_exactly_zero_and_never_nan() {
    let w = vec![15.04107; 3000];
    assert!(allan(
        &w,
        &AllanOptions {
            taus: TauGrid::All,
            ..AllanOptions::new(0.01)
        }
    )
    .unwrap()
    .avar
    .iter()
    .all(|&v| v == 0.0));
    for out in both(&w, 500, 7, GapPolicy::Omit) {
        assert!(out.avar.iter().all(|&v| v == 0.0));
    }
}

#[test]
fn a_bias_of_1e9_costs_nothing() {
    let mut g = Gaussian::new(4);
    let w: Vec<f64> = (0..20_000).map(|_| 1e9 + g.next()).collect();
    let [fast, classical] = both(&w, 2000, 500, GapPolicy::Omit);
    for (a, b) in fast.avar.iter().zip(&classical.avar) {
        assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
    }
    // m = 1 of white noise σ = 1: AVAR ≈ 1 (the data carry 1e9's rounding, 1.2e-7, far below σ).
    let r = allan(
        &w,
        &AllanOptions {
            taus: TauGrid::Explicit(vec![1]),
            ..AllanOptions::new(0.01)
        },
    )
    .unwrap();
    assert!((r.avar[0] - 1.0).abs() < 0.05, "{}", r.avar[0]);
}

#[test]
fn denormal_rates_give_zero_not_nan() {
    // Squares of second differences of 1e-310 lie below the smallest f64: the variance rounds to exactly 0.
    let w: Vec<f64> = simulate::white(2000, 1.0, 5)
        .iter()
        .map(|v| v * 1e-310)
        .collect();
    let r = allan(&w, &AllanOptions::new(1.0)).unwrap();
    assert!(r.avar.iter().all(|&v| v == 0.0), "{:?}", r.avar);
    for out in both(&w, 400, 40, GapPolicy::Omit) {
        assert!(out.avar.iter().all(|&v| v == 0.0));
    }
}

#[test]
fn values_near_f64_max_are_refused_with_their_place() {
    let mut w = vec![1.0; 100];
    w[42] = 1.7e308;
    let e = allan(&w, &AllanOptions::new(1.0)).unwrap_err();
    assert_eq!(e.option, "rate");
    assert!(
        e.reason.starts_with("sample 42 is 170000000000000000000"),
        "{}",
        e.reason
    );
    let mut d = Davar::new(&DavarConfig::new(1.0, 10, 1)).unwrap();
    d.push(&[1.0; 30]).unwrap();
    let e = d.push(&w).unwrap_err().to_string();
    assert!(e.starts_with("sample 72 is "), "{e}");
    // The refused chunk left the engine as it was.
    assert_eq!(d.push(&[1.0; 10]).unwrap(), 31);
    let e = Davar::run(&DavarConfig::new(1.0, 10, 1), &w).unwrap_err();
    assert_eq!(
        (e.option, e.reason.starts_with("sample 42 is ")),
        ("rate", true)
    );
    w[42] = f64::NEG_INFINITY;
    assert!(allan(&w, &AllanOptions::new(1.0))
        .unwrap_err()
        .reason
        .starts_with("sample 42 is -inf"));
    // Found wherever it is, among missing samples too.
    let mut long = vec![1.0; 1000];
    long[3] = f64::NAN;
    long[777] = -2e100;
    let e = Davar::run(&DavarConfig::new(1.0, 10, 1), &long).unwrap_err();
    assert!(e.reason.starts_with("sample 777 is -2"), "{}", e.reason);
    // A conversion to rate can take a sample beyond the range: increments of 1e-50 every 1e-300 s.
    let increments = DavarConfig {
        input: InputKind::Increment,
        ..DavarConfig::new(1e-300, 10, 1)
    };
    let e = Davar::run(&increments, &[1e-50; 20]).unwrap_err();
    assert!(e.reason.starts_with("sample 0 is 1"), "{}", e.reason);
    // Large but physical-range values are fine.
    w[42] = 1e90;
    assert!(allan(&w, &AllanOptions::new(1.0))
        .unwrap()
        .avar
        .iter()
        .all(|v| v.is_finite()));
}

#[test]
fn a_record_of_gaps_but_one_window() {
    let mut w = vec![f64::NAN; 5000];
    let good = simulate::white(200, 1.0, 6);
    w[1000..1200].copy_from_slice(&good);
    let [omit, classical] = both(&w, 200, 50, GapPolicy::Omit);
    for (a, b) in omit.avar.iter().zip(&classical.avar) {
        assert!((a.is_nan() && b.is_nan()) || (a / b - 1.0).abs() < 1e-9);
    }
    let taus = 99;
    for k in 0..omit.count() {
        let row = &omit.avar[k * taus..(k + 1) * taus];
        if k == 20 {
            let reference = allan(
                &good,
                &AllanOptions {
                    taus: TauGrid::All,
                    ..AllanOptions::new(0.01)
                },
            )
            .unwrap();
            for (a, b) in row.iter().zip(&reference.avar) {
                assert!((a / b - 1.0).abs() < 1e-12);
            }
        } else {
            // Windows 18–22 overlap the good stretch partly; below 50 % coverage they are NaN, never a number.
            let covered = (k * 50..k * 50 + 200).filter(|&j| !w[j].is_nan()).count();
            if covered < 100 {
                assert!(row.iter().all(|v| v.is_nan()), "window {k}");
            }
        }
    }
    let [zero, _] = both(&w, 200, 50, GapPolicy::Zero);
    assert!(zero.avar.iter().all(|v| !v.is_nan()));
    assert_eq!(zero.avar[0], 0.0);
}
