//! (a): best and average fitness per generation.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{AVERAGE, BEST, FIGURE_PX, FONT, KeyEntry, both, draw_err, draw_key, key_height};
use crate::ga::{GenerationStats, mean_sd};

/// (a): best and average fitness per generation of every run (thin), their mean (bold) and, over
/// several runs, a band of one sample standard deviation either side of it.
pub fn fitness(
    base: &Path,
    title: &str,
    runs: &[Vec<GenerationStats>],
    [lo, hi]: [f64; 2],
) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        runs: &[Vec<GenerationStats>],
        (lo, hi): (f64, f64),
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(draw_err)?;
        let generations = runs.iter().map(|r| r.len()).max().unwrap_or(1).saturating_sub(1).max(1);
        let many = runs.len() > 1;
        let mut key: Vec<KeyEntry> = Vec::new();
        if many {
            key.push(("one run (thin lines)".into(), RGBColor(120, 120, 120).mix(0.6).stroke_width(1)));
        }
        for (color, what) in [(BEST, "best"), (AVERAGE, "average")] {
            let label =
                if many { format!("{what}: mean of {} runs, band ±1 sd", runs.len()) } else { what.into() };
            key.push((label, color.stroke_width(3)));
        }
        // The key under the chart, where it covers no curve.
        let (width_px, height_px) = root.dim_in_pixel();
        let (plot, strip) = root.split_vertically(height_px - key_height(&key, width_px, 15));
        // Room for the longest tick label (a negative fitness of hundreds is six characters).
        let axis = lo..hi;
        let label = |v: &f64| super::comparison::tick_label(*v, &axis);
        let widest = [lo, hi].iter().map(|v| label(v).chars().count()).max().unwrap_or(4);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, (FONT, 24))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(30 + 9 * widest as u32)
            .build_cartesian_2d(0usize..generations, lo..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("generation")
            .y_desc("fitness")
            .y_label_formatter(&label)
            .label_style((FONT, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        for run in runs {
            for (color, pick) in [(BEST, 0), (AVERAGE, 1)] {
                let points = run.iter().map(|g| (g.generation, if pick == 0 { g.best } else { g.mean }));
                chart
                    .draw_series(LineSeries::new(points, color.mix(0.3).stroke_width(1)))
                    .map_err(draw_err)?;
            }
        }
        // Each generation's mean over the runs and its sample standard deviation.
        let spread_of = |pick: usize| -> Vec<(usize, f64, f64)> {
            (0..=generations)
                .filter_map(|g| {
                    let values: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| r.get(g))
                        .map(|s| if pick == 0 { s.best } else { s.mean })
                        .collect();
                    (!values.is_empty()).then(|| {
                        let (mean, sd) = mean_sd(&values);
                        (g, mean, sd)
                    })
                })
                .collect()
        };
        for (color, pick) in [(BEST, 0), (AVERAGE, 1)] {
            let spread = spread_of(pick);
            if many {
                let band: Vec<(usize, f64)> = spread
                    .iter()
                    .map(|(g, m, sd)| (*g, (m + sd).min(hi)))
                    .chain(spread.iter().rev().map(|(g, m, sd)| (*g, (m - sd).max(lo))))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(band, color.mix(0.15).filled())))
                    .map_err(draw_err)?;
            }
            chart
                .draw_series(LineSeries::new(spread.iter().map(|(g, m, _)| (*g, *m)), color.stroke_width(3)))
                .map_err(draw_err)?;
        }
        draw_key(&strip, &key, 15)
    }
    both(base, FIGURE_PX, |root| draw(root, title, runs, (lo, hi)), |root| draw(root, title, runs, (lo, hi)))
}

/// A fitness axis for runs of a task whose fitness spans `range`: that range, the paper's 0 to 1;
/// or, for a fitness of 0 or less (the maze's, whose lowest no policy comes near), from a little
/// under the lowest mean fitness of any generation to its highest.
pub fn fitness_axis(range: [f32; 2], runs: &[Vec<GenerationStats>]) -> [f64; 2] {
    let [low, high] = range.map(f64::from);
    if low >= 0.0 {
        return [low, high];
    }
    let lowest = runs.iter().flatten().map(|g| g.mean).fold(high, f64::min);
    [(lowest * 1.1).min(high - 1e-3), high]
}
