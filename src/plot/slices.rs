//! ADEV against time, one line per τ: where the gyro's noise changed, read at each averaging time.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};

use super::heatmap::Heatmap;
use super::{framed, log_range, placeholder, plot_error, PlotResult};

pub fn draw_slices<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, map: &Heatmap) -> PlotResult {
    area.fill(&WHITE).map_err(plot_error)?;
    let (windows, taus) = (map.t_centre.len(), map.tau.len());
    let range = log_range(map.adev.iter().copied());
    let (Some((y0, y1)), true) = (
        range,
        windows > 0 && taus > 0 && map.adev.len() == windows * taus,
    ) else {
        return placeholder(area, "ADEV over time: no windows yet");
    };
    let (t0, t1) = (
        map.t_centre[0],
        map.t_centre[windows - 1].max(map.t_centre[0] + 1e-9),
    );
    let mut chart = framed(area, "ADEV over time at each τ (dark: shortest τ)")
        .build_cartesian_2d(t0..t1, (y0..y1).log_scale())
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("window centre (s)")
        .y_desc("σ(τ)")
        .y_labels(6)
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error)?;
    let stride = windows.div_ceil(2000);
    for j in 0..taus {
        let colour = ViridisRGB.get_color_normalized(j as f64, 0.0, (taus.max(2) - 1) as f64);
        // NaN cells (too little data) break the line rather than join across the gap.
        let mut run: Vec<(f64, f64)> = Vec::new();
        let mut runs = Vec::new();
        for w in (0..windows).step_by(stride) {
            let a = map.adev[w * taus + j];
            if a.is_finite() && a > 0.0 {
                run.push((map.t_centre[w], a));
            } else if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
        }
        runs.push(run);
        for r in runs.into_iter().filter(|r| !r.is_empty()) {
            chart
                .draw_series(LineSeries::new(r, colour.stroke_width(1)))
                .map_err(plot_error)?;
        }
    }
    area.present().map_err(plot_error)
}
