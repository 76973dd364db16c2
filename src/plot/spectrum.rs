//! The whole record's PSD on log-log axes, with the power laws h_α·f^α of the five noise types drawn through it as
//! guides (dashed) and the slope read over each decade written beside the curve.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{framed, log_range, placeholder, plot_error, PlotResult};
use crate::stats::spectrum::{noise_of_slope, power_law_slopes};

const CURVE: RGBColor = RGBColor(31, 119, 180);
const GUIDE: RGBColor = RGBColor(150, 150, 150);

/// Draws `psd` (unit²/Hz) at `f` (Hz), DC left out; `y_label` names the axis ("S(f) ((°/h)²/Hz)").
pub fn draw_psd<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &[f64], psd: &[f64], y_label: &str) -> PlotResult {
    area.fill(&WHITE).map_err(plot_error)?;
    let points: Vec<(f64, f64)> = f
        .iter()
        .zip(psd)
        .filter(|(f, s)| **f > 0.0 && s.is_finite() && **s > 0.0)
        .map(|(&f, &s)| (f, s))
        .collect();
    let (Some((x0, x1)), Some((y0, y1))) = (
        log_range(points.iter().map(|p| p.0)),
        log_range(points.iter().map(|p| p.1)),
    ) else {
        return placeholder(area, "Power spectral density: no whole segment yet");
    };
    let mut chart = framed(area, "Power spectral density (whole record, Welch)")
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("f (Hz)")
        .y_desc(y_label)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error)?;
    // Guides of slope α = −2 … 2 through the PSD's geometric middle.
    let (fm, sm) = ((x0 * x1).sqrt(), points[points.len() / 2].1);
    for alpha in -2..=2 {
        let line: Vec<(f64, f64)> = [x0, x1]
            .iter()
            .map(|&x| (x, sm * (x / fm).powi(alpha)))
            .collect();
        chart
            .draw_series(DashedLineSeries::new(line, 4, 4, GUIDE.mix(0.6).stroke_width(1)))
            .map_err(plot_error)?;
    }
    chart
        .draw_series(LineSeries::new(points.iter().copied(), CURVE.stroke_width(2)))
        .map_err(plot_error)?;
    // The slope read over each decade, one line each in the plot's top left corner.
    let font = ("sans-serif", 11).into_font().color(&BLACK);
    let (left, top) = chart.backend_coord(&(x0, y1));
    for (i, (lo, hi, alpha)) in power_law_slopes(f, psd).into_iter().enumerate() {
        let text = format!(
            "{}–{} Hz: α {alpha:.1}, {}",
            super::tick(lo),
            super::tick(hi),
            noise_of_slope(alpha)
        );
        area.draw(&Text::new(text, (left + 8, top + 6 + 14 * i as i32), font.clone()))
            .map_err(plot_error)?;
    }
    Ok(())
}
