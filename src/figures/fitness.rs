//! (a): best and average fitness per generation.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{AVERAGE, BEST, FIGURE_PX, FONT, both, draw_err, legend};
use crate::ga::GenerationStats;

/// (a): best and average fitness per generation of every run (thin) and their mean (bold).
pub fn fitness(base: &Path, title: &str, runs: &[Vec<GenerationStats>]) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        runs: &[Vec<GenerationStats>],
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(draw_err)?;
        let generations = runs.iter().map(|r| r.len()).max().unwrap_or(1).saturating_sub(1).max(1);
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 24))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(0usize..generations, 0.0f64..1.0)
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
        let mean_of = |pick: usize| -> Vec<(usize, f64)> {
            (0..=generations)
                .filter_map(|g| {
                    let values: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| r.get(g))
                        .map(|s| if pick == 0 { s.best } else { s.mean })
                        .collect();
                    (!values.is_empty()).then(|| (g, values.iter().sum::<f64>() / values.len() as f64))
                })
                .collect()
        };
        let label = |what: &str| {
            if runs.len() > 1 { format!("{what} (mean of {} runs)", runs.len()) } else { what.into() }
        };
        chart
            .draw_series(LineSeries::new(mean_of(0), BEST.stroke_width(3)))
            .map_err(draw_err)?
            .label(label("best"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BEST.stroke_width(3)));
        chart
            .draw_series(LineSeries::new(mean_of(1), AVERAGE.stroke_width(3)))
            .map_err(draw_err)?
            .label(label("average"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], AVERAGE.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::LowerRight, 16)?;
        Ok(())
    }
    both(base, FIGURE_PX, |root| draw(root, title, runs), |root| draw(root, title, runs))
}
