//! (d): NSGA-II's last generation in its first two objectives.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{BEST, FONT, both, draw_err, legend};
use crate::ga::Pareto;

/// (d), for NSGA-II: a generation in its first two objectives, the first front red, the axes
/// from a little below the front to the top of each objective's range (the individuals below are
/// left out).
pub fn pareto(base: &Path, title: &str, p: &Pareto) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        p: &Pareto,
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(draw_err)?;
        let name = |i: usize| p.names.get(i).cloned().unwrap_or_default();
        let front = &p.points[..p.front.min(p.points.len())];
        // Each axis from a little below the front to the top of its objective's range.
        let range = |k: usize| p.ranges.get(k).map_or([0.0, 1.0], |r| r.map(f64::from));
        let high = |k: usize| range(k)[1];
        let low = |k: usize| {
            let [lo, hi] = range(k);
            let least = front.iter().filter_map(|q| q.get(k)).fold(hi as f32, |m, v| m.min(*v));
            (f64::from(least) - 0.15 * (hi - lo)).clamp(lo, hi - 0.1 * (hi - lo))
        };
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 20))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(low(0)..high(0), low(1)..high(1))
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(name(0))
            .y_desc(name(1))
            .label_style((FONT, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        let xy = |q: &Vec<f32>| {
            (f64::from(q.first().copied().unwrap_or(0.0)), f64::from(q.get(1).copied().unwrap_or(0.0)))
        };
        let rest = &p.points[front.len()..];
        let (x0, y0) = (low(0), low(1));
        chart
            .draw_series(
                rest.iter()
                    .filter(|q| xy(q).0 >= x0 && xy(q).1 >= y0)
                    .map(|q| Circle::new(xy(q), 3, RGBColor(150, 150, 150).filled())),
            )
            .map_err(draw_err)?
            .label("the others")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, RGBColor(150, 150, 150).filled()));
        chart
            .draw_series(front.iter().map(|q| Circle::new(xy(q), 5, BEST.filled())))
            .map_err(draw_err)?
            .label(match front.len() {
                1 => "first front (1 individual)".to_string(),
                n => format!("first front ({n} individuals)"),
            })
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BEST.filled()));
        legend(&mut chart, SeriesLabelPosition::LowerLeft, 16)?;
        Ok(())
    }
    both(base, (640, 640), |root| draw(root, title, p), |root| draw(root, title, p))
}
