//! DAVAR window layout (DESIGN §1) and the classical engine against `allan()` of each window's samples.

use davar::simulate;
use davar::stats::{allan, Algorithm, AllanOptions, Davar, DavarConfig, GapPolicy, TauGrid};

fn config(window: usize, step: usize, algorithm: Algorithm) -> DavarConfig {
    DavarConfig {
        algorithm,
        taus: TauGrid::All,
        ..DavarConfig::new(0.01, window, step)
    }
}

#[test]
fn window_count_centres_and_terms_follow_the_design() {
    // M = 1000, W = 100, step = 33: k = 0..⌊900/33⌋ = 27, so 28 windows; the last starts at 891 and the 9
    // samples after its end start no window.
    let w = simulate::white(1000, 1.0, 3);
    for algorithm in [Algorithm::Classical, Algorithm::Fast] {
        let out = Davar::run(&config(100, 33, algorithm), &w).unwrap();
        assert_eq!(out.count(), 28);
        assert_eq!(out.k, (0..28).collect::<Vec<u32>>());
        for (k, &t) in out.t_centre.iter().enumerate() {
            assert!((t - (k as f64 * 33.0 + 50.0) * 0.01).abs() < 1e-12);
        }
        // m = 1..=49; terms = W − 2m + 1 with no gaps.
        let taus = 49;
        assert_eq!(out.avar.len(), 28 * taus);
        for (i, &c) in out.terms_valid.iter().enumerate() {
            assert_eq!(c as usize, 100 - 2 * (i % taus + 1) + 1);
        }
    }
}

#[test]
fn classical_windows_equal_allan_of_their_samples() {
    let mut w = simulate::white(700, 2.0, 9);
    for j in 300..340 {
        w[j] = f64::NAN;
    }
    for gaps in [GapPolicy::Omit, GapPolicy::Zero] {
        let cfg = DavarConfig {
            gaps,
            ..config(128, 45, Algorithm::Classical)
        };
        let davar = Davar::new(&cfg).unwrap();
        let m = davar.m().to_vec();
        let out = Davar::run(&cfg, &w).unwrap();
        for k in 0..out.count() {
            let s = k * 45;
            let reference = allan(
                &w[s..s + 128],
                &AllanOptions {
                    taus: TauGrid::Explicit(m.clone()),
                    gaps,
                    ..AllanOptions::new(0.01)
                },
            )
            .unwrap();
            let row = &out.avar[k * m.len()..(k + 1) * m.len()];
            for (a, b) in row.iter().zip(&reference.avar) {
                assert!(
                    a == b || (a.is_nan() && b.is_nan()),
                    "window {k}: {a} vs {b}"
                );
            }
            assert_eq!(
                &out.terms_valid[k * m.len()..(k + 1) * m.len()],
                &reference.terms[..]
            );
        }
    }
}

