//! Validation on measured recordings (../shared/realdata); skipped where ../shared is absent.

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
            let ratios: Vec<f64> = fit
                .fitted
                .iter()
                .zip(&a.avar)
                .map(|(f, m)| (f / m).sqrt())
                .collect();
            let lr = annex_c_readings(&a.tau, &a.adev, Some(&a.edf));
            eprintln!(
                "  span {} .. {} chi2 {} worst {} err {:?}",
                fit.tau_lo, fit.tau_hi, fit.reduced_chi2, fit.worst_deviation, fit.errors
            );
            eprintln!(
                "run {run} {}: coef {:?}\n  ratios {:?}\n  readings {:#?}",
                header[axis],
                fit.coefficients,
                ratios
                    .iter()
                    .map(|r| (r * 100.0).round() / 100.0)
                    .collect::<Vec<_>>(),
                lr
            );
            eprintln!(
                "  adev {:?}",
                a.adev.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>()
            );
        }
    }
}
