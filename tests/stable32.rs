//! Stable32's printed OADEV tables for real clock records (../shared/peer/allantools); skipped where absent.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::shared::{read_text, shared_file};
use davar::stats::{allan, AllanOptions, CiModel, InputKind, TauGrid};

/// One data file's numbers (comment lines start with `#`).
fn numbers(relative: &str) -> Option<Vec<f64>> {
    let text = read_text(&shared_file(relative)?);
    Some(
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
            .collect(),
    )
}

/// Rows `(AF, terms, alpha, min, sigma, max)` of a Stable32 table.
fn table(relative: &str) -> Option<Vec<(u32, u64, i32, f64, f64, f64)>> {
    let text = read_text(&shared_file(relative)?);
    Some(
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (
                    f[0].parse().unwrap(),
                    f[2].parse().unwrap(),
                    f[3].parse().unwrap(),
                    f[4].parse().unwrap(),
                    f[5].parse().unwrap(),
                    f[6].parse().unwrap(),
                )
            })
            .collect(),
    )
}

/// (data, input kind, scale to fractional frequency, offset, bounded OADEV table); τ0 = 1 s for all.
const SETS: [(&str, InputKind, f64, f64, &str); 5] = [
    (
        "phasedat/PHASE.DAT",
        InputKind::Angle,
        1.0,
        0.0,
        "phasedat/phase_dat_oadev_octave.txt",
    ),
    (
        "pink_frequency/pink_frequency.txt",
        InputKind::Rate,
        1.0,
        0.0,
        "pink_frequency/s32_oadev_octave.txt",
    ),
    (
        "gps/gps_1pps_phase_data.txt.gz",
        InputKind::Angle,
        1.0,
        0.0,
        "gps/stable32_OADEV_octave.txt",
    ),
    (
        "Keysight53230A_ti_noise_floor/tic_phase.txt",
        InputKind::Angle,
        1.0,
        0.0,
        "Keysight53230A_ti_noise_floor/tic_oadev.txt",
    ),
    (
        "Cs5071A/5071A_phase.txt.gz",
        InputKind::Angle,
        1.0,
        0.0,
        "Cs5071A/oadev_decade.txt",
    ),
];

#[test]
fn stable32_bounds_and_noise_types_of_the_oadev_tables() {
    let (mut rows, mut bounds_ok, mut alpha_ok, mut sigma_ok) = (0, 0, 0, 0);
    for (data, input, scale, offset, reference) in SETS {
        let (Some(x), Some(t)) = (
            numbers(&format!("peer/allantools/{data}")),
            table(&format!("peer/allantools/{reference}")),
        ) else {
            return;
        };
        let x: Vec<f64> = x.iter().map(|v| (v - offset) * scale).collect();
        let m: Vec<u32> = t.iter().map(|r| r.0).collect();
        let a = allan(
            &x,
            &AllanOptions {
                taus: TauGrid::Explicit(m.clone()),
                input,
                ci_model: CiModel::Stable32,
                ..AllanOptions::new(1.0)
            },
        )
        .unwrap();
        for (i, &(af, terms, alpha, lo, sigma, hi)) in t.iter().enumerate() {
            rows += 1;
            let close = |a: f64, b: f64, tol: f64| (a / b - 1.0).abs() <= tol;
            let b = close(a.adev_lo[i], lo, 5e-3) && close(a.adev_hi[i], hi, 5e-3);
            bounds_ok += b as usize;
            alpha_ok += (a.alpha[i] == alpha) as usize;
            sigma_ok += close(a.adev[i], sigma, 1e-4) as usize;
            if !b || a.alpha[i] != alpha {
                eprintln!(
                    "{reference} AF {af} ({terms} terms): α {} vs {alpha}, bounds {:.5e}..{:.5e} vs {lo:.5e}..{hi:.5e}",
                    a.alpha[i], a.adev_lo[i], a.adev_hi[i]
                );
            }
        }
    }
    eprintln!("{rows} rows: σ {sigma_ok}, α {alpha_ok}, bounds within 5e-3 {bounds_ok}");
    assert_eq!(sigma_ok, rows, "σ to Stable32's printed digits");
    // The target: bounds within 5e-3 at 95 % of the rows where Stable32 printed them (65 of 66 agree; the one
    // left, phasedat AF 128, has 7 block means, where the B1 ratio falls on the other side of Stable32's).
    let wanted = (0.95 * rows as f64).ceil() as usize;
    assert!(
        bounds_ok >= wanted && alpha_ok >= wanted,
        "bounds agree at {bounds_ok}, α at {alpha_ok} of {rows} rows"
    );
}
