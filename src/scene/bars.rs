//! Sensor readings as named bars on a fixed 0…1 scale, drawn as geometry in a 2D view of their
//! own: Rerun's bar chart view names no bars and scales to the data, so a robot that senses
//! nothing would show a flat chart on a −4…4 axis.

use rerun::{Boxes2D, LineStrips2D, Points2D, RecordingStream};

use super::style::{WALL_COLOR, activation_color};

/// A bar's full height (a reading of 1) and the distance between bars, in the view's units.
pub const BAR_HEIGHT: f32 = 100.0;
const BAR_PITCH: f32 = 40.0;
const BAR_HALF_WIDTH: f32 = 13.0;
/// A reading of 0 still shows, as a sliver on the baseline.
const MIN_HALF_HEIGHT: f32 = 0.6;
/// A label hangs below its anchor: tick labels are anchored this far above their line so that
/// they sit beside it at the default window sizes.
const TICK_LIFT: f32 = 9.0;

/// The frame under `entity`/frame, once: the baseline, the full-scale line, 0 and 1, and each
/// bar's name.
pub fn log_bar_frame(
    rec: &RecordingStream,
    entity: &str,
    names: &[String],
) -> rerun::RecordingStreamResult<()> {
    let right = BAR_PITCH * names.len() as f32;
    let grid = rerun::Color::from_unmultiplied_rgba(200, 200, 200, 70);
    let mut anchors: Vec<[f32; 2]> = (0..names.len()).map(|i| [bar_x(i), BAR_HEIGHT + 3.0]).collect();
    let mut labels: Vec<String> = names.to_vec();
    anchors.extend([[-18.0, -TICK_LIFT], [-18.0, BAR_HEIGHT - TICK_LIFT]]);
    labels.extend(["1".to_string(), "0".to_string()]);
    // Unlabelled corners, so that the view's bounds (which labels do not enter) take the names
    // and the ticks in.
    anchors.extend([[-34.0, -24.0], [right + 6.0, BAR_HEIGHT + 34.0]]);
    labels.extend([String::new(), String::new()]);
    rec.log_static(
        format!("{entity}/frame"),
        &[
            &LineStrips2D::new([[[-6.0, BAR_HEIGHT], [right, BAR_HEIGHT]], [[-6.0, 0.0], [right, 0.0]]])
                .with_colors([WALL_COLOR, grid])
                .with_radii([0.8, 0.5]) as &dyn rerun::AsComponents,
            &Points2D::new(anchors).with_radii([0.1]).with_colors([WALL_COLOR]).with_labels(labels),
        ],
    )
}

/// The bars of each row of `values` (one row a step), for `send_columns` on `entity`.
pub fn bar_columns(
    values: &[Vec<f32>],
) -> rerun::RecordingStreamResult<impl Iterator<Item = rerun::SerializedComponentColumn>> {
    let (mut centers, mut half_sizes, mut colors) = (Vec::new(), Vec::new(), Vec::new());
    for row in values {
        for (i, v) in row.iter().enumerate() {
            let half = bar_half_height(*v);
            centers.push([bar_x(i), BAR_HEIGHT - half]);
            half_sizes.push([BAR_HALF_WIDTH, half]);
            colors.push(activation_color(*v));
        }
    }
    Ok(Boxes2D::update_fields()
        .with_centers(centers)
        .with_half_sizes(half_sizes)
        .with_colors(colors)
        .columns(values.iter().map(Vec::len))?)
}

/// Half a bar's height for a reading `v`, clamped to the scale.
pub fn bar_half_height(v: f32) -> f32 {
    (v.clamp(0.0, 1.0) * BAR_HEIGHT / 2.0).max(MIN_HALF_HEIGHT)
}

fn bar_x(i: usize) -> f32 {
    BAR_PITCH * (i as f32 + 0.5)
}

/// The names of `n` sensors, `prefix` and their index: S0, S1, ...
pub fn sensor_names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{i}")).collect()
}
