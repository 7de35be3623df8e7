//! Turning model state into Rerun archetypes. The model is y-up; Rerun's 2D view is y-down, so
//! every point is flipped here, at the logging boundary, and nowhere else.

use rerun::{
    AnnotationContext, BarChart, Color, Ellipses2D, LineStrips2D, Points2D, RecordingStream, Scalars,
    SeriesLines, TextLog, Transform3D,
};

use rerun::components::LineStrip2D;
use rerun::datatypes::{Angle, Rgba32, RotationAxisAngle, Vec2D};

use super::messages::Replay;
use crate::ga::GenerationStats;
use crate::sim::{Behaviour, Pose};
use crate::spec::{EnvironmentSpec, ObstacleSpec, RobotSettings};

/// Class ids of the annotation context: the legend of the world view.
pub mod class {
    pub const WALL: u16 = 1;
    pub const OBSTACLE: u16 = 2;
    pub const LAMP: u16 = 3;
    pub const CHARGER: u16 = 4;
    pub const ROBOT: u16 = 5;
}

const WALL_COLOR: Color = Color(Rgba32(0xC8C8C8FF));
const OBSTACLE_COLOR: Color = Color(Rgba32(0x78788CFF));
const LAMP_COLOR: Color = Color(Rgba32(0xFFDC3CFF));
const CHARGER_COLOR: Color = Color(Rgba32(0x50C8785A));
const ROBOT_COLOR: Color = Color(Rgba32(0x50A0FFFF));
const TRAIL_COLOR: Color = Color(Rgba32(0xFF963CFF));
const BEST_COLOR: Color = Color(Rgba32(0xE6503CFF));
const MEAN_COLOR: Color = Color(Rgba32(0x4682E6FF));
const WORST_COLOR: Color = Color(Rgba32(0x969696FF));

/// Segments of a cone's far edge: enough to read as a wedge, few enough to keep recordings small.
const CONE_ARC_SEGMENTS: usize = 2;
/// Half the angular width of a drawn sensor cone.
const CONE_HALF_ANGLE_RAD: f32 = 0.26;

/// Model (y up) to view (y down) coordinates.
#[derive(Clone, Copy)]
pub struct Flip {
    pub height_mm: f32,
}

impl Flip {
    pub fn point(&self, x: f32, y: f32) -> [f32; 2] {
        [x, self.height_mm - y]
    }
}

pub fn log_legend(rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
    rec.log_static(
        "/",
        &AnnotationContext::new([
            (class::WALL, "wall", WALL_COLOR.0),
            (class::OBSTACLE, "obstacle", OBSTACLE_COLOR.0),
            (class::LAMP, "lamp", LAMP_COLOR.0),
            (class::CHARGER, "charging area", CHARGER_COLOR.0),
            (class::ROBOT, "robot", ROBOT_COLOR.0),
        ]),
    )
}

pub fn log_world(rec: &RecordingStream, env: &EnvironmentSpec) -> rerun::RecordingStreamResult<()> {
    let f = Flip { height_mm: env.arena.height_mm };
    let (w, h) = (env.arena.width_mm, env.arena.height_mm);
    let border = vec![f.point(0.0, 0.0), f.point(w, 0.0), f.point(w, h), f.point(0.0, h), f.point(0.0, 0.0)];
    rec.log_static(
        "world/walls",
        &LineStrips2D::new([border]).with_radii([3.0]).with_class_ids([class::WALL]).with_show_labels(false),
    )?;
    let mut centers = Vec::new();
    let mut radii = Vec::new();
    let mut polygons = Vec::new();
    for o in &env.obstacles {
        match o {
            ObstacleSpec::Circle { center_mm, radius_mm, .. } => {
                centers.push(f.point(center_mm[0], center_mm[1]));
                radii.push(*radius_mm);
            }
            ObstacleSpec::Polygon { points_mm, .. } => {
                let mut strip: Vec<[f32; 2]> = points_mm.iter().map(|p| f.point(p[0], p[1])).collect();
                strip.push(strip[0]);
                polygons.push(strip);
            }
        }
    }
    if !centers.is_empty() {
        rec.log_static(
            "world/obstacles/circles",
            &Points2D::new(centers)
                .with_radii(radii)
                .with_class_ids([class::OBSTACLE])
                .with_show_labels(false),
        )?;
    }
    if !polygons.is_empty() {
        rec.log_static(
            "world/obstacles/polygons",
            &LineStrips2D::new(polygons)
                .with_radii([2.0])
                .with_class_ids([class::OBSTACLE])
                .with_show_labels(false),
        )?;
    }
    if let Some(c) = &env.charging_area {
        rec.log_static(
            "world/charging_area",
            &Points2D::new([f.point(c.center_mm[0], c.center_mm[1])])
                .with_radii([c.radius_mm])
                .with_class_ids([class::CHARGER])
                .with_show_labels(false)
                .with_draw_order(-10.0),
        )?;
    }
    if let Some(l) = &env.lamp {
        rec.log_static(
            "world/lamp",
            &Points2D::new([f.point(l.position_mm[0], l.position_mm[1])])
                .with_radii([14.0])
                .with_class_ids([class::LAMP])
                .with_labels(["lamp"]),
        )?;
    }
    Ok(())
}

