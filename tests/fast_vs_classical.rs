//! The fast recursive DAVAR against the classical reference on random series (proptest).
#![cfg(not(target_arch = "wasm32"))]

use davar::simulate::Gaussian;
use davar::stats::{
    Algorithm, AllanStream, Davar, DavarConfig, DavarEstimator, DavarWindows, GapPolicy, TauGrid,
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
    engine(c, algorithm, chunk, w).take()
}

/// The engine after the whole record, `chunk` samples at a time.
fn engine(c: &Case, algorithm: Algorithm, chunk: usize, w: &[f64]) -> Davar {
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
    davar
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    #[test]
    fn fast_equals_classical(c in case()) {
        let w = series(&c);
        let classical = run(&c, Algorithm::Classical, c.samples, &w);
        let mut engine_fast = engine(&c, Algorithm::Fast, c.chunk, &w);
        let fast = engine_fast.take();
        prop_assert_eq!(engine_fast.finish().count(), 0);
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// The whole-record sums the fast DAVAR keeps are the record's own: a stream that evaluates every term gives
    /// the same variances (to rounding) and valid terms, at any length of record, and any chunking the same bits.
    #[test]
    fn whole_record_sums_are_the_records_own(c in case()) {
        let w = series(&c);
        let davar = engine(&c, Algorithm::Fast, c.chunk, &w);
        let kept = davar.record_m();
        prop_assume!(!kept.is_empty());
        let whole = engine(&c, Algorithm::Fast, c.samples, &w).whole_record();
        let sums = davar.whole_record();
        prop_assert_eq!(sums.len(), kept.len());
        for (a, b) in sums.iter().zip(&whole) {
            prop_assert_eq!((a.m, a.sum.to_bits(), a.valid, a.samples), (b.m, b.sum.to_bits(), b.valid, b.samples));
        }
        prop_assert!(engine(&c, Algorithm::Classical, c.samples, &w).record_m().is_empty());
        let stream = || AllanStream::of(c.estimator, 0.01, &TauGrid::Explicit(kept.clone()), c.gaps, c.min_coverage, 1 << 20).unwrap();
        let mut every_term = stream();
        every_term.push(&w).unwrap();
        let every_term = every_term.result(false);
        let mut left = stream();
        left.leave(&kept);
        left.push(&w).unwrap();
        let left = left.result_with(false, &sums);
        prop_assert_eq!(&left.m, &every_term.m);
        prop_assert_eq!(&left.terms, &every_term.terms);
        for (a, b) in left.avar.iter().zip(&every_term.avar) {
            prop_assert!(a.to_bits() == b.to_bits() || (a - b).abs() <= 1e-9 * b.abs(), "{} vs {}", a, b);
        }
    }
}
