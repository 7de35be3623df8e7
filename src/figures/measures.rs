//! (e): MAP-Elites' archive measures over the generations: QD-score, coverage and max fitness, each
//! run thin and the mean of the runs bold, three panels side by side.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{BEST, FONT, both, draw_err};
use crate::ga::{GenerationStats, QdMetrics, mean_sd};

/// How a measure is read from a generation's metrics.
type Measure = fn(&QdMetrics) -> f64;

/// Each measure's name on its axis, and how it is read.
const MEASURES: [(&str, Measure); 3] = [
    ("QD-score", |m| m.qd_score),
    ("coverage (share of cells)", |m| m.coverage),
    ("max fitness of the archive", |m| m.max_fitness),
];

/// (e) of `runs` (their generations' archive measures), titled `title`.
pub fn measures(base: &Path, title: &str, runs: &[Vec<GenerationStats>]) -> anyhow::Result<[PathBuf; 2]> {
    both(base, (1500, 520), |root| draw(root, title, runs), |root| draw(root, title, runs))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    runs: &[Vec<GenerationStats>],
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(title, (FONT, 24)).map_err(draw_err)?;
    for (area, (name, pick)) in root.split_evenly((1, 3)).iter().zip(MEASURES) {
        panel(area, runs, name, pick)?;
    }
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[Vec<GenerationStats>],
    name: &str,
    pick: Measure,
) -> anyhow::Result<()> {
    let series: Vec<Vec<(usize, f64)>> = runs
        .iter()
        .map(|r| r.iter().filter_map(|g| Some((g.generation, pick(g.qd.as_ref()?)))).collect())
        .collect();
    let values: Vec<f64> = series.iter().flatten().map(|p| p.1).collect();
    let range = super::comparison::axis_range(&values);
    let last = series.iter().flatten().map(|p| p.0).max().unwrap_or(1).max(1);
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0usize..last, range.clone())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("generation")
        .y_desc(name)
        .y_label_formatter(&|v| super::comparison::tick_label(*v, &range))
        .label_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    for run in &series {
        chart
            .draw_series(LineSeries::new(run.iter().copied(), BEST.mix(0.3).stroke_width(1)))
            .map_err(draw_err)?;
    }
    let mean: Vec<(usize, f64)> = (0..=last)
        .filter_map(|g| {
            let at: Vec<f64> =
                series.iter().filter_map(|r| r.iter().find(|p| p.0 == g)).map(|p| p.1).collect();
            (at.len() == series.len() && !at.is_empty()).then(|| (g, mean_sd(&at).0))
        })
        .collect();
    chart.draw_series(LineSeries::new(mean, BEST.stroke_width(3))).map_err(draw_err)?;
    Ok(())
}