/// The fitness series of a run are one entity of three scalars a generation: best, mean, worst
/// (one entity is one chunk a batch, and Rerun's cost is mostly per chunk).
pub const FITNESS_SERIES: [&str; 3] = ["best", "mean", "worst"];

/// Series styles, once: names and colours of a run's fitness curves (`run` names the run when a
/// recording holds several).
pub fn log_series_styles(
    rec: &RecordingStream,
    entity: &str,
    run: Option<&str>,
) -> rerun::RecordingStreamResult<()> {
    rec.log_static(
        entity,
        &SeriesLines::new()
            .with_names(FITNESS_SERIES.map(|name| match run {
                Some(r) => format!("{r} {name}"),
                None => name.to_string(),
            }))
            .with_colors([BEST_COLOR, MEAN_COLOR, WORST_COLOR])
            .with_widths([2.0, 2.0, 2.0]),
    )
}

/// The mean curves over a reproduction's runs: one entity, best and average.
pub fn log_mean_curve_styles(rec: &RecordingStream, entity: &str) -> rerun::RecordingStreamResult<()> {
    rec.log_static(
        entity,
        &SeriesLines::new()
            .with_names(["best (mean of runs)", "average (mean of runs)"])
            .with_colors([BEST_COLOR, MEAN_COLOR])
            .with_widths([3.0, 3.0]),
    )
}

/// A replay's series colour: "before" grey-blue, "after" red, others by a hash of the label.
fn series_color(label: &str) -> Color {
    match label {
        "before" => MEAN_COLOR,
        "after" | "replay" => BEST_COLOR,
        _ => {
            let h = label.bytes().fold(7u32, |h, b| h.wrapping_mul(31).wrapping_add(u32::from(b)));
            Color::from_rgb(
                80 + (h % 170) as u8,
                80 + ((h / 170) % 170) as u8,
                80 + ((h / 28900) % 170) as u8,
            )
        }
    }
}

/// The activation colour of a sensor cone: dim grey at 0, bright red at 1.
fn activation_color(a: f32) -> Color {
    let a = a.clamp(0.0, 1.0);
    let lerp = |x: f32, y: f32| (x + (y - x) * a).round() as u8;
    Color::from_rgb(lerp(90.0, 255.0), lerp(90.0, 40.0), lerp(100.0, 40.0))
}

/// A sensor cone as a closed strip in the body's frame (x ahead, y flipped like the view's), drawn
/// once: the body's transform carries it with the robot.
fn cone(robot: &RobotSettings, angle_deg: f32) -> LineStrip2D {
    let f = Flip { height_mm: 0.0 };
    let dir = angle_deg.to_radians();
    let (x, y) = (robot.radius_mm * dir.cos(), robot.radius_mm * dir.sin());
    let apex = Vec2D(f.point(x, y));
    let mut strip = Vec::with_capacity(CONE_ARC_SEGMENTS + 3);
    strip.push(apex);
    for k in 0..=CONE_ARC_SEGMENTS {
        let a = dir - CONE_HALF_ANGLE_RAD + (2.0 * CONE_HALF_ANGLE_RAD) * k as f32 / CONE_ARC_SEGMENTS as f32;
        strip.push(Vec2D(f.point(x + robot.sensor_range_mm * a.cos(), y + robot.sensor_range_mm * a.sin())));
    }
    strip.push(apex);
    LineStrip2D(strip)
}

