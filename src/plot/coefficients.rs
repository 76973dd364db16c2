//! IEEE-952 coefficients over time, one panel per term present, each with its ±1σ band, in datasheet units
//! (the rate taken as °/h).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{log_range, placeholder, plot_error, PlotResult};
use crate::stats::units::gyro_units;

pub struct CoefficientTraces<'a> {
    /// Window centre times (s).
    pub t_centre: &'a [f64],
    /// Rows of Q, N, B, K, R per window as `fit_noise` gives them, and their one-sigma uncertainties.
    pub coefficients: &'a [f64],
    pub errors: &'a [f64],
}

const LABELS: [&str; 5] = [
    "Q (arcsec)",
    "N (°/√h)",
    "B (°/h)",
    "K (°/h/√h)",
    "R (°/h²)",
];
const LINE: RGBColor = RGBColor(44, 110, 73);

/// Row `[Q, N, B, K, R]` in datasheet units.
fn datasheet(row: &[f64]) -> [f64; 5] {
    let u = gyro_units([row[0], row[1], row[2], row[3], row[4]]);
    [
        u.q_arcsec,
        u.n_deg_per_sqrt_h,
        u.b_deg_per_h,
        u.k_deg_per_h_per_sqrt_h,
        u.r_deg_per_h2,
    ]
}

pub fn draw_coefficients<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    traces: &CoefficientTraces,
) -> PlotResult {
    area.fill(&WHITE).map_err(plot_error)?;
    let windows = traces.t_centre.len();
    if windows == 0
        || traces.coefficients.len() != 5 * windows
        || traces.errors.len() != 5 * windows
    {
        return placeholder(area, "Noise coefficients over time: no windows yet");
    }
    let values: Vec<[f64; 5]> = traces.coefficients.chunks_exact(5).map(datasheet).collect();
    let errors: Vec<[f64; 5]> = traces.errors.chunks_exact(5).map(datasheet).collect();
    let present: Vec<usize> = (0..5)
        .filter(|&j| values.iter().any(|v| v[j].is_finite() && v[j] > 0.0))
        .collect();
    if present.is_empty() {
        return placeholder(area, "Noise coefficients over time: no term found yet");
    }
    let (title, panels) = area.split_vertically(24);
    title
        .draw(&Text::new(
            "IEEE-952 coefficients per window (±1σ, rate taken as °/h)",
            (10, 4),
            ("sans-serif", 15),
        ))
        .map_err(plot_error)?;
    let (t0, t1) = (
        traces.t_centre[0],
        traces.t_centre[windows - 1].max(traces.t_centre[0] + 1e-9),
    );
    for (panel, &j) in panels.split_evenly((present.len(), 1)).iter().zip(&present) {
        let bounds = values
            .iter()
            .zip(&errors)
            .flat_map(|(v, e)| [v[j], v[j] - e[j], v[j] + e[j]]);
        let Some((y0, y1)) = log_range(bounds.chain(values.iter().map(|v| v[j]))) else {
            continue;
        };
        let mut chart = ChartBuilder::on(panel)
            .margin_right(10)
            .x_label_area_size(if j == *present.last().unwrap() { 30 } else { 0 })
            .y_label_area_size(64)
            .build_cartesian_2d(t0..t1, (y0..y1).log_scale())
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .y_desc(LABELS[j])
            .y_labels(3)
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .x_desc("window centre (s)")
            .draw()
            .map_err(plot_error)?;
        let points = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            (0..windows)
                .filter_map(|k| {
                    Some((traces.t_centre[k], f(k))).filter(|p| p.1.is_finite() && p.1 > 0.0)
                })
                .collect()
        };
        for band in [
            points(&|k| values[k][j] - errors[k][j]),
            points(&|k| values[k][j] + errors[k][j]),
        ] {
            chart
                .draw_series(LineSeries::new(band, LINE.mix(0.35)))
                .map_err(plot_error)?;
        }
        chart
            .draw_series(LineSeries::new(
                points(&|k| values[k][j]),
                LINE.stroke_width(2),
            ))
            .map_err(plot_error)?;
    }
    area.present().map_err(plot_error)
}