#[test]
fn steps_longer_than_the_window_skip_samples() {
    let w = simulate::white(1000, 1.0, 4);
    for algorithm in [Algorithm::Classical, Algorithm::Fast] {
        let out = Davar::run(
            &DavarConfig {
                taus: TauGrid::Octave,
                ..config(50, 120, algorithm)
            },
            &w,
        )
        .unwrap();
        assert_eq!(out.count(), 1 + (1000 - 50) / 120);
        let r = allan(&w[240..290], &AllanOptions::new(0.01)).unwrap();
        let taus = r.m.len();
        for (a, b) in out.avar[2 * taus..3 * taus].iter().zip(&r.avar) {
            assert!((a / b - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn chunked_pushes_and_take_deliver_every_window_once() {
    let w = simulate::white(5000, 1.0, 5);
    let cfg = config(400, 37, Algorithm::Fast);
    let whole = Davar::run(&cfg, &w).unwrap();
    let mut davar = Davar::new(&cfg).unwrap();
    let mut k = Vec::new();
    let mut avar = Vec::new();
    for chunk in w.chunks(333) {
        let completed = davar.push(chunk).unwrap();
        let got = davar.take();
        k.extend(got.k);
        avar.extend(got.avar);
        assert_eq!(completed as usize, k.len());
    }
    let rest = davar.finish();
    assert_eq!(rest.count(), 0);
    assert_eq!(k, whole.k);
    let first = avar.iter().zip(&whole.avar).position(|(a, b)| a != b);
    assert!(
        first.is_none(),
        "first difference at {first:?}: {:?} vs {:?}",
        first.map(|i| avar[i]),
        first.map(|i| whole.avar[i])
    );
    assert!(
        davar.push(&[1.0]).is_err(),
        "push after finish must be refused"
    );
}

#[test]
fn impossible_configurations_name_the_option() {
    let bad = |cfg: DavarConfig| Davar::new(&cfg).err().expect("must be refused").option;
    assert_eq!(bad(DavarConfig::new(f64::NAN, 100, 1)), "tau0");
    assert_eq!(bad(DavarConfig::new(1.0, 3, 1)), "window");
    assert_eq!(bad(DavarConfig::new(1.0, 100, 0)), "step");
    if let Ok(beyond) = usize::try_from(davar::stats::davar::MAX_STEP + 1) {
        assert_eq!(bad(DavarConfig::new(1.0, 100, beyond)), "step");
        // The longest step accepted runs: one window, then nothing until a step later.
        let longest = DavarConfig::new(1.0, 100, beyond - 1);
        assert_eq!(Davar::run(&longest, &[1.0; 300]).unwrap().count(), 1);
    }
    assert_eq!(
        bad(DavarConfig {
            min_coverage: -0.1,
            ..DavarConfig::new(1.0, 100, 1)
        }),
        "minCoverage"
    );
    assert_eq!(
        bad(DavarConfig {
            taus: TauGrid::Explicit(vec![60]),
            ..DavarConfig::new(1.0, 100, 1)
        }),
        "taus"
    );
}

/// Each window's Hadamard or modified Allan variance is that estimator of the window's own samples alone
/// (shared/DESIGN.md §2b), checked against `stability()`, which matches Stable32's tables.
#[test]
fn dynamic_hadamard_and_modified_variances_are_those_of_each_window() {
    use davar::stats::{stability, DavarEstimator, Estimator, StabilityOptions};
    let mut rate = davar::simulate::white(6000, 1.0, 21);
    // A rate ramp in the second half, which the Hadamard variance ignores and the modified Allan one does not.
    rate[3000..]
        .iter_mut()
        .enumerate()
        .for_each(|(j, w)| *w += 0.01 * j as f64);
    for (estimator, family) in [
        (DavarEstimator::Hvar, Estimator::Ohdev),
        (DavarEstimator::Mvar, Estimator::Mdev),
    ] {
        let cfg = DavarConfig {
            estimator,
            taus: TauGrid::Octave,
            ..DavarConfig::new(0.01, 1200, 400)
        };
        let m = Davar::new(&cfg).unwrap().m().to_vec();
        let w = Davar::run(&cfg, &rate).unwrap();
        for k in 0..w.count() {
            let start = k * 400;
            let alone = stability(
                &rate[start..start + 1200],
                &StabilityOptions {
                    taus: TauGrid::Explicit(m.clone()),
                    ci: false,
                    ..StabilityOptions::new(0.01, family)
                },
            )
            .unwrap();
            assert_eq!(alone.m, m, "{estimator:?}");
            for (j, &dev) in alone.dev.iter().enumerate() {
                let var = w.avar[k * m.len() + j];
                assert!(
                    (var.sqrt() / dev - 1.0).abs() < 1e-9,
                    "{estimator:?} window {k} m {}: {} vs {dev}",
                    m[j],
                    var.sqrt()
                );
                assert_eq!(w.terms_valid[k * m.len() + j] as u64, alone.terms[j]);
            }
        }
    }
}