/// How many past positions the moving trail shows; the whole path is drawn once, static and faint.
const RECENT_TRAIL_STEPS: usize = 20;

/// What does not change over a replay's life, for the replay under `label`: the body's outline,
/// the heading (a line from the centre to the rim) and the sensor cones in the robot's own frame,
/// the trail's style, the series' names.
fn log_replay_styles(
    rec: &RecordingStream,
    robot: &RobotSettings,
    label: &str,
) -> rerun::RecordingStreamResult<()> {
    let e = |what: &str| format!("{label}/{what}");
    let sensors = robot.sensor_angles_deg.len().min(8);
    rec.log_static(
        e("robot"),
        &Ellipses2D::update_fields()
            .with_half_sizes([[robot.radius_mm, robot.radius_mm]])
            .with_line_radii([2.5])
            .with_class_ids([class::ROBOT]),
    )?;
    rec.log_static(
        e("robot/sensors"),
        &LineStrips2D::new(
            std::iter::once(LineStrip2D(vec![Vec2D([0.0, 0.0]), Vec2D([robot.radius_mm, 0.0])]))
                .chain(robot.sensor_angles_deg.iter().take(sensors).map(|a| cone(robot, *a))),
        ),
    )?;
    rec.log_static(
        e("robot/trail"),
        &LineStrips2D::update_fields().with_radii([1.5]).with_colors([TRAIL_COLOR]),
    )?;
    rec.log_static(e("net"), &SeriesLines::new().with_names(NET_SERIES.map(|n| format!("{label}: {n}"))))?;
    rec.log_static(
        e("fitness/cumulative"),
        &SeriesLines::new()
            .with_names([format!("{label}: cumulative fitness")])
            .with_colors([series_color(label)])
            .with_widths([2.0]),
    )
}

/// The net's series: its two sums, its two outputs and the action they choose.
const NET_SERIES: [&str; 5] = ["net_1", "net_2", "y_1", "y_2", "action"];

