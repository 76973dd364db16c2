//! The overall Allan deviation on log-log axes, with its confidence interval as error bars.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{framed, log_range, placeholder, plot_error, PlotResult};
use crate::stats::noise_fit::basis;

pub struct AdevCurve<'a> {
    pub tau: &'a [f64],
    pub adev: &'a [f64],
    pub adev_lo: &'a [f64],
    pub adev_hi: &'a [f64],
    /// Axis label of σ(τ), e.g. "σ(τ) (°/h)".
    pub y_label: &'a str,
    /// The IEEE-952 fit (Q, N, B, K, R as `fit_noise` gives them), drawn as the model and each term's asymptote.
    pub fit: Option<[f64; 5]>,
}

const CURVE: RGBColor = RGBColor(31, 119, 180);
const FIT: RGBColor = RGBColor(214, 96, 39);
const TERM_NAMES: [&str; 5] = ["Q", "N", "B", "K", "R"];
const TERM_COLOURS: [RGBColor; 5] = [
    RGBColor(148, 103, 189),
    RGBColor(44, 160, 44),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

pub fn draw_adev<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curve: &AdevCurve,
) -> PlotResult {
    area.fill(&WHITE).map_err(plot_error)?;
    let points: Vec<(f64, f64)> = curve
        .tau
        .iter()
        .zip(curve.adev)
        .filter(|(t, a)| t.is_finite() && a.is_finite() && **a > 0.0)
        .map(|(&t, &a)| (t, a))
        .collect();
    let bounds = curve
        .adev
        .iter()
        .chain(curve.adev_lo)
        .chain(curve.adev_hi)
        .copied();
    let (Some((x0, x1)), Some((y0, y1))) =
        (log_range(points.iter().map(|p| p.0)), log_range(bounds))
    else {
        return placeholder(area, "Allan deviation: no data yet");
    };
    let mut chart = framed(area, "Allan deviation (whole record)")
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("τ (s)")
        .y_desc(curve.y_label)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error)?;
    let bars = (0..curve.tau.len()).filter(|&i| {
        curve.adev_lo[i].is_finite() && curve.adev_hi[i].is_finite() && curve.adev_lo[i] > 0.0
    });
    chart
        .draw_series(bars.map(|i| {
            PathElement::new(
                vec![
                    (curve.tau[i], curve.adev_lo[i]),
                    (curve.tau[i], curve.adev_hi[i]),
                ],
                CURVE.mix(0.6),
            )
        }))
        .map_err(plot_error)?;
    chart
        .draw_series(LineSeries::new(
            points.iter().copied(),
            CURVE.stroke_width(2),
        ))
        .map_err(plot_error)?;
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 3, CURVE.filled())))
        .map_err(plot_error)?;
    if let Some(c) = curve.fit {
        // The model and each present term on a fine log grid across the plot.
        let grid: Vec<f64> = (0..=80)
            .map(|i| (x0.ln() + (x1.ln() - x0.ln()) * i as f64 / 80.0).exp())
            .collect();
        let line = |sigma: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
            grid.iter()
                .map(|&t| (t, sigma(t)))
                .filter(|p| p.1.is_finite() && p.1 >= y0 && p.1 <= y1)
                .collect()
        };
        for j in (0..5).filter(|&j| c[j] > 0.0) {
            let colour = TERM_COLOURS[j];
            chart
                .draw_series(LineSeries::new(
                    line(&|t| (c[j] * c[j] * basis(j, t)).sqrt()),
                    colour.mix(0.8),
                ))
                .map_err(plot_error)?
                .label(format!("{} term", TERM_NAMES[j]))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour));
        }
        let model = |t: f64| {
            (0..5)
                .map(|j| c[j] * c[j] * basis(j, t))
                .sum::<f64>()
                .sqrt()
        };
        chart
            .draw_series(LineSeries::new(line(&model), FIT.stroke_width(2)))
            .map_err(plot_error)?
            .label("IEEE-952 fit")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], FIT.stroke_width(2)));
        chart
            .configure_series_labels()
            .border_style(BLACK.mix(0.3))
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(plot_error)?;
    }
    area.present().map_err(plot_error)
}
