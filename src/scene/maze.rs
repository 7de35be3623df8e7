//! The maze task's world and lives: its walls in the arena, and an episode step by step on the
//! `step` timeline (the body, its lasers to where they meet a wall, its trail and path, its wheel
//! actions, its fitness so far, the steps it spent against a wall).

use rerun::components::LineStrip2D;
use rerun::datatypes::Vec2D;
use rerun::{
    Color, Ellipses2D, LineStrips2D, Points2D, RecordingStream, Scalars, SeriesLines, TextLog, TextLogLevel,
    TimeColumn,
};

use super::net;
use super::paths::{self, life};
use super::replay::{Replay, body_frames, series_name};
use super::style::{Flip, KILL_COLOR, ROBOT_COLOR, TARGET_COLOR, TRAIL_COLOR, WALL_COLOR, series_color};
use super::world::under;
use crate::sim::Pose;
use crate::task::MazeEpisode;

/// The part of a replay's subtree its wheel actions go to.
pub const WHEELS: &str = "outputs/wheels";

/// The maze's walls in the world `prefix` of an arena `height_mm` high, static; and the target a
/// task steers to, a labelled disk of its radius.
pub fn log_maze_walls(
    rec: &RecordingStream,
    prefix: &str,
    height_mm: f32,
    walls: &[[[f32; 2]; 2]],
    target: Option<([f32; 2], f32)>,
) -> rerun::RecordingStreamResult<()> {
    let f = Flip { height_mm };
    if let Some(([x, y], radius_mm)) = target {
        rec.log_static(
            under(prefix, "world/target"),
            &Ellipses2D::from_centers_and_half_sizes([f.point(x, y)], [[radius_mm, radius_mm]])
                .with_colors([TARGET_COLOR])
                .with_line_radii([3.0])
                .with_labels(["target"])
                .with_show_labels(true),
        )?;
    }
    let strips: Vec<Vec<[f32; 2]>> =
        walls.iter().map(|[a, b]| vec![f.point(a[0], a[1]), f.point(b[0], b[1])]).collect();
    rec.log_static(
        under(prefix, "world/maze"),
        &LineStrips2D::new(strips).with_radii([3.0]).with_colors([WALL_COLOR]).with_show_labels(false),
    )
}

/// A maze step as the policy's graph shows it: the lasers and bumpers it read, its ReLU units and
/// its outputs' sums worked out again from the wiring's weights (for the labels), and the actions
/// it took as the episode recorded them.
fn maze_state(w: &crate::brain::Wiring, s: &crate::task::MazeStep) -> net::NetState {
    let read: Vec<f32> = s.lasers.iter().chain(&s.bumpers).copied().collect();
    let sums = |layer: &crate::brain::WiredLayer, below: &[f32]| -> Vec<f32> {
        layer
            .bias
            .iter()
            .zip(&layer.weights)
            .map(|(b, ws)| b + ws.iter().zip(below).map(|(w, x)| w * x).sum::<f32>())
            .collect()
    };
    let hidden: Vec<f32> =
        w.layers.first().map_or_else(Vec::new, |l| sums(l, &read).into_iter().map(|v| v.max(0.0)).collect());
    let net = w.layers.get(1).map_or_else(Vec::new, |l| sums(l, &hidden));
    let [l, r] = s.actions;
    net::NetState {
        read,
        hidden,
        net,
        outputs: net::Outputs::Wheels(vec![l, r]),
        action: format!("wheels {l:+.2} {r:+.2}"),
    }
}

/// Every step of a maze episode as columns under the replay's label: step 0 the start, then one
/// row per step.
pub fn log_maze_replay(
    rec: &RecordingStream,
    height_mm: f32,
    r: &Replay,
    m: &MazeEpisode,
) -> rerun::RecordingStreamResult<()> {
    let states: Vec<net::NetState> = m.life.steps.iter().map(|s| maze_state(&r.wiring, s)).collect();
    net::log_controller(rec, &paths::of(&r.label, life::CONTROLLER), &r.wiring, &states, &[])?;
    let f = Flip { height_mm };
    let e = |what: &str| paths::of(&r.label, what);
    let poses: Vec<Pose> = std::iter::once(m.start).chain(m.life.steps.iter().map(|s| s.pose)).collect();
    let centers: Vec<[f32; 2]> = poses.iter().map(|p| f.point(p.x_mm, p.y_mm)).collect();
    let all_steps = || TimeColumn::new_sequence(paths::STEP, 0..poses.len() as i64);
    let lived = || TimeColumn::new_sequence(paths::STEP, 1..poses.len() as i64);
    let tint = r.tint.unwrap_or(ROBOT_COLOR);
    rec.log_static(
        e("robot"),
        &Ellipses2D::update_fields()
            .with_half_sizes([[m.radius_mm, m.radius_mm]])
            .with_line_radii([2.0])
            .with_colors([tint])
            .with_show_labels(false),
    )?;
    rec.send_columns(
        e("robot"),
        [all_steps()],
        Ellipses2D::update_fields().with_centers(centers.clone()).columns_of_unit_batches()?,
    )?;
    let [red, green, blue, _] = r.tint.unwrap_or(TRAIL_COLOR).to_array();
    let path = if r.path_apart { paths::whole_path_of(&r.label) } else { e("robot/path") };
    rec.log_static(
        path,
        &LineStrips2D::new([centers.clone()])
            .with_radii([1.0])
            .with_colors([Color::from_unmultiplied_rgba(red, green, blue, 110)])
            .with_draw_order(-5.0),
    )?;
    log_lasers(rec, &e("robot/lasers"), m, &poses, &centers, all_steps())?;
    let base = series_name(&r.label);
    rec.log_static(
        e(WHEELS),
        &SeriesLines::new()
            .with_names([format!("{base}: left wheel"), format!("{base}: right wheel")])
            .with_colors([Color::from_rgb(230, 150, 60), Color::from_rgb(150, 110, 230)]),
    )?;
    let actions = m.life.steps.iter().flat_map(|s| s.actions.map(f64::from));
    rec.send_columns(
        e(WHEELS),
        [lived()],
        Scalars::new(actions).columns(std::iter::repeat_n(2, m.life.steps.len()))?,
    )?;
    rec.log_static(
        e(life::CUMULATIVE_FITNESS),
        &SeriesLines::new()
            .with_names([format!("{base}: fitness so far")])
            .with_colors([r.tint.unwrap_or_else(|| series_color(&r.label))])
            .with_widths([2.0]),
    )?;
    let cumulative = std::iter::once(0.0).chain(m.life.steps.iter().map(|s| s.cumulative));
    rec.send_columns(
        e(life::CUMULATIVE_FITNESS),
        [all_steps()],
        Scalars::new(cumulative).columns_of_unit_batches()?,
    )?;
    log_stuck(rec, &e("stuck"), m, &f)?;
    log_events(rec, &e("events"), r, m)
}