/// Every step of a replay, as columns (one chunk per entity, the `step` of each row in it): the
/// start pose at step 0, then one row per step lived; its styles (see [`log_replay_styles`]), and
/// its whole path, faint and static.
pub fn log_replay(
    rec: &RecordingStream,
    env: &EnvironmentSpec,
    robot: &RobotSettings,
    r: &Replay,
) -> rerun::RecordingStreamResult<()> {
    let f = Flip { height_mm: env.arena.height_mm };
    let base = r.label.as_str();
    let e = |what: &str| format!("{base}/{what}");
    let poses: Vec<Pose> = std::iter::once(r.life.start).chain(r.life.steps.iter().map(|s| s.pose)).collect();
    let inputs: Vec<[f32; 8]> =
        std::iter::once([0.0; 8]).chain(r.life.steps.iter().map(|s| s.inputs)).collect();
    let n = poses.len();
    let all_steps = rerun::TimeColumn::new_sequence("step", 0..n as i64);
    let lived_steps = || rerun::TimeColumn::new_sequence("step", r.life.steps.iter().map(|s| s.step as i64));
    let centers: Vec<[f32; 2]> = poses.iter().map(|p| f.point(p.x_mm, p.y_mm)).collect();

    let sensors = robot.sensor_angles_deg.len().min(8);
    log_replay_styles(rec, robot, base)?;
    rec.log_static(
        e("robot/path"),
        &LineStrips2D::new([centers.clone()])
            .with_radii([0.8])
            .with_colors([Color::from_unmultiplied_rgba(255, 150, 60, 70)])
            .with_draw_order(-5.0),
    )?;

    // At every step, one chunk per entity (Rerun's cost is mostly per column, then per byte): the
    // body where it is, labelled with the action it chose (in the world's frame: the viewer puts
    // the labels of a transformed entity at its frame's origin); the heading and the cones moved
    // onto the robot by a transform (the view is y-down, so a model heading h is a turn of -h),
    // each cone coloured and widened by its sensor's activation.
    let labels: Vec<String> = std::iter::once("start".to_string())
        .chain(r.life.steps.iter().map(|s| s.decision.action.name().to_string()))
        .collect();
    rec.send_columns(
        e("robot"),
        [all_steps.clone()],
        Ellipses2D::update_fields()
            .with_centers(centers.clone())
            .with_labels(labels)
            .columns_of_unit_batches()?,
    )?;
    let mut colors = Vec::with_capacity((sensors + 1) * n);
    let mut radii = Vec::with_capacity((sensors + 1) * n);
    for x in &inputs {
        // The heading's style, then each cone's: a strip's colour and width are per instance.
        colors.push(ROBOT_COLOR);
        radii.push(1.5);
        for a in x.iter().take(sensors) {
            colors.push(activation_color(*a));
            radii.push(0.6 + 1.6 * a.clamp(0.0, 1.0));
        }
    }
    let sensor_columns = Transform3D::update_fields()
        .with_many_translation(centers.iter().map(|c| [c[0], c[1], 0.0]))
        .with_many_rotation_axis_angle(
            poses
                .iter()
                .map(|p| RotationAxisAngle::new([0.0, 0.0, 1.0], Angle::from_radians(-p.heading_rad))),
        )
        .columns_of_unit_batches()?
        .chain(
            LineStrips2D::update_fields()
                .with_colors(colors)
                .with_radii(radii)
                .columns(std::iter::repeat_n(sensors + 1, n))?,
        );
    rec.send_columns(e("robot/sensors"), [all_steps.clone()], sensor_columns)?;
    // The recent trail.
    let trails: Vec<LineStrip2D> = (0..n)
        .map(|i| {
            LineStrip2D(centers[i.saturating_sub(RECENT_TRAIL_STEPS)..=i].iter().map(|p| Vec2D(*p)).collect())
        })
        .collect();
    rec.send_columns(
        e("robot/trail"),
        [all_steps.clone()],
        LineStrips2D::update_fields().with_strips(trails).columns_of_unit_batches()?,
    )?;
    rec.send_columns(
        e("inputs"),
        [all_steps.clone()],
        BarChart::update_fields()
            .with_many_values(
                inputs.iter().map(|x| {
                    rerun::components::TensorData::from(rerun::datatypes::TensorData::from(x.to_vec()))
                }),
            )
            .columns_of_unit_batches()?,
    )?;

    // The net (its two sums, its two outputs and the action they choose, one series each) and the
    // score, one row per step lived.
    let net: Vec<f64> = r
        .life
        .steps
        .iter()
        .flat_map(|s| {
            let d = &s.decision;
            [
                f64::from(d.net[0]),
                f64::from(d.net[1]),
                f64::from(u8::from(d.outputs[0])),
                f64::from(u8::from(d.outputs[1])),
                d.action.index() as f64,
            ]
        })
        .collect();
    rec.send_columns(
        e("net"),
        [lived_steps()],
        Scalars::new(net).columns(std::iter::repeat_n(NET_SERIES.len(), r.life.steps.len()))?,
    )?;
    let series = |name: &str, values: Vec<f64>| -> rerun::RecordingStreamResult<()> {
        rec.send_columns(e(name), [lived_steps()], Scalars::new(values).columns_of_unit_batches()?)
    };
    series("fitness/increment", r.life.steps.iter().map(|s| f64::from(s.increment)).collect())?;
    let max_life = r.life.life_steps.max(1) as f64;
    rec.send_columns(
        e("fitness/cumulative"),
        [all_steps],
        Scalars::new(std::iter::once(0.0).chain(r.life.steps.iter().map(|s| s.cumulative / max_life)))
            .columns_of_unit_batches()?,
    )?;

    // Events, one chunk at the end: the start, each recharge, a kill, the end.
    let mut events: Vec<(i64, String, &str)> = vec![(
        0,
        format!(
            "{}: start at ({:.0}, {:.0}) mm, heading {:.0} deg",
            r.title,
            r.life.start.x_mm,
            r.life.start.y_mm,
            r.life.start.heading_rad.to_degrees()
        ),
        rerun::TextLogLevel::INFO,
    )];

    // Modular mode: battery, behaviour, ambient light, floor sensor, and each recharge.
    if r.life.steps.first().is_some_and(|s| s.battery.is_some()) {
        let capacity = r.life.steps.iter().filter_map(|s| s.battery.map(|b| b.level)).max().unwrap_or(0);
        rec.log_static(
            e("battery/level"),
            &SeriesLines::new().with_names([format!("{base}: battery (steps left)")]),
        )?;
        rec.log_static(
            e("battery/homing"),
            &SeriesLines::new().with_names([format!("{base}: homing (1) or avoiding (0)")]),
        )?;
        let level: Vec<f64> =
            r.life.steps.iter().map(|s| s.battery.map_or(0.0, |b| b.level as f64)).collect();
        let homing: Vec<f64> = r
            .life
            .steps
            .iter()
            .map(|s| s.battery.map_or(0.0, |b| f64::from(u8::from(b.behaviour == Behaviour::Home))))
            .collect();
        series("battery/level", level)?;
        series("battery/homing", homing)?;
        series(
            "battery/followed_light",
            r.life
                .steps
                .iter()
                .map(|s| s.battery.map_or(0.0, |b| f64::from(u8::from(b.followed_light))))
                .collect(),
        )?;
        series("floor", r.life.steps.iter().map(|s| f64::from(s.floor)).collect())?;
        rec.send_columns(
            e("light"),
            [lived_steps()],
            BarChart::update_fields()
                .with_many_values(r.life.steps.iter().map(|s| {
                    rerun::components::TensorData::from(rerun::datatypes::TensorData::from(s.light.to_vec()))
                }))
                .columns_of_unit_batches()?,
        )?;
        for s in r.life.steps.iter().filter(|s| s.battery.is_some_and(|b| b.charged)) {
            events.push((
                s.step as i64,
                format!(
                    "{}: recharged at step {} at ({:.0}, {:.0}) mm: battery full ({capacity} steps)",
                    r.title, s.step, s.pose.x_mm, s.pose.y_mm
                ),
                rerun::TextLogLevel::INFO,
            ));
        }
    }

    if let Some(last) = r.life.steps.last() {
        if let Some(k) = last.kill {
            events.push((
                last.step as i64,
                format!("{}: killed at step {} ({})", r.title, last.step, k.name()),
                rerun::TextLogLevel::WARN,
            ));
        }
        events.push((
            last.step as i64,
            format!(
                "{}: lived {} steps, fitness {:.4}, {} blocked moves, {} recharges{}",
                r.title,
                r.life.outcome.steps_lived,
                r.life.outcome.fitness,
                r.life.outcome.collisions,
                r.life.outcome.charges,
                r.life.outcome.kill.map_or(String::new(), |k| format!(", killed ({})", k.name()))
            ),
            rerun::TextLogLevel::INFO,
        ));
    }
    rec.send_columns(
        e("events"),
        [rerun::TimeColumn::new_sequence("step", events.iter().map(|ev| ev.0))],
        TextLog::update_fields()
            .with_many_text(events.iter().map(|ev| ev.1.clone()))
            .with_many_level(events.iter().map(|ev| ev.2))
            .columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// Figure (a) drawn as static geometry, so that it shows whatever timeline the time panel is on:
/// best and mean fitness per generation of every run, with axes and tick labels.
#[derive(Default)]
pub struct FitnessFigure {
    /// Per run (None: the only run): its curves.
    series: Vec<(Option<String>, Vec<CurvePoint>)>,
    /// The last generation the logged frame's axis ends at.
    framed: Option<usize>,
}

/// A generation's best and mean fitness: `(generation, best, mean)`.
type CurvePoint = (usize, f64, f64);

const FIG_W: f32 = 700.0;
const FIG_H: f32 = 600.0;

/// Where generation `g` is on the figure's axis, which ends at `max_gen`: the curves and the
/// frame (drawn apart) agree.
fn figure_x(g: usize, max_gen: usize) -> f32 {
    g as f32 / max_gen as f32 * FIG_W
}

/// Where fitness `f` is on the figure (y-down: 1 at the top).
fn figure_y(f: f64) -> f32 {
    (1.0 - f as f32) * FIG_H
}

impl FitnessFigure {
    pub fn push(&mut self, run: Option<&str>, g: &GenerationStats) {
        let key = run.map(str::to_string);
        match self.series.iter_mut().find(|(k, _)| *k == key) {
            Some((_, points)) => points.push((g.generation, g.best, g.mean)),
            None => self.series.push((key, vec![(g.generation, g.best, g.mean)])),
        }
    }

    pub fn log(&mut self, rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
        if self.series.is_empty() {
            return Ok(());
        }
        let max_gen = self.series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0)).max().unwrap_or(0).max(1);
        let x = |g: usize| figure_x(g, max_gen);
        let y = figure_y;
        let many = self.series.len() > 1;
        // One run: labelled bold curves. Several: thin unlabelled ones under their mean. Each
        // run's best and average are one entity.
        for (i, (run, points)) in self.series.iter().enumerate() {
            let entity = match run {
                Some(r) => format!("figure/{r}"),
                None => "figure/curves".to_string(),
            };
            let fade = if many { 0.55 + 0.45 * (i as f32 / self.series.len() as f32) } else { 1.0 };
            let dim = |c: Color| {
                let [r, g, b, _] = c.to_array();
                Color::from_rgb(
                    (f32::from(r) * fade) as u8,
                    (f32::from(g) * fade) as u8,
                    (f32::from(b) * fade) as u8,
                )
            };
            let best: Vec<[f32; 2]> = points.iter().map(|p| [x(p.0), y(p.1)]).collect();
            let mean: Vec<[f32; 2]> = points.iter().map(|p| [x(p.0), y(p.2)]).collect();
            let strips = LineStrips2D::new([best, mean]).with_colors([dim(BEST_COLOR), dim(MEAN_COLOR)]);
            let strips = if many {
                strips.with_radii([1.0, 1.0])
            } else {
                strips.with_radii([2.5, 2.5]).with_labels(["best", "average"])
            };
            rec.log_static(entity, &strips)?;
        }
        if many {
            let generations = self.series.iter().map(|(_, p)| p.len()).min().unwrap_or(0);
            let n = self.series.len() as f64;
            let mean_of = |pick: fn(&(usize, f64, f64)) -> f64| -> Vec<[f32; 2]> {
                (0..generations)
                    .map(|i| {
                        let v = self.series.iter().map(|(_, p)| pick(&p[i])).sum::<f64>() / n;
                        [x(self.series[0].1[i].0), y(v)]
                    })
                    .collect()
            };
            rec.log_static(
                "figure/mean_of_runs",
                &LineStrips2D::new([mean_of(|p| p.1), mean_of(|p| p.2)])
                    .with_colors([BEST_COLOR, MEAN_COLOR])
                    .with_radii([3.0, 3.0])
                    .with_labels(
                        ["best", "average"]
                            .map(|what| format!("{what} (mean of {} runs)", self.series.len())),
                    ),
            )?;
        }
        if self.framed != Some(max_gen) {
            self.log_frame(rec, max_gen)?;
        }
        Ok(())
    }

    /// The frame: axes, grid lines and tick labels up to generation `max_gen`, one entity, drawn
    /// again only when the last generation changes.
    fn log_frame(&mut self, rec: &RecordingStream, max_gen: usize) -> rerun::RecordingStreamResult<()> {
        let max_gen = max_gen.max(1);
        let x = |g: usize| figure_x(g, max_gen);
        let y = figure_y;
        let mut frame = vec![vec![[0.0, 0.0], [0.0, FIG_H], [FIG_W, FIG_H]]];
        frame.extend([0.25, 0.5, 0.75, 1.0].iter().map(|f| vec![[0.0, y(*f)], [FIG_W, y(*f)]]));
        let grid_color = Color::from_unmultiplied_rgba(200, 200, 200, 60);
        let mut ticks = vec![];
        let mut labels = vec![];
        for f in [0.0, 0.25, 0.5, 0.75, 1.0] {
            ticks.push([-45.0, y(f)]);
            labels.push(format!("{f:.2}"));
        }
        for k in 0..=4 {
            let g = (max_gen as f32 * k as f32 / 4.0).round() as usize;
            ticks.push([x(g), FIG_H + 30.0]);
            labels.push(format!("gen {g}"));
        }
        ticks.push([FIG_W / 2.0, -40.0]);
        labels.push("fitness: best (red) and average (blue) per generation".to_string());
        rec.log_static(
            "figure/frame",
            &[
                &LineStrips2D::new(frame)
                    .with_colors([WALL_COLOR, grid_color, grid_color, grid_color, grid_color])
                    .with_radii([1.5, 0.8, 0.8, 0.8, 0.8]) as &dyn rerun::AsComponents,
                &Points2D::new(ticks).with_radii([0.5]).with_colors([WALL_COLOR]).with_labels(labels),
            ],
        )?;
        self.framed = Some(max_gen);
        Ok(())
    }
}
