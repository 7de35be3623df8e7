//! (d), for MAP-Elites: the archive after the last generation, each cell's elite's fitness in
//! viridis over the first two descriptors, empty cells grey, with the colour scale beside it.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, both, draw_err};
use crate::ga::Archive;

/// An empty cell's grey.
const EMPTY: RGBColor = RGBColor(225, 225, 228);

/// Fitness `f`'s colour on a scale from `lo` to `hi`.
fn colour(f: f64, [lo, hi]: [f64; 2]) -> RGBColor {
    let t = if hi > lo { ((f - lo) / (hi - lo)).clamp(0.0, 1.0) } else { 1.0 };
    let [r, g, b] = crate::colormap::viridis(t as f32);
    RGBColor(r, g, b)
}

/// The archive's grid in its first two descriptors (each 0 to 1), fitness from `scale[0]` to
/// `scale[1]` (`Sim::fitness_range`) in colour.
pub fn archive(base: &Path, title: &str, archive: &Archive, scale: [f32; 2]) -> anyhow::Result<[PathBuf; 2]> {
    let scale = scale.map(f64::from);
    both(base, (760, 640), |root| draw(root, title, archive, scale), |root| draw(root, title, archive, scale))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    a: &Archive,
    fitness_scale: [f64; 2],
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (width, _) = root.dim_in_pixel();
    let (grid, scale) = root.split_horizontally(width.saturating_sub(100));
    let names: Vec<&str> = a.descriptors().iter().map(|d| d.name()).collect();
    let (cols, rows, fitness) = a.plane();
    let mut chart = ChartBuilder::on(&grid)
        .caption(title, (FONT, 20))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(names[0])
        .y_desc(names.get(1).copied().unwrap_or(""))
        .label_style((FONT, 16))
        .draw()
        .map_err(draw_err)?;
    let (w, h) = (1.0 / cols as f64, 1.0 / rows as f64);
    chart
        .draw_series(fitness.iter().enumerate().map(|(i, f)| {
            let (c, r) = ((i % cols) as f64, (i / cols) as f64);
            let fill = f.map_or(EMPTY, |f| colour(f, fitness_scale));
            Rectangle::new([(c * w, r * h), ((c + 1.0) * w, (r + 1.0) * h)], fill.filled())
        }))
        .map_err(draw_err)?;
    let [lo, hi] = fitness_scale;
    let mut bar = ChartBuilder::on(&scale)
        .caption("fitness", (FONT, 16))
        .margin_top(52)
        .margin_bottom(60)
        .margin_right(8)
        .margin_left(24)
        .right_y_label_area_size(48)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(draw_err)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .set_tick_mark_size(LabelAreaPosition::Right, 6)
        .label_style((FONT, 14))
        .draw()
        .map_err(draw_err)?;
    let steps = 64;
    bar.draw_series((0..steps).map(|k| {
        let at = |k: usize| lo + (hi - lo) * k as f64 / steps as f64;
        let (from, to) = (at(k), at(k + 1));
        Rectangle::new([(0.0, from), (1.0, to)], colour((from + to) / 2.0, fitness_scale).filled())
    }))
    .map_err(draw_err)?;
    Ok(())
}
