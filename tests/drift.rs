//! Numerical safety of the streaming estimators over long records with a large bias.

use davar::simulate::Gaussian;
use davar::stats::{
    allan, Algorithm, AllanOptions, AllanStream, Davar, DavarConfig, GapPolicy, TauGrid,
};

/// A gyro at rest: Earth rate plus bias (1e4 °/h), white noise whose σ drops 100× half-way.
fn biased_record(samples: usize) -> Vec<f64> {
    let mut g = Gaussian::new(11);
    (0..samples)
        .map(|j| 1e4 + if j < samples / 2 { 100.0 } else { 1.0 } * g.next())
        .collect()
}

/// What integrating θ from the start of the record would give for window `s..s+W` at m.
fn naive_window_avar(w: &[f64], tau0: f64, s: usize, window: usize, m: usize) -> f64 {
    let mut theta = vec![0.0f64; w.len() + 1];
    for j in 0..w.len() {
        theta[j + 1] = theta[j] + tau0 * w[j];
    }
    let terms = window - 2 * m + 1;
    let sum: f64 = (s..s + terms)
        .map(|i| (theta[i + 2 * m] - 2.0 * theta[i + m] + theta[i]).powi(2))
        .sum();
    sum / (2.0 * (m as f64 * tau0).powi(2) * terms as f64)
}

#[test]
fn long_biased_streams_stay_equal_to_the_classical_recomputation() {
    let w = biased_record(2_000_000);
    // Step 1: every term kept in a ring; step 50: segment sums, neither recomputed unless their error bound says so;
    // W 7000 at step 6, more steps than a window keeps segments for: running sums, recomputed at every re-centring.
    for (window, step) in [(1000, 1), (1000, 50), (7000, 6)] {
        last_window_equals_the_classical_recomputation(&w, window, step);
    }
}

fn last_window_equals_the_classical_recomputation(w: &[f64], window: usize, step: usize) {
    let (samples, tau0) = (w.len(), 0.01);
    let cfg = DavarConfig {
        taus: TauGrid::Explicit(vec![1, 16, 256]),
        ..DavarConfig::new(tau0, window, step)
    };
    let mut fast = Davar::new(&cfg).unwrap();
    for chunk in w.chunks(65_536) {
        fast.push(chunk).unwrap();
        let _ = fast.take();
    }
    // Only the last windows are compared: they come after 2e6 additions and removals per τ and after the
    // 10⁴× drop of the variance, the worst case for a running sum.
    let last_k = (samples - window) / step;
    let s = last_k * step;
    let reference = allan(
        &w[s..s + window],
        &AllanOptions {
            taus: cfg.taus.clone(),
            ..AllanOptions::new(tau0)
        },
    )
    .unwrap();
    let classical_last = Davar::run(
        &DavarConfig {
            algorithm: Algorithm::Classical,
            ..cfg.clone()
        },
        &w[s..],
    )
    .unwrap();
    assert_eq!(classical_last.avar, reference.avar);

    let mut tail = Davar::new(&cfg).unwrap();
    tail.push(w).unwrap();
    let out = tail.finish();
    let got = &out.avar[out.avar.len() - 3..];
    for (j, (&a, &b)) in got.iter().zip(&reference.avar).enumerate() {
        assert!(
            (a / b - 1.0).abs() < 1e-10,
            "step {step}, m index {j}: fast {a} vs classical {b}"
        );
    }
    // The naive way (θ from the record's start, plain sums) loses digits the fast one keeps on the same window.
    let naive = naive_window_avar(w, tau0, s, window, 1);
    assert!(
        (naive / reference.avar[0] - 1.0).abs() > 1e-9,
        "naive {naive} vs {}",
        reference.avar[0]
    );
}

#[test]
fn the_whole_record_stream_equals_allan() {
    let mut w = biased_record(50_000);
    for x in &mut w[10_000..10_500] {
        *x = f64::NAN;
    }
    for gaps in [GapPolicy::Omit, GapPolicy::Zero] {
        let opts = AllanOptions {
            taus: TauGrid::Decade,
            gaps,
            ..AllanOptions::new(0.01)
        };
        let reference = allan(&w, &opts).unwrap();
        let mut stream =
            AllanStream::new(0.01, &opts.taus, gaps, opts.min_coverage, 1 << 20).unwrap();
        for chunk in w.chunks(777) {
            stream.push(chunk).unwrap();
        }
        let got = stream.result(true);
        assert_eq!(got.m, reference.m);
        assert_eq!(got.terms, reference.terms);
        let close =
            |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan()) || (a / b - 1.0).abs() < 1e-9;
        for (a, b) in got.avar.iter().zip(&reference.avar) {
            assert!(close(*a, *b), "{a} vs {b}");
        }
        // The stream types the noise from the curve's slopes, allan() from the data: intervals may differ a
        // little, but always bracket the estimate.
        for i in 0..got.m.len() {
            assert!(
                !(got.adev_lo[i] > got.adev[i]) && !(got.adev[i] > got.adev_hi[i]),
                "m = {}",
                got.m[i]
            );
        }
    }
}

/// The whole-record stream re-centres once per reach of its largest τ (about 2.1 M samples at m = 2²⁰): a record
/// of several such periods, with a large bias and a drift, still equals the classical recomputation.
#[test]
fn the_long_stream_equals_allan_across_recentring() {
    let mut g = Gaussian::new(23);
    let w: Vec<f64> = (0..5_000_000)
        .map(|j| {
            1e4 + 1e-3 * j as f64 + if j % 1_000_000 < 500_000 { 100.0 } else { 1.0 } * g.next()
        })
        .collect();
    let opts = AllanOptions::new(0.01);
    let reference = allan(&w, &opts).unwrap();
    let mut stream = AllanStream::new(
        0.01,
        &opts.taus,
        GapPolicy::Omit,
        opts.min_coverage,
        1 << 20,
    )
    .unwrap();
    for chunk in w.chunks(1_234_567) {
        stream.push(chunk).unwrap();
    }
    let got = stream.result(false);
    // The stream's grid stops at its largest m.
    assert_eq!(got.m[..], reference.m[..got.m.len()]);
    assert_eq!(*got.m.last().unwrap(), 1 << 20);
    let worst = got
        .avar
        .iter()
        .zip(&reference.avar)
        .map(|(a, b)| (a / b - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "worst relative difference {worst:e}");
}
