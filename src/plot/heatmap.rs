//! The DAVAR surface as a heatmap: window centre time across, τ up (log), colour = log10 ADEV.
//!
//! The cells are rasterised here, one colour per pixel of the plotting area, and handed to a painter as RGBA
//! (on a canvas, one `putImageData` at the device's resolution): a long record has more windows than the canvas has pixel columns, and
//! drawing thousands of rectangles one by one would block the page.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};

use super::{framed, placeholder, plot_error, PlotFrame, PlotResult};

pub struct Heatmap<'a> {
    /// Window centre times (s), one per row of `adev` (or, with `across`, another evenly spaced quantity).
    pub t_centre: &'a [f64],
    /// What runs across: None for the windows' centre time; else its axis label (e.g. temperature bins).
    pub across: Option<&'a str>,
    pub tau: &'a [f64],
    /// Row-major `[window][tau]`.
    pub adev: &'a [f64],
    /// Episodes to mark, as (start, end) in seconds.
    pub events: &'a [(f64, f64)],
    /// What the colour shows, e.g. "ADEV" or "ADEV, lower 68.3 % bound".
    pub quantity: &'a str,
    /// The values the colours span, (lo, hi) with 0 < lo ≤ hi: those of windows not drawn too. None: the
    /// range of the cells drawn.
    pub scale: Option<(f64, f64)>,
}

/// Paints the cells over the rectangle at `(x, y)` of size `(width, height)` of the drawing area; the raster
/// gives the RGBA image at any resolution the painter asks (a high-DPI canvas wants device pixels).
pub type Painter<'p> =
    dyn FnMut((i32, i32), (u32, u32), &dyn Fn((u32, u32)) -> Vec<u8>) -> PlotResult + 'p;
const MISSING: RGBColor = RGBColor(220, 220, 220);
/// Right margin (pixels) holding the colour bar and its labels.
const COLOUR_BAR_ROOM: u32 = 58;
const EVENT: RGBColor = RGBColor(230, 40, 40);

pub fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Heatmap,
    paint: &mut Painter,
) -> Result<Option<PlotFrame>, String> {
    area.fill(&WHITE).map_err(plot_error)?;
    let (windows, taus) = (map.t_centre.len(), map.tau.len());
    if windows == 0 || taus == 0 || map.adev.len() != windows * taus {
        return placeholder(area, "DAVAR surface: no windows yet").map(|()| None);
    }
    // Logarithms only for the cells drawn.
    let log = |a: f64| if a > 0.0 { a.log10() } else { f64::NAN };
    let (lo, hi) = map.scale.unwrap_or_else(|| {
        map.adev
            .iter()
            .filter(|a| **a > 0.0 && a.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &a| {
                (l.min(a), h.max(a))
            })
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
    let caption = format!("DAVAR: log10 {}", map.quantity);
    let mut builder = framed(area, &caption);
    builder.margin_right(COLOUR_BAR_ROOM);
    let mut chart = builder
        .build_cartesian_2d(t0..t1, (tau_edges[0]..tau_edges[taus]).log_scale())
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(map.across.unwrap_or("window centre (s)"))
        .x_label_formatter(&|v| super::tick(*v))
        .y_desc("τ (s)")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error)?;

    let (x, y) = chart.plotting_area().get_base_pixel();
    let (width, height) = chart.plotting_area().dim_in_pixel();
    let cell_colour = |k: usize, j: usize| {
        let value = log(map.adev[k * taus + j]);
        if value.is_finite() {
            ViridisRGB.get_color_normalized(value, lo, hi)
        } else {
            MISSING
        }
    };
    paint((x, y), (width, height), &|pixels| {
        raster(map, (t0, t1), &tau_edges, pixels, cell_colour)
    })?;
    // Episodes as outlined bands over every τ (a single instant gets a thin band).
    let (tau_lo, tau_hi) = (tau_edges[0], tau_edges[taus]);
    let bands = map.events.iter().map(|&(s, e)| {
        let pad = if e > s {
            0.0
        } else {
            half_step.max(1e-9) / 2.0
        };
        Rectangle::new(
            [(s - pad, tau_lo), (e + pad, tau_hi)],
            EVENT.stroke_width(2),
        )
    });
    chart.draw_series(bands).map_err(plot_error)?;
    colour_bar(area, (x + width as i32 + 10, y), height, (lo, hi))?;
    area.present().map_err(plot_error)?;
    Ok(Some(PlotFrame {
        x,
        y,
        width,
        height,
        x_range: (t0, t1),
        y_range: (tau_lo, tau_hi),
        log_y: true,
    }))
}

/// The colour scale beside the plot: log10 of the quantity from `lo` (bottom) to `hi` (top), and "no data" grey.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    height: u32,
    (lo, hi): (f64, f64),
) -> PlotResult {
    const STEPS: i32 = 48;
    let (width, h) = (12, height as i32);
    for i in 0..STEPS {
        let (top, bottom) = (y + h * i / STEPS, y + h * (i + 1) / STEPS);
        let value = hi - (hi - lo) * (i as f64 + 0.5) / STEPS as f64;
        let colour = ViridisRGB.get_color_normalized(value, lo, hi);
        area.draw(&Rectangle::new(
            [(x, top), (x + width, bottom)],
            colour.filled(),
        ))
        .map_err(plot_error)?;
    }
    let font = ("sans-serif", 11).into_font();
    let label = |text: String, at: (i32, i32)| area.draw(&Text::new(text, at, font.clone()));
    label(format!("{hi:.2}"), (x + width + 3, y)).map_err(plot_error)?;
    label(format!("{lo:.2}"), (x + width + 3, y + h - 11)).map_err(plot_error)?;
    // Ticks at round values between the ends, labelled where they clear the end labels.
    let row = |v: f64| y + ((hi - v) / (hi - lo) * h as f64).round() as i32;
    for v in bar_ticks(lo, hi) {
        let at = row(v);
        area.draw(&PathElement::new(vec![(x + width, at), (x + width + 3, at)], BLACK))
            .map_err(plot_error)?;
        if at - y > 14 && y + h - at > 16 {
            label(super::tick(v), (x + width + 5, at - 5)).map_err(plot_error)?;
        }
    }
    let missing = y + h + 6;
    area.draw(&Rectangle::new(
        [(x, missing), (x + width, missing + 10)],
        MISSING.filled(),
    ))
    .map_err(plot_error)?;
    label("none".into(), (x + width + 3, missing)).map_err(plot_error)
}

