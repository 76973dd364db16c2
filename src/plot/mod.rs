//! Plots drawn with plotters, generic over its `DrawingBackend`: the page draws on a canvas.

mod adev;
pub mod coefficients;
mod heatmap;
mod spectrum;
pub mod surface3d;

pub use adev::{draw_adev, AdevCurve, AdevPlot, FitLine};
pub use coefficients::{draw_coefficients, CoefficientTraces};
pub use heatmap::{draw_heatmap, Heatmap};
pub use spectrum::draw_psd;
pub use surface3d::{draw_surface_3d, Surface3d};

/// Where a chart's plotting area landed on the drawing area (pixels) and the data ranges it shows, for hover
/// readouts and zooming by the caller. `log_y`: the y axis is logarithmic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotFrame {
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub log_y: bool,
}

use plotters::coord::Shift;
use plotters::prelude::*;

/// A drawing failure, as text for the caller.
pub type PlotResult = Result<(), String>;

fn plot_error<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing failed: {e:?}")
}

/// Finite, positive values' range in decades, padded so that single points still get an axis.
fn log_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    Some((lo / 1.5, hi * 1.5))
}

/// The frame every plot shares: caption on top, room for the axis labels.
fn framed<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(caption, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(64);
    builder
}

/// A blank plot that says why it is blank.
fn placeholder<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, message: &str) -> PlotResult {
    area.draw(&Text::new(message, (20, 20), ("sans-serif", 16)))
        .map_err(plot_error)
}

/// A linear axis' tick as a reader writes it: no needless decimals ("1000", "2.5", "0.125"), at most four
/// significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (4 - 1 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tick_tests {
    #[test]
    fn ticks_have_no_needless_decimals() {
        assert_eq!(super::tick(1000.0), "1000");
        assert_eq!(super::tick(2000.0000000001), "2000");
        assert_eq!(super::tick(2.5), "2.5");
        assert_eq!(super::tick(0.125), "0.125");
        assert_eq!(super::tick(-350.0), "-350");
        assert_eq!(super::tick(0.0), "0");
        assert_eq!(super::tick(12345.0), "12345");
    }
}