/// Each laser from the centre to where it meets a wall (red) or to its range (grey), turned with
/// the body by a transform (the view is y-down, so a model heading h is a turn of -h).
fn log_lasers(
    rec: &RecordingStream,
    entity: &str,
    m: &MazeEpisode,
    poses: &[Pose],
    centers: &[[f32; 2]],
    steps: TimeColumn,
) -> rerun::RecordingStreamResult<()> {
    let n = m.laser_angles_rad.len();
    let readings: Vec<&[f32]> =
        std::iter::once(&[][..]).chain(m.life.steps.iter().map(|s| s.lasers.as_slice())).collect();
    let (mut strips, mut colors) = (Vec::with_capacity(n * poses.len()), Vec::with_capacity(n * poses.len()));
    for reading in &readings {
        for (k, angle) in m.laser_angles_rad.iter().enumerate() {
            let hit = reading.get(k).filter(|v| **v != m.no_hit).map(|v| v * m.unit_mm);
            let reach = hit.unwrap_or(m.laser_range_mm).min(m.laser_range_mm);
            // y-down: a laser at +a from the heading is drawn at -a.
            let end = [reach * angle.cos(), -reach * angle.sin()];
            strips.push(LineStrip2D(vec![Vec2D([0.0, 0.0]), Vec2D(end)]));
            colors.push(if hit.is_some() {
                KILL_COLOR
            } else {
                Color::from_unmultiplied_rgba(200, 200, 200, 90)
            });
        }
    }
    let columns = body_frames(centers, poses)?.chain(
        LineStrips2D::update_fields()
            .with_strips(strips)
            .with_colors(colors)
            .columns(std::iter::repeat_n(n, poses.len()))?,
    );
    rec.log_static(entity, &LineStrips2D::update_fields().with_radii([0.8]))?;
    rec.send_columns(entity, [steps], columns)
}

/// A mark where the body first touched a wall and stopped, from that step on.
fn log_stuck(
    rec: &RecordingStream,
    entity: &str,
    m: &MazeEpisode,
    f: &Flip,
) -> rerun::RecordingStreamResult<()> {
    let Some((k, s)) = m.life.steps.iter().enumerate().find(|(_, s)| s.stuck) else { return Ok(()) };
    rec.send_columns(
        entity,
        [TimeColumn::new_sequence(paths::STEP, [k as i64 + 1])],
        Points2D::update_fields()
            .with_positions([f.point(s.pose.x_mm, s.pose.y_mm)])
            .with_radii([m.radius_mm * 0.6])
            .with_colors([KILL_COLOR])
            .with_labels(["against a wall"])
            .columns_of_unit_batches()?,
    )
}

/// The episode's events: its start, the step it met a wall, its end.
fn log_events(
    rec: &RecordingStream,
    entity: &str,
    r: &Replay,
    m: &MazeEpisode,
) -> rerun::RecordingStreamResult<()> {
    let who = series_name(&r.label);
    let last = m.life.steps.len() as i64;
    let [x, y] = m.life.described_mm();
    let mut events = vec![(
        0,
        format!("{who}: start at ({:.0}, {:.0}) mm · {}", m.start.x_mm, m.start.y_mm, r.title),
        TextLogLevel::INFO,
    )];
    if let Some(k) = m.life.steps.iter().position(|s| s.stuck) {
        events.push((
            k as i64 + 1,
            format!("{who}: against a wall from step {}, where it stays", k + 1),
            TextLogLevel::WARN,
        ));
    }
    let end = format!(
        "{who}: {last} steps, fitness {:.4}, final position ({x:.0}, {y:.0}) mm, {} steps against a wall · {}",
        m.life.fitness, m.life.stuck_steps, r.title
    );
    events.push((last, end, TextLogLevel::INFO));
    rec.send_columns(
        entity,
        [TimeColumn::new_sequence(paths::STEP, events.iter().map(|ev| ev.0))],
        TextLog::update_fields()
            .with_many_text(events.iter().map(|ev| ev.1.clone()))
            .with_many_level(events.iter().map(|ev| ev.2))
            .columns_of_unit_batches()?,
    )
}
