//! NSGA-II's population each generation, on the `generation` timeline: a scatter of its first two
//! objectives (each in 0..1), the first front in red, the rest grey, with axes drawn once.

use rerun::{Color, LineStrips2D, Points2D, RecordingStream, TimeColumn};

use super::style::{BEST_COLOR, WALL_COLOR};
use crate::ga::Pareto;

const SIZE: f32 = 600.0;

fn at(p: &[f32]) -> [f32; 2] {
    let v = |i: usize| p.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0);
    [v(0) * SIZE, (1.0 - v(1)) * SIZE]
}

/// The axes and their names, and the points' colours, static, under `prefix`.
pub fn log_pareto_axes(
    rec: &RecordingStream,
    prefix: &str,
    names: &[String],
) -> rerun::RecordingStreamResult<()> {
    let name = |i: usize| names.get(i).cloned().unwrap_or_default();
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
            ])
            .with_radii([0.5])
            .with_colors([WALL_COLOR])
            .with_labels([
                format!("{} ->", name(0)),
                format!("{} ->", name(1)),
                "0".into(),
                "1".into(),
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
    let radius = |q: &Vec<f32>| 3.0 + 6.0 * q.get(2).copied().unwrap_or(0.0).clamp(0.0, 1.0);
    rec.send_columns(
        format!("{prefix}/front"),
        time(),
        Points2D::update_fields()
            .with_positions(front.iter().map(|q| at(q)))
            .with_radii(front.iter().map(radius))
            .columns([front.len()])?,
    )?;
    rec.send_columns(
        format!("{prefix}/population"),
        time(),
        Points2D::update_fields().with_positions(rest.iter().map(|q| at(q))).columns([rest.len()])?,
    )
}
