//! Plots drawn with plotters, generic over its `DrawingBackend`: the page draws on a canvas.

mod adev;
mod heatmap;
mod slices;

pub use adev::{draw_adev, AdevCurve};
pub use heatmap::{draw_heatmap, Heatmap};
pub use slices::draw_slices;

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
