//! The study's comparison: every unit's final best and average fitness over its runs, as box plots
//! side by side, one row per experiment (or grid cell).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{AVERAGE, BEST, FONT, both, draw_err};

/// One row of the comparison: a unit's name and each run's (best, average) at its last generation.
pub struct Compared {
    /// The unit's name (an experiment, or an experiment in a grid cell).
    pub name: String,
    /// Each run's best and average fitness at the last generation.
    pub runs: Vec<(f64, f64)>,
    /// In a grid study, what the unit's cell sets (`mutation = creep`), under its name.
    pub cell: Option<String>,
}

/// The lowest value, the quartiles and the highest of `values` (the quartiles interpolated
/// linearly between the sorted values, as numpy's default); `None` for no values.
pub fn five_numbers(values: &[f64]) -> Option<[f64; 5]> {
    let q = |at: f64| crate::ga::quantile(values, at);
    Some([q(0.0)?, q(0.25)?, q(0.5)?, q(0.75)?, q(1.0)?])
}

/// A fitness axis over `values` that holds every one of them. On the paper's scale (values within
/// 0..1, not all within 0.05): from a multiple of 0.05 below the lowest to one above the highest,
/// within 0..1 and at least 0.2 wide, so that close boxes do not shrink to slivers. Anything else
/// (a negative fitness such as the maze's, values above 1, values too close to tell apart on that
/// scale): round steps of 1, 2 or 5 times a power of ten around the values' own span.
pub fn axis_range(values: &[f64]) -> std::ops::Range<f64> {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if lo > hi {
        return 0.0..1.0;
    }
    if lo >= 0.0 && hi <= 1.0 && (hi - lo >= 0.05 || hi == lo) {
        let mut lo = ((lo - 0.02) * 20.0).floor().max(0.0) / 20.0;
        let hi = (((hi + 0.02) * 20.0).ceil() / 20.0).min(1.0);
        if hi - lo < 0.2 {
            lo = (hi - 0.2).max(0.0);
        }
        return lo..hi.max(lo + 0.2);
    }
    let span = if hi > lo { hi - lo } else { (hi.abs() * 0.2).max(1e-6) };
    let step = round_step(span / 6.0);
    // A margin of a twentieth of the span, out to the next round step; a measure that cannot be
    // negative (a QD-score, a count) keeps its axis at 0 or above.
    let start = ((lo - span / 20.0) / step).floor() * step;
    let start = if lo >= 0.0 { start.max(0.0) } else { start };
    let end = ((hi + span / 20.0) / step).ceil() * step;
    start..end
}

/// A tick's value with as many decimals as the axis's ticks need to differ, and no "-0".
pub(crate) fn tick_label(value: f64, axis: &std::ops::Range<f64>) -> String {
    let step = (axis.end - axis.start) / 5.0;
    let decimals = (-step.log10().floor()).clamp(0.0, 9.0) as usize;
    let text = format!("{value:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        format!("{:.decimals$}", 0.0)
    } else {
        text
    }
}

/// The round step (1, 2 or 5 times a power of ten) nearest above `rough`.
fn round_step(rough: f64) -> f64 {
    let power = 10f64.powf(rough.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * power).find(|s| *s >= rough).unwrap_or(10.0 * power)
}

const ROW_PX: u32 = 44;
const NAMES_PX: u32 = 230;

/// The width the rows' names (and grid cells under them) need at the left: at least `NAMES_PX`.
fn names_px(rows: &[Compared]) -> u32 {
    let chars = |r: &Compared| r.name.chars().count() as f64 * 8.6;
    let cell = |r: &Compared| r.cell.as_ref().map_or(0.0, |c| c.chars().count() as f64 * 6.9);
    let widest = rows.iter().map(|r| chars(r).max(cell(r))).fold(0.0, f64::max);
    NAMES_PX.max(widest.ceil() as u32 + 30)
}

/// The comparison figure of `rows` at `generation` (what the rows' runs reached).
pub fn comparison(base: &Path, generation: &str, rows: &[Compared]) -> anyhow::Result<[PathBuf; 2]> {
    let height = 150 + ROW_PX * rows.len().max(1) as u32;
    both(
        base,
        (870 + names_px(rows), height),
        |root| draw_all(root, generation, rows),
        |root| draw_all(root, generation, rows),
    )
}

fn draw_all<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    generation: &str,
    rows: &[Compared],
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let title = format!("Final fitness of every experiment over its runs, as it scores them ({generation})");
    let root = root.titled(&title, (FONT, 22)).map_err(draw_err)?;
    let (plots, note) = root.split_vertically(root.dim_in_pixel().1 - 34);
    note.draw(&Text::new(
        "box: the runs' middle half (quartiles), bar: median, whiskers: lowest to highest, dots: one run each",
        (names_px(rows) as i32, 6),
        (FONT, 15).into_font().color(&RGBColor(90, 90, 90)),
    ))
    .map_err(draw_err)?;
    let width = plots.dim_in_pixel().0;
    let names = names_px(rows);
    let (left, right) = plots.split_horizontally(names + (width - names) / 2);
    panel(&left, rows, "best of the population", BEST, 0, true)?;
    panel(&right, rows, "population average", AVERAGE, 1, false)
}

