//! MAP-Elites' archive on the `generation` timeline: its grid as an image (each cell's elite's
//! fitness in viridis, empty cells dark) with its descriptors named, the field's measures as
//! series, and, once the run ends, the paths of a few elites in the arena.

use rerun::datatypes::ImageFormat;
use rerun::{Color, Image, LineStrips2D, Points2D, RecordingStream, Scalars, SeriesLines, TimeColumn};

use super::paths;
use super::style::{Flip, WALL_COLOR, lighter, viridis};
use crate::ga::{Archive, QdMetrics};

/// The colour of a cell no elite has reached.
const EMPTY: [u8; 4] = [38, 38, 44, 255];

/// An archive as drawn after one generation: the grid over its first two descriptors (a
/// descriptor more is folded in: each drawn cell shows the best elite over it).
#[derive(Debug, Clone, PartialEq)]
pub struct ArchiveFrame {
    /// The run's series when a recording holds several (`run_1`); None for a lone run.
    pub series: Option<String>,
    /// The generation the archive is after.
    pub generation: usize,
    /// The descriptors drawn across (columns) and up (rows; none for a one-descriptor grid).
    pub names: (String, Option<String>),
    /// Columns and rows.
    pub size: (usize, usize),
    /// Each drawn cell's best fitness, row by row from the bottom row up (empty: only the
    /// measures are known, as a report's run read back from its files).
    pub fitness: Vec<Option<f32>>,
    /// The archive's measures.
    pub metrics: QdMetrics,
    /// The fitness at the colour scale's ends (`Sim::fitness_range`).
    pub scale: [f32; 2],
}

impl ArchiveFrame {
    /// `archive` after `generation` of the run `series`, as drawn.
    pub fn of(archive: &Archive, generation: usize, series: Option<String>, scale: [f32; 2]) -> ArchiveFrame {
        let d = archive.descriptors();
        let (cols, rows, best) = archive.plane();
        let fitness = best.into_iter().map(|f| f.map(|f| f as f32)).collect();
        ArchiveFrame {
            series,
            generation,
            names: (d[0].name().to_string(), d.get(1).map(|n| n.name().to_string())),
            size: (cols, rows),
            fitness,
            metrics: archive.metrics(),
            scale,
        }
    }

    /// Only the measures of the archive of the settings' grid (`ga`) after `generation`: what a
    /// run read back from its files knows of each generation.
    pub fn measures(
        ga: &crate::spec::GaSettings,
        generation: usize,
        series: Option<String>,
        metrics: QdMetrics,
        scale: [f32; 2],
    ) -> ArchiveFrame {
        let d = &ga.map_elites.descriptors;
        let cells = &ga.map_elites.archive_cells;
        ArchiveFrame {
            series,
            generation,
            names: (d[0].name().to_string(), d.get(1).map(|n| n.name().to_string())),
            size: (cells[0], cells.get(1).copied().unwrap_or(1)),
            fitness: Vec::new(),
            metrics,
            scale,
        }
    }

    /// Whether it holds the grid, not only the measures.
    fn has_grid(&self) -> bool {
        self.fitness.len() == self.size.0 * self.size.1
    }

    /// Where its grid goes: `archive` or `archive/run_1`.
    pub fn grid_path(&self) -> String {
        paths::archive_of(self.series.as_deref())
    }

    /// The image's pixels, RGBA, top row first (the highest bin of the second descriptor).
    fn pixels(&self) -> Vec<u8> {
        let (cols, rows) = self.size;
        let mut px = Vec::with_capacity(cols * rows * 4);
        for row in (0..rows).rev() {
            for f in &self.fitness[row * cols..(row + 1) * cols] {
                px.extend(f.map_or(EMPTY, |f| {
                    let [r, g, b, _] = viridis(on_scale(f, self.scale)).to_array();
                    [r, g, b, 255]
                }));
            }
        }
        px
    }
}

/// Where `fitness` lies on a colour scale from `scale[0]` to `scale[1]`, 0 to 1.
fn on_scale(fitness: f32, [lo, hi]: [f32; 2]) -> f32 {
    if hi > lo { ((fitness - lo) / (hi - lo)).clamp(0.0, 1.0) } else { 1.0 }
}

/// The series the measures are drawn as: the QD-score alone (it grows with the cells), the rest on 0..1.
const MEASURES: [&str; 3] = ["coverage (share of cells filled)", "max fitness", "mean fitness"];

/// A measure's series name, with the run's where a recording holds several.
fn named(series: Option<&str>, what: &str) -> String {
    series.map_or(what.to_string(), |s| format!("{} {what}", s.replace('_', " ")))
}

