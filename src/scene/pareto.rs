//! NSGA-II's population each generation, on the `generation` timeline: a scatter of its first two
//! objectives (each over its range: 0..1, or the task's fitness range), the first front in red,
//! the rest grey, with axes drawn once.

use rerun::{Color, LineStrips2D, Points2D, RecordingStream, TimeColumn};

use super::style::{BEST_COLOR, WALL_COLOR};
use crate::ga::Pareto;

const SIZE: f32 = 600.0;

/// Objective `i` of `p` as a share of its range (0 to 1 when none is given).
fn share(p: &[f32], ranges: &[[f32; 2]], i: usize) -> f32 {
    let [low, high] = ranges.get(i).copied().unwrap_or([0.0, 1.0]);
    let v = p.get(i).copied().unwrap_or(low);
    if high > low { ((v - low) / (high - low)).clamp(0.0, 1.0) } else { 0.0 }
}

fn at(p: &[f32], ranges: &[[f32; 2]]) -> [f32; 2] {
    [share(p, ranges, 0) * SIZE, (1.0 - share(p, ranges, 1)) * SIZE]
}

/// A range's end as an axis names it: `0`, `1`, `-1132`.
fn end(v: f32) -> String {
    if v.fract() == 0.0 || v.abs() >= 10.0 { format!("{v:.0}") } else { format!("{v:.2}") }
}

/// The axes and their names, and the points' colours, static, under `prefix`.
pub fn log_pareto_axes(
    rec: &RecordingStream,
    prefix: &str,
    names: &[String],
    ranges: &[[f32; 2]],
) -> rerun::RecordingStreamResult<()> {
    let name = |i: usize| names.get(i).cloned().unwrap_or_default();
    let range = |i: usize| ranges.get(i).copied().unwrap_or([0.0, 1.0]);
    rec.log_static(format!("{prefix}/front"), &Points2D::update_fields().with_colors([BEST_COLOR]))?;
    rec.log_static(
        format!("{prefix}/population"),
        &Points2D::update_fields()
            .with_colors([Color::from_unmultiplied_rgba(150, 150, 150, 120)])
            .with_radii([2.0]),
    )?;
    rec.log_static(
        format!("{prefix}/axes"),
        &[
            &LineStrips2D::new([vec![[0.0, 0.0], [0.0, SIZE], [SIZE, SIZE]]])
                .with_colors([WALL_COLOR])
                .with_radii([1.5]) as &dyn rerun::AsComponents,
            &Points2D::new([
                [SIZE / 2.0, SIZE + 30.0],
                [-40.0, SIZE / 2.0],
                [0.0, SIZE + 10.0],
                [SIZE, SIZE + 10.0],
                [-25.0, SIZE - 15.0],
                [-25.0, 15.0],
            ])
            .with_radii([0.5])
            .with_colors([WALL_COLOR])
            .with_labels([
                format!("{} ->", name(0)),
                format!("{} ->", name(1)),
                end(range(0)[0]),
                end(range(0)[1]),
                end(range(1)[0]),
                end(range(1)[1]),
            ]),
        ],
    )
}

/// Generation `generation`'s scatter: the first front red (its third objective, if any, as the
/// radius), the others grey.
pub fn log_pareto(
    rec: &RecordingStream,
    prefix: &str,
    generation: i64,
    p: &Pareto,
) -> rerun::RecordingStreamResult<()> {
    let time = || [TimeColumn::new_sequence(super::paths::GENERATION, [generation])];
    let (front, rest) = p.points.split_at(p.front.min(p.points.len()));
    let radius = |q: &Vec<f32>| 3.0 + 6.0 * share(q, &p.ranges, 2);
    rec.send_columns(
        format!("{prefix}/front"),
        time(),
        Points2D::update_fields()
            .with_positions(front.iter().map(|q| at(q, &p.ranges)))
            .with_radii(front.iter().map(radius))
            .columns([front.len()])?,
    )?;
    rec.send_columns(
        format!("{prefix}/population"),
        time(),
        Points2D::update_fields()
            .with_positions(rest.iter().map(|q| at(q, &p.ranges)))
            .columns([rest.len()])?,
    )
}
