//! The fast recursive DAVAR against the classical reference on random series (proptest).
#![cfg(not(target_arch = "wasm32"))]

use davar::simulate::Gaussian;
use davar::stats::{
    Algorithm, Davar, DavarConfig, DavarEstimator, DavarWindows, GapPolicy, TauGrid,
};
use proptest::prelude::*;

#[derive(Debug, Clone)]
struct Case {
    samples: usize,
    window: usize,
    step: usize,
    taus: TauGrid,
    gaps: GapPolicy,
    min_coverage: f64,
    chunk: usize,
    /// (first sample, length) of each run of missing samples.
    holes: Vec<(usize, usize)>,
    /// Where σ jumps by 100× (as a fraction of the record), if it does.
    jump_at: Option<f64>,
    bias: f64,
    seed: u64,
    estimator: DavarEstimator,
}

fn grid() -> impl Strategy<Value = TauGrid> {
    prop_oneof![
        Just(TauGrid::Octave),
        Just(TauGrid::Decade),
        Just(TauGrid::All),
        prop::collection::vec(1u32..200, 1..6).prop_map(TauGrid::Explicit),
    ]
}

fn case() -> impl Strategy<Value = Case> {
    (
        4usize..240,
        prop_oneof![1usize..8, 1usize..300],
        grid(),
        any::<bool>(),
        prop_oneof![Just(0.0), Just(0.5), 0.0f64..1.0],
        1usize..700,
    )
        .prop_flat_map(|(window, step, taus, zero, min_coverage, chunk)| {
            let samples = window..window + 1500;
            (
                samples,
                prop::collection::vec((0usize..1800, 1usize..400), 0..4),
                prop::option::of(0.0f64..1.0),
                prop_oneof![Just(0.0), Just(1e4)],
                any::<u64>(),
                prop::sample::select(vec![
                    DavarEstimator::Avar,
                    DavarEstimator::Hvar,
                    DavarEstimator::Mvar,
                ]),
            )
                .prop_map(move |(samples, holes, jump_at, bias, seed, estimator)| {
                    Case {
                        samples,
                        window,
                        step,
                        taus: taus.clone(),
                        gaps: if zero {
                            GapPolicy::Zero
                        } else {
                            GapPolicy::Omit
                        },
                        min_coverage,
                        chunk,
                        holes,
                        jump_at,
                        bias,
                        seed,
                        estimator,
                    }
                })
        })
        // Explicit grids that miss the allowed m entirely are an option error, tested elsewhere.
        .prop_filter("grid has an allowed m", |c| {
            c.taus.resolve((c.window / 3).max(1) as u32).is_ok()
        })
}

fn series(c: &Case) -> Vec<f64> {
    let mut g = Gaussian::new(c.seed);
    let jump = c.jump_at.map(|f| (f * c.samples as f64) as usize);
    let mut w: Vec<f64> = (0..c.samples)
        .map(|j| {
            c.bias
                + if jump.is_some_and(|at| j >= at) {
                    100.0
                } else {
                    1.0
                } * g.next()
        })
        .collect();
    for &(from, len) in &c.holes {
        // Holes may start before the record (clipped) or run past its end.
        for x in w.iter_mut().skip(from.saturating_sub(100)).take(len) {
            *x = f64::NAN;
        }
    }
    w
}

fn run(c: &Case, algorithm: Algorithm, chunk: usize, w: &[f64]) -> DavarWindows {
    let cfg = DavarConfig {
        taus: c.taus.clone(),
        algorithm,
        gaps: c.gaps,
        min_coverage: c.min_coverage,
        estimator: c.estimator,
        ..DavarConfig::new(0.01, c.window, c.step)
    };
    let mut davar = Davar::new(&cfg).unwrap();
    for part in w.chunks(chunk) {
        davar.push(part).unwrap();
    }
    let out = davar.take();
    assert_eq!(davar.finish().count(), 0);
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    #[test]
    fn fast_equals_classical(c in case()) {
        let w = series(&c);
        let classical = run(&c, Algorithm::Classical, c.samples, &w);
        let fast = run(&c, Algorithm::Fast, c.chunk, &w);
        // Any chunking gives bit-identical results.
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(&run(&c, Algorithm::Fast, c.samples, &w).avar), bits(&fast.avar));
        prop_assert_eq!(&fast.k, &classical.k);
        prop_assert_eq!(&fast.t_centre, &classical.t_centre);
        prop_assert_eq!(&fast.terms_valid, &classical.terms_valid);
        // 1e-9 of each cell, or of its window's largest cell for a cell whose few terms nearly cancel (a
        // single Hadamard term near zero is known only to the rounding of the sums it is made of).
        let taus = fast.avar.len() / fast.k.len().max(1);
        for (i, (a, b)) in fast.avar.iter().zip(&classical.avar).enumerate() {
            if b.is_nan() {
                prop_assert!(a.is_nan(), "cell {}: fast {} where classical is NaN", i, a);
            } else {
                let row = &classical.avar[i / taus * taus..(i / taus + 1) * taus];
                let largest = row.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
                prop_assert!((a - b).abs() <= 1e-9 * b.abs() + 1e-13 * largest, "cell {}: fast {} vs classical {}", i, a, b);
            }
        }
    }
}
