//! The DAVAR surface as a heatmap: window centre time across, τ up (log), colour = log10 ADEV.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};

use super::{framed, placeholder, plot_error, PlotResult};

pub struct Heatmap<'a> {
    /// Window centre times (s), one per row of `adev`.
    pub t_centre: &'a [f64],
    pub tau: &'a [f64],
    /// Row-major `[window][tau]`.
    pub adev: &'a [f64],
    /// Episodes to mark, as (start, end) in seconds.
    pub events: &'a [(f64, f64)],
    /// What the colour shows, e.g. "ADEV" or "ADEV, lower 68.3 % bound".
    pub quantity: &'a str,
}

/// More columns than this are thinned: a canvas has fewer pixels than a long record has windows.
const MAX_COLUMNS: usize = 1200;
const MISSING: RGBColor = RGBColor(220, 220, 220);
const EVENT: RGBColor = RGBColor(230, 40, 40);

pub fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Heatmap,
) -> PlotResult {
    area.fill(&WHITE).map_err(plot_error)?;
    let (windows, taus) = (map.t_centre.len(), map.tau.len());
    if windows == 0 || taus == 0 || map.adev.len() != windows * taus {
        return placeholder(area, "DAVAR surface: no windows yet");
    }
    // The colour scale spans every window (drawn or thinned out); logarithms only for the cells drawn.
    let log = |a: f64| if a > 0.0 { a.log10() } else { f64::NAN };
    let (lo, hi) = map
        .adev
        .iter()
        .filter(|a| **a > 0.0 && a.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &a| {
            (l.min(a), h.max(a))
        });
    let (lo, hi) = (log(lo), log(hi));
    let (lo, hi) = if lo.is_nan() {
        (f64::INFINITY, f64::NEG_INFINITY)
    } else {
        (lo, hi)
    };
    let (lo, hi) = if lo > hi {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    };

    // Each cell spans half-way to its neighbours (geometric for τ).
    let half_step = if windows > 1 {
        (map.t_centre[windows - 1] - map.t_centre[0]) / (windows - 1) as f64 / 2.0
    } else {
        0.5
    };
    let tau_edges = edges_log(map.tau);
    let (t0, t1) = (
        map.t_centre[0] - half_step,
        map.t_centre[windows - 1] + half_step,
    );
    let mut chart = framed(
        area,
        &format!(
            "DAVAR: log10 {} from {lo:.2} (dark) to {hi:.2} (yellow)",
            map.quantity
        ),
    )
    .build_cartesian_2d(t0..t1, (tau_edges[0]..tau_edges[taus]).log_scale())
    .map_err(plot_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("window centre (s)")
        .y_desc("τ (s)")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error)?;

    let stride = windows.div_ceil(MAX_COLUMNS);
    let columns = (0..windows).step_by(stride);
    let cells = columns
        .flat_map(|w| (0..taus).map(move |j| (w, j)))
        .map(|(w, j)| {
            let value = log(map.adev[w * taus + j]);
            let colour = if value.is_finite() {
                ViridisRGB.get_color_normalized(value, lo, hi)
            } else {
                MISSING
            };
            let last = (w + stride).min(windows) - 1;
            let x0 = map.t_centre[w] - half_step;
            let x1 = map.t_centre[last] + half_step;
            Rectangle::new(
                [(x0, tau_edges[j]), (x1, tau_edges[j + 1])],
                colour.filled(),
            )
        });
    chart.draw_series(cells).map_err(plot_error)?;
    // Episodes as outlined bands over every τ (a single instant gets a thin band).
    let (lo, hi) = (tau_edges[0], tau_edges[taus]);
    let bands = map.events.iter().map(|&(s, e)| {
        let pad = if e > s {
            0.0
        } else {
            half_step.max(1e-9) / 2.0
        };
        Rectangle::new([(s - pad, lo), (e + pad, hi)], EVENT.stroke_width(2))
    });
    chart.draw_series(bands).map_err(plot_error)?;
    area.present().map_err(plot_error)
}

/// Cell boundaries around log-spaced centres: geometric midpoints, extended by half a step at both ends.
fn edges_log(tau: &[f64]) -> Vec<f64> {
    let n = tau.len();
    let ratio = |a: f64, b: f64| (a * b).sqrt();
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(if n > 1 {
        tau[0] * tau[0] / ratio(tau[0], tau[1])
    } else {
        tau[0] / 1.5
    });
    edges.extend(tau.windows(2).map(|p| ratio(p[0], p[1])));
    edges.push(if n > 1 {
        tau[n - 1] * tau[n - 1] / ratio(tau[n - 2], tau[n - 1])
    } else {
        tau[0] * 1.5
    });
    edges
}
