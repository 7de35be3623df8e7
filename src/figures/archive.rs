//! (d), for MAP-Elites: the archive after the last generation, each cell's elite's fitness in
//! viridis over the first two descriptors, empty cells grey, with the colour scale beside it.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, both, draw_err};
use crate::ga::Archive;

/// An empty cell's grey.
const EMPTY: RGBColor = RGBColor(225, 225, 228);

fn colour(fitness: f64) -> RGBColor {
    let [r, g, b] = crate::colormap::viridis(fitness as f32);
    RGBColor(r, g, b)
}

/// The archive's grid in its first two descriptors (each 0 to 1), fitness 0 to 1 in colour.
pub fn archive(base: &Path, title: &str, archive: &Archive) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        a: &Archive,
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
                let fill = f.map_or(EMPTY, colour);
                Rectangle::new([(c * w, r * h), ((c + 1.0) * w, (r + 1.0) * h)], fill.filled())
            }))
            .map_err(draw_err)?;
        let mut bar = ChartBuilder::on(&scale)
            .caption("fitness", (FONT, 16))
            .margin_top(52)
            .margin_bottom(60)
            .margin_right(8)
            .margin_left(24)
            .right_y_label_area_size(40)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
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
            let (lo, hi) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new([(0.0, lo), (1.0, hi)], colour((lo + hi) / 2.0).filled())
        }))
        .map_err(draw_err)?;
        Ok(())
    }
    both(base, (760, 640), |root| draw(root, title, archive), |root| draw(root, title, archive))
}