/// What is drawn once for an archive: the descriptors' names and the colour scale under the grid,
/// and the measures' names.
pub fn log_archive_axes(rec: &RecordingStream, frame: &ArchiveFrame) -> rerun::RecordingStreamResult<()> {
    let (cols, rows) = (frame.size.0 as f32, frame.size.1 as f32);
    let unit = cols.max(rows) / 16.0;
    let across = format!("{}: 0 left, 1 right", frame.names.0);
    let mut labels = vec![([cols / 2.0, rows + 1.3 * unit], across)];
    if let Some(up) = &frame.names.1 {
        labels.push(([cols / 2.0, -1.8 * unit], format!("{up}: 0 bottom, 1 top")));
    }
    let bar_y = rows + 3.2 * unit;
    let [lo, hi] = frame.scale;
    labels.push(([-1.6 * unit, bar_y], format!("fitness {lo}")));
    labels.push(([cols + 0.6 * unit, bar_y], format!("{hi}")));
    let (positions, texts): (Vec<[f32; 2]>, Vec<String>) = labels.into_iter().unzip();
    let grid = frame.grid_path();
    rec.log_static(
        format!("{grid}/axes"),
        &Points2D::new(positions).with_radii([0.01]).with_colors([WALL_COLOR]).with_labels(texts),
    )?;
    let steps = 32;
    let bar: Vec<Vec<[f32; 2]>> = (0..steps)
        .map(|i| {
            let x = |k: usize| cols * k as f32 / steps as f32;
            vec![[x(i), bar_y], [x(i + 1), bar_y]]
        })
        .collect();
    let colours: Vec<Color> = (0..steps).map(|i| viridis((i as f32 + 0.5) / steps as f32)).collect();
    rec.log_static(
        format!("{grid}/scale"),
        &LineStrips2D::new(bar).with_colors(colours).with_radii([0.4 * unit]),
    )?;
    let series = frame.series.as_deref();
    let (score, measures) = paths::qd_of(series);
    rec.log_static(measures, &SeriesLines::new().with_names(MEASURES.map(|m| named(series, m))))?;
    rec.log_static(score, &SeriesLines::new().with_names([named(series, "QD-score")]))
}

/// Generations' archives, each run's as one column chunk: the grids' images and the measures, at
/// their generations.
pub fn log_archives(rec: &RecordingStream, frames: &[ArchiveFrame]) -> rerun::RecordingStreamResult<()> {
    let mut series: Vec<Option<&str>> = frames.iter().map(|f| f.series.as_deref()).collect();
    series.dedup();
    for s in series {
        let rows: Vec<&ArchiveFrame> = frames.iter().filter(|f| f.series.as_deref() == s).collect();
        let at = |rows: &[&ArchiveFrame]| {
            [TimeColumn::new_sequence(paths::GENERATION, rows.iter().map(|f| f.generation as i64))]
        };
        let (score, measures) = paths::qd_of(s);
        let n = rows.len();
        let scores = Scalars::new(rows.iter().map(|f| f.metrics.qd_score));
        rec.send_columns(score, at(&rows), scores.columns(std::iter::repeat_n(1, n))?)?;
        let shares =
            rows.iter().flat_map(|f| [f.metrics.coverage, f.metrics.max_fitness, f.metrics.mean_fitness]);
        rec.send_columns(
            measures,
            at(&rows),
            Scalars::new(shares).columns(std::iter::repeat_n(MEASURES.len(), n))?,
        )?;
        let grids: Vec<&ArchiveFrame> = rows.into_iter().filter(|f| f.has_grid()).collect();
        if let Some(first) = grids.first() {
            let (cols, rows) = first.size;
            let images = Image::update_fields()
                .with_many_buffer(grids.iter().map(|f| f.pixels()))
                .with_many_format(grids.iter().map(|_| ImageFormat::rgba8([cols as u32, rows as u32])));
            rec.send_columns(
                format!("{}/cells", first.grid_path()),
                at(&grids),
                images.columns_of_unit_batches()?,
            )?;
        }
    }
    Ok(())
}

/// The last generation's archive on the `step` timeline (at step 0), where a recording opens: the
/// grid shows whole there, and generation by generation on the `generation` timeline.
pub fn log_final_archive(rec: &RecordingStream, frame: &ArchiveFrame) -> rerun::RecordingStreamResult<()> {
    if !frame.has_grid() {
        return Ok(());
    }
    let (cols, rows) = frame.size;
    let image = Image::from_rgba32(frame.pixels(), [cols as u32, rows as u32]);
    let time = [TimeColumn::new_sequence(paths::STEP, [0])];
    rec.send_columns(format!("{}/cells", frame.grid_path()), time, image.columns_of_unit_batches()?)
}

/// An elite's whole path, to draw in the arena.
#[derive(Debug, Clone, PartialEq)]
pub struct ElitePath {
    /// Its cell in the archive.
    pub cell: usize,
    /// Its fitness.
    pub fitness: f64,
    /// Where it was at each step, from its start (model coordinates, mm).
    pub points: Vec<[f32; 2]>,
}

/// The elites' paths in an arena `height_mm` high, static: each coloured by its fitness as the
/// grid is (a shade lighter, to read on the dark background), ending in a dot labelled with its
/// cell and fitness.
pub fn log_elite_paths(
    rec: &RecordingStream,
    height_mm: f32,
    elites: &[ElitePath],
    scale: [f32; 2],
) -> rerun::RecordingStreamResult<()> {
    let f = Flip { height_mm };
    // The maze's fitnesses are hundredths, near 0: a third decimal tells them apart.
    let decimals = if scale[0] < 0.0 { 3 } else { 2 };
    for e in elites {
        let colour = lighter(viridis(on_scale(e.fitness as f32, scale)), 2);
        let path = format!("{}/cell_{}", paths::ELITES, e.cell);
        let line: Vec<[f32; 2]> = e.points.iter().map(|p| f.point(p[0], p[1])).collect();
        let end = line.last().copied().unwrap_or([0.0, 0.0]);
        rec.log_static(
            format!("{path}/path"),
            &LineStrips2D::new([line]).with_colors([colour]).with_radii([1.2]),
        )?;
        rec.log_static(
            format!("{path}/end"),
            &Points2D::new([end])
                .with_colors([colour])
                .with_radii([4.0])
                .with_labels([format!("cell {}: {:.*}", e.cell, decimals, e.fitness)]),
        )?;
    }
    Ok(())
}