/// One panel: `pick` 0 the runs' best, 1 their average; the names at the left when `names`.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: &[Compared],
    what: &str,
    color: RGBColor,
    pick: usize,
    names: bool,
) -> anyhow::Result<()> {
    let n = rows.len().max(1) as f64;
    let values: Vec<f64> =
        rows.iter().flat_map(|r| r.runs.iter().map(|v| if pick == 0 { v.0 } else { v.1 })).collect();
    let x_axis = axis_range(&values);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(44)
        .y_label_area_size(if names { names_px(rows) - 12 } else { 0 })
        .build_cartesian_2d(x_axis.clone(), n..0.0f64)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(format!("fitness: {what}"))
        .x_labels(6)
        .x_label_formatter(&|v| tick_label(*v, &x_axis))
        .y_labels(0)
        .disable_y_mesh()
        .label_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .max_light_lines(1)
        .draw()
        .map_err(draw_err)?;
    for (i, row) in rows.iter().enumerate() {
        let y = i as f64 + 0.5;
        let values: Vec<f64> = row.runs.iter().map(|r| if pick == 0 { r.0 } else { r.1 }).collect();
        if names {
            // The chart's coordinates are the backend's; the area's own start off them.
            let ((px, py), (bx, by)) = (chart.backend_coord(&(x_axis.start, y)), area.get_base_pixel());
            let style = TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
            let (x, y) = (px - bx - 10, py - by);
            match &row.cell {
                None => area.draw(&Text::new(row.name.clone(), (x, y), style)).map_err(draw_err)?,
                Some(cell) => {
                    area.draw(&Text::new(row.name.clone(), (x, y - 8), style.clone())).map_err(draw_err)?;
                    let small = (FONT, 12)
                        .into_font()
                        .color(&RGBColor(90, 90, 90))
                        .pos(Pos::new(HPos::Right, VPos::Center));
                    area.draw(&Text::new(cell.clone(), (x, y + 9), small)).map_err(draw_err)?;
                }
            }
        }
        let Some([low, q1, median, q3, high]) = five_numbers(&values) else { continue };
        let whisker = color.mix(0.8).stroke_width(2);
        chart
            .draw_series([
                PathElement::new([(low, y), (high, y)], whisker),
                PathElement::new([(low, y - 0.15), (low, y + 0.15)], whisker),
                PathElement::new([(high, y - 0.15), (high, y + 0.15)], whisker),
            ])
            .map_err(draw_err)?;
        chart
            .draw_series([
                Rectangle::new([(q1, y - 0.3), (q3, y + 0.3)], WHITE.filled()),
                Rectangle::new([(q1, y - 0.3), (q3, y + 0.3)], color.mix(0.25).filled()),
                Rectangle::new([(q1, y - 0.3), (q3, y + 0.3)], color.stroke_width(2)),
            ])
            .map_err(draw_err)?;
        chart
            .draw_series([PathElement::new([(median, y - 0.3), (median, y + 0.3)], BLACK.stroke_width(3))])
            .map_err(draw_err)?;
        chart
            .draw_series(values.iter().map(|v| Circle::new((*v, y), 3, BLACK.mix(0.55).filled())))
            .map_err(draw_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_numbers_are_the_extremes_and_the_interpolated_quartiles() {
        // numpy.percentile([0.1, 0.4, 0.2, 0.9], [25, 50, 75]) = [0.175, 0.3, 0.525].
        let [low, q1, median, q3, high] = five_numbers(&[0.1, 0.4, 0.2, 0.9]).unwrap();
        assert_eq!((low, high), (0.1, 0.9));
        for (got, want) in [(q1, 0.175), (median, 0.3), (q3, 0.525)] {
            assert!((got - want).abs() < 1e-12, "{got} against {want}");
        }
        assert_eq!(five_numbers(&[0.5]), Some([0.5; 5]));
        assert_eq!(five_numbers(&[]), None);
    }

    #[test]
    fn the_axis_fits_the_values_in_round_steps() {
        let r = axis_range(&[0.91, 0.94, 0.88]);
        assert!((r.start - 0.80).abs() < 1e-9 && (r.end - 1.0).abs() < 1e-9, "{r:?}");
        let r = axis_range(&[0.3, 0.62]);
        assert!((r.start - 0.25).abs() < 1e-9 && (r.end - 0.65).abs() < 1e-9, "{r:?}");
        assert_eq!(axis_range(&[]), 0.0..1.0);
        assert!(axis_range(&[0.0]).start == 0.0);
    }

    #[test]
    fn the_axis_holds_negative_tiny_and_mixed_sign_values() {
        for values in [
            vec![-0.33, -0.05, -0.41],
            vec![-150.0, -36.0],
            vec![0.0001, 0.0003, 0.00025],
            vec![-0.2, 0.7, 1.6],
            vec![-2.5],
            vec![3.0, 3.0],
        ] {
            let r = axis_range(&values);
            let (lo, hi) =
                values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
            assert!(r.start < lo && hi < r.end, "{values:?} in {r:?}");
            // Not so wide that the values crowd into a sliver: they span at least a fifth of it.
            if hi > lo {
                assert!((hi - lo) / (r.end - r.start) > 0.2, "{values:?} in {r:?}");
            }
        }
    }
}
