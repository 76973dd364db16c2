//! The DAVAR surface in 3-D, as in Wang et al.'s figures: window centre time and log τ across, log10 ADEV up,
//! seen from a yaw and pitch the caller turns with the mouse.
//!
//! A long record is thinned to at most `MAX_COLUMNS` windows, and a dense τ grid to at most `MAX_ROWS` τ (a 3-D
//! view shows the shape, the heatmap the detail): at most 79 × 59 cells, drawn in a few ms.
//! plotters draws polygons in the order given, so the cells are sorted far to near for the current view.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};

use super::{placeholder, plot_error, PlotResult};

pub const MAX_COLUMNS: usize = 80;
pub const MAX_ROWS: usize = 60;
const MISSING: RGBColor = RGBColor(200, 200, 200);

pub struct Surface3d<'a> {
    pub t_centre: &'a [f64],
    pub tau: &'a [f64],
    /// Row-major `[window][tau]`.
    pub adev: &'a [f64],
    pub quantity: &'a str,
    /// Rotation about the vertical axis and tilt, in radians.
    pub yaw: f64,
    pub pitch: f64,
}

/// Every stride-th of `n` indices, stride = ⌈n / most⌉: at most `most` of them, the first included.
fn thinned(n: usize, most: usize) -> Vec<usize> {
    (0..n).step_by(n.div_ceil(most).max(1)).collect()
}

pub fn draw_surface_3d<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Surface3d,
) -> PlotResult {
    area.fill(&WHITE).map_err(plot_error)?;
    let (windows, taus) = (s.t_centre.len(), s.tau.len());
    if windows < 2 || taus < 2 || s.adev.len() != windows * taus {
        return placeholder(area, "3-D surface: needs two windows and two τ");
    }
    let (columns, rows) = (thinned(windows, MAX_COLUMNS), thinned(taus, MAX_ROWS));
    let height = |k: usize, j: usize| {
        let a = s.adev[k * taus + j];
        (a > 0.0 && a.is_finite()).then(|| a.log10())
    };
    let (lo, hi) = columns
        .iter()
        .flat_map(|&k| rows.iter().filter_map(move |&j| height(k, j)))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if lo > hi {
        return placeholder(area, "3-D surface: no finite values");
    }
    let (lo, hi) = if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    };
    // Missing cells lie on the floor, grey.
    let y = |k: usize, j: usize| height(k, j).unwrap_or(lo);
    let (t0, t1) = (s.t_centre[0], s.t_centre[windows - 1]);
    let (z0, z1) = (s.tau[0].log10(), s.tau[*rows.last().unwrap()].log10());
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("DAVAR in 3-D: log10 {} (drag to turn)", s.quantity),
            ("sans-serif", 18),
        )
        .margin(12)
        .build_cartesian_3d(t0..t1, lo..hi, z0..z1)
        .map_err(plot_error)?;
    let (yaw, pitch) = (s.yaw, s.pitch);
    chart.with_projection(|mut p| {
        p.yaw = yaw;
        p.pitch = pitch;
        p.scale = 0.85;
        p.into_matrix()
    });
    // Few labels per axis, short ones: on a turned axis the default ten overlap.
    let hours = t1 - t0 > 3.0 * 3600.0;
    chart
        .configure_axes()
        .light_grid_style(BLACK.mix(0.1))
        .max_light_lines(3)
        .x_labels(4)
        .y_labels(4)
        .z_labels(4)
        .x_formatter(&|t| {
            if hours {
                format!("{:.1} h", t / 3600.0)
            } else {
                format!("{t:.0} s")
            }
        })
        .y_formatter(&|v| format!("{v:.1}"))
        .z_formatter(&|z| format!("τ {:.0e}", 10f64.powf(*z)))
        .draw()
        .map_err(plot_error)?;

    // Depth of a point after the view's turn about the vertical axis (larger = nearer), in unit coordinates.
    let depth = |k: usize, j: usize| {
        let x = (s.t_centre[k] - t0) / (t1 - t0);
        let z = (s.tau[j].log10() - z0) / (z1 - z0);
        x * yaw.sin() - z * yaw.cos()
    };
    let mut cells: Vec<(f64, usize, usize, usize, usize)> = columns
        .windows(2)
        .flat_map(|pair| rows.windows(2).map(move |r| (pair[0], pair[1], r[0], r[1])))
        .map(|(k, next, j, up)| (depth(k, j) + depth(next, up), k, next, j, up))
        .collect();
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let polygons = cells.into_iter().map(|(_, k, next, j, up)| {
        let corner = |k: usize, j: usize| (s.t_centre[k], y(k, j), s.tau[j].log10());
        let colour = match height(k, j) {
            Some(v) => ViridisRGB.get_color_normalized(v, lo, hi),
            None => MISSING,
        };
        Polygon::new(
            vec![
                corner(k, j),
                corner(next, j),
                corner(next, up),
                corner(k, up),
            ],
            colour.filled(),
        )
    });
    chart.draw_series(polygons).map_err(plot_error)?;
    area.present().map_err(plot_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dense_grid_is_drawn_with_a_bounded_number_of_cells() {
        for (n, most) in [
            (9999, MAX_ROWS),
            (600, MAX_COLUMNS),
            (60, MAX_ROWS),
            (2, MAX_ROWS),
        ] {
            let kept = thinned(n, most);
            assert!(
                kept.len() <= most && kept.len() >= n.min(most) / 2,
                "{n} of at most {most}"
            );
            assert_eq!(kept[0], 0);
            assert!(kept.windows(2).all(|w| w[0] < w[1]) && *kept.last().unwrap() < n);
        }
        assert_eq!(
            thinned(60, MAX_ROWS).len(),
            60,
            "a grid that fits is drawn whole"
        );
    }
}
