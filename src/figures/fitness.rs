//! (a): best and average fitness per generation.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{AVERAGE, BEST, FIGURE_PX, FONT, both, draw_err, legend};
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
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 24))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(0usize..generations, lo..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("generation")
            .y_desc("fitness")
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
        let many = runs.len() > 1;
        if many {
            chart
                .draw_series(std::iter::empty::<PathElement<(usize, f64)>>())
                .map_err(draw_err)?
                .label("one run (thin lines)")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], RGBColor(120, 120, 120).mix(0.6)));
        }
        for (color, pick, what) in [(BEST, 0, "best"), (AVERAGE, 1, "average")] {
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
            let label = if many {
                format!("{what}: mean of {} runs, band ±1 sd", runs.len())
            } else {
                what.to_string()
            };
            chart
                .draw_series(LineSeries::new(spread.iter().map(|(g, m, _)| (*g, *m)), color.stroke_width(3)))
                .map_err(draw_err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], color.stroke_width(3)));
        }
        // Lower right: late in a run both curves have risen above it (at the upper left the best
        // curve's first rise would run under it).
        legend(&mut chart, SeriesLabelPosition::LowerRight, 16)?;
        Ok(())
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
