//! Validation on measured recordings (../shared/realdata); skipped where ../shared is absent.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::shared::{csv_columns, read_text, shared_file};
use davar::stats::noise_fit::{fit_noise, FitSettings};
use davar::stats::readings::annex_c_readings;
use davar::stats::{allan, AllanOptions, TauGrid};

#[test]
fn adis16405_whole_record_fit() {
    for run in [1, 4] {
        let Some(path) = shared_file(&format!(
            "realdata/adis16405_calgary/adis_16405_imu{run}.csv.gz"
        )) else {
            return;
        };
        let (header, columns) = csv_columns(&read_text(&path));
        for axis in 0..3 {
            let rate: Vec<f64> = columns[axis].iter().map(|v| v * 3600.0).collect();
            let a = allan(
                &rate,
                &AllanOptions {
                    taus: TauGrid::Octave,
                    ..AllanOptions::new(0.01)
                },
            )
            .unwrap();
            let fit = fit_noise(&a.tau, &a.avar, Some(&a.edf), FitSettings::default()).unwrap();
            let readings = annex_c_readings(&a.tau, &a.adev, Some(&a.edf));
            let inside: Vec<f64> = (0..a.tau.len())
                .filter(|&i| a.tau[i] >= fit.tau_lo && a.tau[i] <= fit.tau_hi)
                .map(|i| (fit.fitted[i] / a.avar[i]).sqrt())
                .collect();
            let worst = inside.iter().map(|r| (r - 1.0).abs()).fold(0.0, f64::max);
            let decades = (fit.tau_hi / fit.tau_lo).log10();
            eprintln!(
                "ADIS16405 run {run} {}: span {:.2}–{:.0} s ({decades:.1} decades), worst fitted/measured − 1 = {worst:.3}, \
                 χ²/dof {:.1}; N fit {:.1} vs −½ reading {:.1} °/h·√s; B fit {:.1} vs reading {:.1} °/h",
                header[axis],
                fit.tau_lo,
                fit.tau_hi,
                fit.reduced_chi2,
                fit.coefficients[1],
                readings[1].value,
                fit.coefficients[2],
                readings[2].value
            );
            assert!(decades >= 3.0, "span {} .. {}", fit.tau_lo, fit.tau_hi);
            assert!(worst <= 0.15, "fit misses the data by {worst}");
            assert!((fit.coefficients[1] / readings[1].value - 1.0).abs() <= 0.10);
        }
    }
}