/// Round values strictly between `lo` and `hi` (log10 units), three to six of them where the span allows.
fn bar_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return Vec::new();
    }
    let step = [0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0);
    let first = (lo / step).floor() as i64 + 1;
    (first..)
        .map(|i| i as f64 * step)
        .take_while(|v| *v < hi)
        .filter(|v| *v > lo)
        .collect()
}

/// RGBA pixels of the plotting area, `(width, height)`, over time `t0..t1` across and τ between `tau_edges` (log)
/// upward: each pixel takes the colour of the cell under its centre (`colour(window, tau)`).
fn raster(
    map: &Heatmap,
    (t0, t1): (f64, f64),
    tau_edges: &[f64],
    (width, height): (u32, u32),
    colour: impl Fn(usize, usize) -> RGBColor,
) -> Vec<u8> {
    let (windows, taus) = (map.t_centre.len(), map.tau.len());
    // Window centres are evenly spaced: the window under pixel column x is the nearest centre.
    let spacing = if windows > 1 {
        (map.t_centre[windows - 1] - map.t_centre[0]) / (windows - 1) as f64
    } else {
        1.0
    };
    let column_window: Vec<usize> = (0..width)
        .map(|x| {
            let t = t0 + (x as f64 + 0.5) / width as f64 * (t1 - t0);
            (((t - map.t_centre[0]) / spacing).round().max(0.0) as usize).min(windows - 1)
        })
        .collect();
    let (log_lo, log_hi) = (tau_edges[0].ln(), tau_edges[taus].ln());
    let row_tau: Vec<usize> = (0..height)
        .map(|y| {
            let tau = (log_hi - (y as f64 + 0.5) / height as f64 * (log_hi - log_lo)).exp();
            tau_edges[1..taus].partition_point(|&e| e <= tau)
        })
        .collect();
    // Each cell's colour once per pixel column (rows of the same τ reuse it).
    let mut column_colours: Vec<RGBColor> = Vec::with_capacity(width as usize * taus);
    for (x, &k) in column_window.iter().enumerate() {
        if x > 0 && column_window[x - 1] == k {
            let previous = column_colours.len() - taus;
            column_colours.extend_from_within(previous..);
        } else {
            column_colours.extend((0..taus).map(|j| colour(k, j)));
        }
    }
    let mut image = vec![255u8; 4 * width as usize * height as usize];
    for (y, &j) in row_tau.iter().enumerate() {
        let row = &mut image[4 * y * width as usize..4 * (y + 1) * width as usize];
        for (x, pixel) in row.chunks_exact_mut(4).enumerate() {
            let c = column_colours[x * taus + j];
            pixel[..3].copy_from_slice(&[c.0, c.1, c.2]);
        }
    }
    image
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_bar_has_round_ticks_between_its_ends() {
        assert_eq!(bar_ticks(-2.17, -0.46), [-2.0, -1.5, -1.0, -0.5]);
        assert_eq!(bar_ticks(0.0, 0.3), [0.05, 0.1, 0.15000000000000002, 0.2, 0.25]);
        assert!(bar_ticks(1.0, 1.0).is_empty());
    }

    #[test]
    fn each_pixel_takes_the_cell_under_its_centre() {
        // Three windows 10 s apart, two τ a decade apart; cells span ±5 s and the geometric midpoints in τ.
        let (t_centre, tau) = ([10.0, 20.0, 30.0], [0.1, 1.0]);
        let adev = [1.0; 6];
        let map = Heatmap {
            t_centre: &t_centre,
            across: None,
            tau: &tau,
            adev: &adev,
            events: &[],
            quantity: "ADEV",
            scale: None,
        };
        let edges = edges_log(&tau);
        let colour = |k: usize, j: usize| RGBColor(k as u8, j as u8, 7);
        let (w, h) = (30u32, 20u32);
        let image = raster(&map, (5.0, 35.0), &edges, (w, h), colour);
        let at = |x: u32, y: u32| {
            let i = 4 * (y * w + x) as usize;
            (image[i], image[i + 1], image[i + 2], image[i + 3])
        };
        // Columns 0–9 over window 0, 10–19 over window 1, 20–29 over window 2; the upper half is the larger τ.
        assert_eq!(at(0, 0), (0, 1, 7, 255));
        assert_eq!(at(9, 19), (0, 0, 7, 255));
        assert_eq!(at(10, 9), (1, 1, 7, 255));
        assert_eq!(at(19, 10), (1, 0, 7, 255));
        assert_eq!(at(29, 0), (2, 1, 7, 255));
    }
}
