//! IEEE-952 coefficients over time: the noise fit of every DAVAR window (Wang et al. 2016 show Q(t)…R(t)).

use super::edf::edf_white_rate;
use super::noise_fit::fit_noise_from;

/// Per window: the five coefficients and their one-sigma uncertainties (NaN where the window's curve
/// determines no term), rows of 5 in the order Q, N, B, K, R.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindowCoefficients {
    pub coefficients: Vec<f64>,
    pub errors: Vec<f64>,
}

/// Fits each window's AVAR (`avar`, `terms_valid`: row-major `[window][tau]`), weighting each τ by the EDF of
/// its valid terms.
pub fn fit_windows(
    tau: &[f64],
    m: &[u32],
    avar: &[f64],
    terms_valid: &[u32],
    enabled: [bool; 5],
) -> WindowCoefficients {
    let taus = tau.len();
    let mut out = WindowCoefficients::default();
    if taus == 0 {
        return out;
    }
    // Consecutive windows mostly keep the same terms: each fit tries the previous one's first.
    let mut previous: Option<Vec<usize>> = None;
    for (row, valid) in avar.chunks_exact(taus).zip(terms_valid.chunks_exact(taus)) {
        let edf: Vec<f64> = m
            .iter()
            .zip(valid)
            .map(|(&m, &v)| edf_white_rate(m, v as u64))
            .collect();
        match fit_noise_from(tau, row, Some(&edf), enabled, previous.as_deref()) {
            Ok((fit, set)) => {
                previous = Some(set);
                out.coefficients.extend(fit.coefficients);
                out.errors.extend(fit.errors);
            }
            Err(_) => {
                out.coefficients.extend([f64::NAN; 5]);
                out.errors.extend([f64::NAN; 5]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate;
    use crate::stats::{Davar, DavarConfig, TauGrid};

    #[test]
    fn fits_started_from_the_previous_window_equal_fits_from_every_subset() {
        let tau0 = 0.01;
        let terms = simulate::NoiseTerms {
            q: 0.02,
            n: 0.3,
            b: 0.05,
            k: 0.01,
            r: 0.0,
        };
        let rate = simulate::gyro(300_000, tau0, terms, 5);
        let cfg = DavarConfig {
            taus: TauGrid::Octave,
            ..DavarConfig::new(tau0, 20_000, 2_500)
        };
        let d = Davar::new(&cfg).unwrap();
        let (m, tau) = (d.m().to_vec(), d.tau());
        let w = Davar::run(&cfg, &rate).unwrap();
        let hinted = fit_windows(&tau, &m, &w.avar, &w.terms_valid, [true; 5]);
        let taus = tau.len();
        for k in 0..w.count() {
            let row = &w.avar[k * taus..(k + 1) * taus];
            let valid = &w.terms_valid[k * taus..(k + 1) * taus];
            let edf: Vec<f64> = m
                .iter()
                .zip(valid)
                .map(|(&m, &v)| edf_white_rate(m, v as u64))
                .collect();
            let full =
                crate::stats::noise_fit::fit_noise(&tau, row, Some(&edf), [true; 5]).unwrap();
            for j in 0..5 {
                let (a, b) = (hinted.coefficients[k * 5 + j], full.coefficients[j]);
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1e-6),
                    "window {k}, term {j}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn angle_random_walk_that_doubles_half_way_steps_at_the_right_time() {
        let tau0 = 0.01;
        let mut rate = simulate::white(200_000, 1.0, 8);
        rate[100_000..].iter_mut().for_each(|w| *w *= 2.0);
        let cfg = DavarConfig {
            taus: TauGrid::Octave,
            ..DavarConfig::new(tau0, 10_000, 2_000)
        };
        let d = Davar::new(&cfg).unwrap();
        let (m, tau) = (d.m().to_vec(), d.tau());
        let w = Davar::run(&cfg, &rate).unwrap();
        let c = fit_windows(&tau, &m, &w.avar, &w.terms_valid, [true; 5]);
        assert_eq!(c.coefficients.len(), w.count() * 5);
        // N = σ·√τ0: 0.1 before, 0.2 after; windows straddling the step lie in between.
        for (k, &t) in w.t_centre.iter().enumerate() {
            let n = c.coefficients[k * 5 + 1];
            if t < 1000.0 - 50.0 {
                assert!((n / 0.1 - 1.0).abs() < 0.1, "t = {t}: N = {n}");
            } else if t > 1000.0 + 50.0 {
                assert!((n / 0.2 - 1.0).abs() < 0.1, "t = {t}: N = {n}");
            } else {
                assert!(n > 0.09 && n < 0.22, "t = {t}: N = {n}");
            }
        }
    }

    #[test]
    fn windows_without_data_give_nan_rows() {
        let c = fit_windows(
            &[1.0, 2.0],
            &[1, 2],
            &[f64::NAN, f64::NAN],
            &[0, 0],
            [true; 5],
        );
        assert!(c.coefficients.iter().all(|v| v.is_nan()) && c.coefficients.len() == 5);
    }
}
