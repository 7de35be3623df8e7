//! A life, step by step on the `step` timeline, under its own entity subtree: the body and its
//! sensor cones, the trail, the IR inputs, the net, the score, the events, where it was killed,
//! and (modular mode) the battery and the light.

use rerun::components::LineStrip2D;
use rerun::datatypes::{Angle, Rgba32, RotationAxisAngle, Vec2D};
use rerun::{
    Color, Ellipses2D, LineStrips2D, Points2D, RecordingStream, Scalars, SeriesLines, StateChange,
    StateConfiguration, TextLog, TextLogLevel, TimeColumn, Transform3D,
};

use super::bars;
use super::net;
use super::paths::{self, life};
use super::rays;
use super::style::{
    Flip, KILL_COLOR, RECHARGE_COLOR, ROBOT_COLOR, TRAIL_COLOR, activation_color, class, series_color,
};
use crate::brain::Wiring;
use crate::sim::{Behaviour, LifeOutcome, Pose, Trajectory};
use crate::spec::{Action, EnvironmentSpec, ObstacleSpec, RobotSettings};
use crate::task::Episode;

/// One life to be drawn.
#[derive(Debug, Clone)]
pub struct Replay {
    /// The entity subtree: `before`, `after`, `generation_010`, `replay`, `generation_050/rank_007`.
    pub label: String,
    /// The world it happens in: the prefix of its `world/...` entities (`""`: the recording's only one).
    pub world: String,
    /// A title for the text log, e.g. "best of generation 0".
    pub title: String,
    /// The generation whose life this is, if it is one of an evolution's.
    pub generation: Option<usize>,
    /// The life, step by step, as its task relived it.
    pub episode: Episode,
    /// The controller that lived it, drawn as a graph.
    pub wiring: Wiring,
    /// The body, trail and path in this colour (a rank's), instead of the default.
    pub tint: Option<Color>,
    /// How many past positions the moving trail shows; the whole path is drawn once, faint.
    pub trail_steps: usize,
    /// The whole path out of the life's subtree, under [`paths::whole_path_of`]: a view shows it
    /// only when asked (a generation's hundred paths would hide the arena).
    pub path_apart: bool,
    /// A robot's log: the action it took each step (None where not logged), drawn beside the
    /// net's, each step where they differ an event and a mark.
    pub taken: Option<Vec<Option<Action>>>,
}

impl Replay {
    /// How the life went.
    pub fn outcome(&self) -> &LifeOutcome {
        self.episode.outcome()
    }

    /// Where the body was: the start, then after each step.
    pub fn positions(&self) -> Vec<[f32; 2]> {
        self.episode.positions()
    }
}

/// The trail of a lone replay: the last 20 positions.
pub const TRAIL_STEPS: usize = 20;

/// Segments of a cone's far edge: enough to read as a wedge, few enough to keep recordings small.
const CONE_ARC_SEGMENTS: usize = 2;
/// Half the angular width of a drawn sensor cone.
const CONE_HALF_ANGLE_RAD: f32 = 0.26;
/// The net's series: its two sums, its two outputs and the action they choose.
/// The modular task's yes/no states, each a lane of a state timeline: its path, its states'
/// names (yes, no) and their colours.
pub(super) const BEHAVIOUR_STATES: [(&str, [&str; 2], [u32; 2]); 3] = [
    (life::HOMING, ["homing", "avoiding"], [0xF5A623FF, 0x5A6B7DFF]),
    (life::FOLLOWING_LIGHT, ["to the light", "no"], [0xC8B400FF, 0x3D4752FF]),
    (life::FLOOR, ["on the charger", "off"], [0x3CB371FF, 0x3D4752FF]),
];

const NET_SERIES: [&str; 2] = ["y1's sum", "y2's sum"];
/// The sums' colours, which the replay's view names in its title (no legend to cover them).
const NET_COLORS: [Color; 2] = [Color(Rgba32(0xFF963CFF)), Color(Rgba32(0xB070E0FF))];

/// A sensor cone as a closed strip in the body's frame (x ahead, y flipped like the view's),
/// reaching `reach_mm` from the body's edge: the body's transform carries it with the robot.
fn cone(robot: &RobotSettings, angle_deg: f32, reach_mm: f32) -> LineStrip2D {
    let f = Flip { height_mm: 0.0 };
    let dir = angle_deg.to_radians();
    let (x, y) = (robot.radius_mm * dir.cos(), robot.radius_mm * dir.sin());
    let apex = Vec2D(f.point(x, y));
    let mut strip = vec![apex];
    for k in 0..=CONE_ARC_SEGMENTS {
        let a = dir - CONE_HALF_ANGLE_RAD + (2.0 * CONE_HALF_ANGLE_RAD) * k as f32 / CONE_ARC_SEGMENTS as f32;
        strip.push(Vec2D(f.point(x + reach_mm * a.cos(), y + reach_mm * a.sin())));
    }
    strip.push(apex);
    LineStrip2D(strip)
}

/// A replay's entity subtree named for people in a plot's legend: `env2/lives/avoider/life_001`
/// reads `avoider, life 1`, `generation_050/rank_007` reads `generation 50, rank 7`; the
/// environment before `lives` is the view's own, and said there.
pub fn series_name(label: &str) -> String {
    let parts: Vec<&str> = label.split('/').collect();
    let from = parts.iter().position(|p| *p == "lives").map_or(0, |i| i + 1);
    let humane = |part: &&str| match part.rsplit_once('_') {
        Some((word, number))
            if !word.is_empty() && !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit()) =>
        {
            let digits = number.trim_start_matches('0');
            format!("{word} {}", if digits.is_empty() { "0" } else { digits })
        }
        _ => part.replace('_', " "),
    };
    parts[from..].iter().map(humane).collect::<Vec<_>>().join(", ")
}

/// Each step's body frame as a transform's columns: the pose's centre in the view's frame and its
/// heading (the view is y-down, so a model heading h is a turn of -h). What is drawn in the
/// robot's frame (the cones, the lasers) moves with it.
pub fn body_frames(
    centers: &[[f32; 2]],
    poses: &[Pose],
) -> rerun::RecordingStreamResult<impl Iterator<Item = rerun::SerializedComponentColumn>> {
    let turns =
        poses.iter().map(|p| RotationAxisAngle::new([0.0, 0.0, 1.0], Angle::from_radians(-p.heading_rad)));
    Transform3D::update_fields()
        .with_many_translation(centers.iter().map(|c| [c[0], c[1], 0.0]))
        .with_many_rotation_axis_angle(turns)
        .columns_of_unit_batches()
        .map_err(Into::into)
}

/// The entity of the label under the body: the action chosen, or why the life was killed.
pub const LABEL: &str = "label";

/// The gap between the sensor cones' reach and a body's label.
const LABEL_GAP_MM: f32 = 8.0;

/// Where a body's label hangs from: below the body (the view is y-down) and below its sensor
/// cones, which reach `reach_mm` from its centre, so that the label covers neither.
pub fn label_anchors(centers: &[[f32; 2]], reach_mm: f32) -> Vec<[f32; 2]> {
    centers.iter().map(|[x, y]| [*x, y + reach_mm + LABEL_GAP_MM]).collect()
}

/// Every step of a Khepera life's replay, as columns (one chunk per entity, the `step` of each
/// row in it): the start pose at step 0, then one row per step lived; what does not change,
/// static.
pub fn log_khepera_life(
    rec: &RecordingStream,
    env: &EnvironmentSpec,
    robot: &RobotSettings,
    r: &Replay,
    life: &Trajectory,
) -> rerun::RecordingStreamResult<()> {
    let d = Drawn::new(rec, env, robot, r, life);
    d.styles()?;
    d.body()?;
    d.sensors()?;
    d.trail()?;
    d.inputs()?;
    d.net()?;
    let states: Vec<net::NetState> = life.steps.iter().map(net::NetState::of_step).collect();
    net::log_controller(rec, &d.e(life::CONTROLLER), &r.wiring, &states, &life.weights)?;
    d.fitness()?;
    d.movers()?;
    let mut events = vec![d.start_event()];
    events.extend(d.modular()?);
    events.extend(d.taken()?);
    events.extend(d.end()?);
    d.events(&events)
}

/// One replay being drawn: what its stages share.
struct Drawn<'a> {
    rec: &'a RecordingStream,
    env: &'a EnvironmentSpec,
    robot: &'a RobotSettings,
    r: &'a Replay,
    life: &'a Trajectory,
    f: Flip,
    /// The start pose, then each step's.
    poses: Vec<Pose>,
    /// The poses' centres in the view's frame.
    centers: Vec<[f32; 2]>,
    /// The sensors drawn (at most 8).
    sensors: usize,
}

/// An event of the replay's log: its step, its text (what happened first, then whose life, so
/// that a narrow events view still shows what happened), its level.
type Event = (i64, String, &'static str);

impl<'a> Drawn<'a> {
    fn new(
        rec: &'a RecordingStream,
        env: &'a EnvironmentSpec,
        robot: &'a RobotSettings,
        r: &'a Replay,
        life: &'a Trajectory,
    ) -> Drawn<'a> {
        let f = Flip { height_mm: env.arena.height_mm };
        let poses: Vec<Pose> = std::iter::once(life.start).chain(life.steps.iter().map(|s| s.pose)).collect();
        let centers = poses.iter().map(|p| f.point(p.x_mm, p.y_mm)).collect();
        Drawn { rec, env, robot, r, life, f, poses, centers, sensors: robot.sensor_angles_deg.len().min(8) }
    }

    /// The entity path of `what` under the replay's label.
    fn e(&self, what: &str) -> String {
        paths::of(&self.r.label, what)
    }

    /// Step 0 (the start) and every step lived.
    fn all_steps(&self) -> TimeColumn {
        TimeColumn::new_sequence(paths::STEP, 0..self.poses.len() as i64)
    }

    /// Every step lived, from 1.
    fn lived_steps(&self) -> TimeColumn {
        TimeColumn::new_sequence(paths::STEP, self.life.steps.iter().map(|s| s.step as i64))
    }

    /// What stays: the body's outline, the trail's style, the series' names, the whole path.
    fn styles(&self) -> rerun::RecordingStreamResult<()> {
        let (rec, robot, r) = (self.rec, self.robot, self.r);
        let body = Ellipses2D::update_fields()
            .with_half_sizes([[robot.radius_mm, robot.radius_mm]])
            .with_line_radii([2.5])
            .with_show_labels(false);
        rec.log_static(
            self.e("robot"),
            &match r.tint {
                Some(c) => body.with_colors([c]),
                None => body.with_class_ids([class::ROBOT]),
            },
        )?;
        // The heading and the cones are drawn step by step (each cone clipped where it meets an
        // obstacle): nothing static at `robot/sensors`, which would hide them.
        rec.log_static(
            self.e("robot/trail"),
            &LineStrips2D::update_fields().with_radii([1.5]).with_colors([r.tint.unwrap_or(TRAIL_COLOR)]),
        )?;
        let [red, green, blue, _] = r.tint.unwrap_or(TRAIL_COLOR).to_array();
        let path = if r.path_apart { paths::whole_path_of(&r.label) } else { self.e("robot/path") };
        rec.log_static(
            path,
            &LineStrips2D::new([self.centers.clone()])
                .with_radii([0.8])
                .with_colors([Color::from_unmultiplied_rgba(red, green, blue, 70)])
                .with_draw_order(-5.0),
        )?;
        let base = series_name(&r.label);
        rec.log_static(
            self.e(life::NET),
            &SeriesLines::new()
                .with_names(NET_SERIES.map(|n| format!("{base}: {n}")))
                .with_colors(NET_COLORS),
        )?;
        rec.log_static(
            self.e("fitness/increment"),
            &SeriesLines::new().with_names([format!("{base}: the step's increment")]),
        )?;
        rec.log_static(
            self.e(life::CUMULATIVE_FITNESS),
            &SeriesLines::new()
                .with_names([format!("{base}: cumulative fitness")])
                .with_colors([r.tint.unwrap_or_else(|| series_color(&r.label))])
                .with_widths([2.0]),
        )
    }

    /// At every step, the body where it is, and beneath it (not over it: a point's label hangs
    /// below its anchor) the action it chose, or at the last step why it was killed.
    fn body(&self) -> rerun::RecordingStreamResult<()> {
        self.rec.send_columns(
            self.e("robot"),
            [self.all_steps()],
            Ellipses2D::update_fields().with_centers(self.centers.clone()).columns_of_unit_batches()?,
        )?;
        // One of a population (in its rank's tint) goes unlabelled: a hundred labels would hide
        // the arena; its kill is a mark, its cause in the events.
        if self.r.tint.is_some() {
            return Ok(());
        }
        self.rec.log_static(
            self.e(LABEL),
            &Points2D::update_fields().with_radii([0.5]).with_colors([ROBOT_COLOR]),
        )?;
        let last = self.life.steps.len();
        let labels: Vec<String> = std::iter::once("start".to_string())
            .chain(self.life.steps.iter().enumerate().map(|(k, s)| match (s.kill, s.decision.wheels) {
                (Some(kill), _) if k + 1 == last => format!("killed: {}", kill.name()),
                (_, Some([l, r])) => format!("{l:+.2} {r:+.2}"),
                (_, None) => s.decision.action.name().to_string(),
            }))
            .collect();
        self.rec.send_columns(
            self.e(LABEL),
            [self.all_steps()],
            Points2D::update_fields()
                .with_positions(label_anchors(
                    &self.centers,
                    self.robot.radius_mm + self.robot.sensor_range_mm,
                ))
                .with_labels(labels)
                .columns_of_unit_batches()?,
        )
    }

    /// The heading and the cones moved onto the robot by a transform (the view is y-down, so a
    /// model heading h is a turn of -h), each cone coloured and widened by its sensor's activation
    /// and stopped where it meets a wall or a fixed obstacle.
    fn sensors(&self) -> rerun::RecordingStreamResult<()> {
        let n = self.poses.len();
        let mut colors = Vec::with_capacity((self.sensors + 1) * n);
        let mut radii = Vec::with_capacity((self.sensors + 1) * n);
        let mut strips = Vec::with_capacity((self.sensors + 1) * n);
        let heading = LineStrip2D(vec![Vec2D([0.0, 0.0]), Vec2D([self.robot.radius_mm, 0.0])]);
        for (x, pose) in self.inputs_per_step().iter().zip(&self.poses) {
            // The heading's style, then each cone's: a strip's colour and width are per instance.
            colors.push(ROBOT_COLOR);
            radii.push(1.5);
            strips.push(heading.clone());
            for (a, angle) in x.iter().zip(&self.robot.sensor_angles_deg).take(self.sensors) {
                colors.push(activation_color(*a));
                radii.push(0.6 + 1.6 * a.clamp(0.0, 1.0));
                strips.push(cone(self.robot, *angle, self.cone_reach_mm(pose, *angle)));
            }
        }
        let columns = body_frames(&self.centers, &self.poses)?.chain(
            LineStrips2D::update_fields()
                .with_strips(strips)
                .with_colors(colors)
                .with_radii(radii)
                .columns(std::iter::repeat_n(self.sensors + 1, n))?,
        );
        self.rec.send_columns(self.e("robot/sensors"), [self.all_steps()], columns)
    }

    /// How far the cone of the sensor at `angle_deg` reaches from `pose`: to the nearest wall or
    /// fixed obstacle along its middle or either edge, at most the sensor's range.
    fn cone_reach_mm(&self, pose: &Pose, angle_deg: f32) -> f32 {
        let r = self.robot.radius_mm;
        let dir = pose.heading_rad + angle_deg.to_radians();
        let from = [pose.x_mm + r * dir.cos(), pose.y_mm + r * dir.sin()];
        [-CONE_HALF_ANGLE_RAD, 0.0, CONE_HALF_ANGLE_RAD]
            .iter()
            .map(|da| {
                rays::reach_mm(
                    self.env,
                    from,
                    [(dir + da).cos(), (dir + da).sin()],
                    self.robot.sensor_range_mm,
                )
            })
            .fold(self.robot.sensor_range_mm, f32::min)
    }

    /// The IR inputs at every step (zero at the start).
    fn inputs_per_step(&self) -> Vec<[f32; 8]> {
        std::iter::once([0.0; 8]).chain(self.life.steps.iter().map(|s| s.inputs)).collect()
    }

    /// The last positions at every step.
    fn trail(&self) -> rerun::RecordingStreamResult<()> {
        let c = &self.centers;
        let trails = (0..c.len()).map(|i| {
            LineStrip2D(c[i.saturating_sub(self.r.trail_steps)..=i].iter().map(|p| Vec2D(*p)).collect())
        });
        self.rec.send_columns(
            self.e("robot/trail"),
            [self.all_steps()],
            LineStrips2D::update_fields().with_strips(trails).columns_of_unit_batches()?,
        )
    }

    /// The IR inputs as bars S0…S7 on 0…1.
    fn inputs(&self) -> rerun::RecordingStreamResult<()> {
        let values: Vec<Vec<f32>> = self.inputs_per_step().iter().map(|x| x.to_vec()).collect();
        self.bars(life::INPUTS, "S", self.all_steps(), &values)
    }

    /// A set of readings (`part`, its sensors named `prefix`0, ...) as bars, one row of `values`
    /// per step of `steps`, with their frame.
    fn bars(
        &self,
        part: &str,
        prefix: &str,
        steps: TimeColumn,
        values: &[Vec<f32>],
    ) -> rerun::RecordingStreamResult<()> {
        let entity = paths::bars_of(&self.r.label, part);
        bars::log_bar_frame(self.rec, &entity, &bars::sensor_names(prefix, 8))?;
        self.rec.send_columns(entity, [steps], bars::bar_columns(values)?)
    }

    /// The net: its two sums as series, and its two outputs and the action they choose as
    /// states, one row per step lived.
    fn net(&self) -> rerun::RecordingStreamResult<()> {
        let steps = &self.life.steps;
        let sums: Vec<f64> = steps.iter().flat_map(|s| s.decision.net.map(f64::from)).collect();
        self.rec.send_columns(
            self.e(life::NET),
            [self.lived_steps()],
            Scalars::new(sums).columns(std::iter::repeat_n(2, steps.len()))?,
        )?;
        let bits = StateConfiguration::new().with_values(["1", "0"]).with_colors([0xE6E6E6FF, 0x3D4752FF]);
        for (j, part) in life::OUTPUTS.into_iter().enumerate() {
            let y: Vec<&str> = steps.iter().map(|s| if s.decision.outputs[j] { "1" } else { "0" }).collect();
            self.states(part, &bits, &y)?;
        }
        let actions = StateConfiguration::new()
            .with_values(Action::ALL.map(Action::name))
            .with_colors([0x3CB371FF, 0xE6503CFF, 0x50A0FFFF, 0xB070E0FF]);
        let chosen: Vec<&str> = steps.iter().map(|s| s.decision.action.name()).collect();
        self.states(life::ACTION, &actions, &chosen)
    }

    /// A state of each step lived (`per_step`, among `config`'s values), as a state timeline's
    /// lane: logged where it changes.
    fn states(
        &self,
        part: &str,
        config: &StateConfiguration,
        per_step: &[&str],
    ) -> rerun::RecordingStreamResult<()> {
        self.rec.log_static(self.e(part), config)?;
        let changes: Vec<(i64, &str)> = self
            .life
            .steps
            .iter()
            .zip(per_step)
            .enumerate()
            .filter(|(i, (_, state))| *i == 0 || per_step[i - 1] != **state)
            .map(|(_, (s, &state))| (s.step as i64, state))
            .collect();
        self.rec.send_columns(
            self.e(part),
            [TimeColumn::new_sequence(paths::STEP, changes.iter().map(|c| c.0))],
            StateChange::new().with_state(changes.iter().map(|c| c.1)).columns_of_unit_batches()?,
        )
    }

    /// A series of one value per step lived.
    fn series(&self, name: &str, values: Vec<f64>) -> rerun::RecordingStreamResult<()> {
        self.rec.send_columns(
            self.e(name),
            [self.lived_steps()],
            Scalars::new(values).columns_of_unit_batches()?,
        )
    }

    /// The score: each step's increment, and the cumulative fitness (over the maximum life, so its
    /// last value is the life's fitness).
    fn fitness(&self) -> rerun::RecordingStreamResult<()> {
        let steps = &self.life.steps;
        self.series("fitness/increment", steps.iter().map(|s| f64::from(s.increment)).collect())?;
        let max_life = self.life.life_steps.max(1) as f64;
        self.rec.send_columns(
            self.e(life::CUMULATIVE_FITNESS),
            [self.all_steps()],
            Scalars::new(std::iter::once(0.0).chain(steps.iter().map(|s| s.cumulative / max_life)))
                .columns_of_unit_batches()?,
        )
    }

    /// Moving obstacles, where they are at each step (they wait for the robot, so each life has
    /// its own).
    fn movers(&self) -> rerun::RecordingStreamResult<()> {
        let movers: Vec<(f32, [f32; 2])> = self
            .env
            .obstacles
            .iter()
            .filter_map(|o| match o {
                ObstacleSpec::Circle { center_mm, radius_mm, motion: Some(_), .. } => {
                    Some((*radius_mm, *center_mm))
                }
                _ => None,
            })
            .collect();
        if movers.is_empty() {
            return Ok(());
        }
        let at = std::iter::once(movers.iter().map(|m| m.1).collect::<Vec<_>>())
            .chain(self.life.steps.iter().map(|s| s.movers.clone()));
        let positions: Vec<[f32; 2]> =
            at.flat_map(|row| row.into_iter().map(|p| self.f.point(p[0], p[1]))).collect();
        self.rec.log_static(
            self.e("movers"),
            &Points2D::update_fields()
                .with_radii(movers.iter().map(|m| m.0))
                .with_class_ids([class::OBSTACLE])
                .with_show_labels(false),
        )?;
        self.rec.send_columns(
            self.e("movers"),
            [self.all_steps()],
            Points2D::update_fields()
                .with_positions(positions)
                .columns(std::iter::repeat_n(movers.len(), self.poses.len()))?,
        )
    }

    fn start_event(&self) -> Event {
        let start = self.life.start;
        let text = format!(
            "start at ({:.0}, {:.0}) mm, heading {:.0} deg · {}",
            start.x_mm,
            start.y_mm,
            start.heading_rad.to_degrees(),
            self.r.title,
        );
        (0, text, TextLogLevel::INFO)
    }

    /// Modular mode: battery, behaviour, ambient light, floor sensor; each recharge an event.
    fn modular(&self) -> rerun::RecordingStreamResult<Vec<Event>> {
        let steps = &self.life.steps;
        if steps.first().is_none_or(|s| s.battery.is_none()) {
            return Ok(Vec::new());
        }
        let base = series_name(&self.r.label);
        let capacity = steps.iter().filter_map(|s| s.battery.map(|b| b.level)).max().unwrap_or(0);
        self.rec.log_static(
            self.e(life::BATTERY_LEVEL),
            &SeriesLines::new().with_names([format!("{base}: battery (steps left)")]),
        )?;
        let of_battery = |pick: fn(&crate::sim::BatteryState) -> f64| -> Vec<f64> {
            steps.iter().map(|s| s.battery.as_ref().map_or(0.0, pick)).collect()
        };
        self.series(life::BATTERY_LEVEL, of_battery(|b| b.level as f64))?;
        let yes: [Vec<bool>; 3] = [
            steps.iter().map(|s| s.battery.is_some_and(|b| b.behaviour == Behaviour::Home)).collect(),
            steps.iter().map(|s| s.battery.is_some_and(|b| b.followed_light)).collect(),
            steps.iter().map(|s| s.floor > 0.5).collect(),
        ];
        for ((part, names, colors), yes) in BEHAVIOUR_STATES.into_iter().zip(yes) {
            let per_step: Vec<&str> = yes.iter().map(|&y| names[usize::from(!y)]).collect();
            self.states(part, &StateConfiguration::new().with_values(names).with_colors(colors), &per_step)?;
        }
        let light: Vec<Vec<f32>> = steps.iter().map(|s| s.light.to_vec()).collect();
        self.bars(life::LIGHT, "L", self.lived_steps(), &light)?;
        self.recharge_marks()?;
        Ok(steps
            .iter()
            .filter(|s| s.battery.is_some_and(|b| b.charged))
            .map(|s| {
                let text = format!(
                    "recharged at step {} at ({:.0}, {:.0}) mm: battery full ({capacity} steps) · {}",
                    s.step, s.pose.x_mm, s.pose.y_mm, self.r.title
                );
                (s.step as i64, text, TextLogLevel::INFO)
            })
            .collect())
    }

    /// A robot's log: the action it took as a lane beside the net's, and each step where they
    /// differ an event and a mark where it happened.
    fn taken(&self) -> rerun::RecordingStreamResult<Vec<Event>> {
        let Some(taken) = &self.r.taken else { return Ok(Vec::new()) };
        let steps = &self.life.steps;
        let mut names: Vec<&str> = Action::ALL.map(Action::name).to_vec();
        names.push("not logged");
        let config = StateConfiguration::new()
            .with_values(names)
            .with_colors([0x3CB371FF, 0xE6503CFF, 0x50A0FFFF, 0xB070E0FF, 0x3D4752FF]);
        let per_step: Vec<&str> = taken.iter().map(|a| a.map_or("not logged", Action::name)).collect();
        self.states(life::TAKEN, &config, &per_step)?;
        let differing: Vec<(&crate::sim::StepRecord, Action)> = steps
            .iter()
            .zip(taken)
            .filter_map(|(s, t)| t.filter(|a| *a != s.decision.action).map(|a| (s, a)))
            .collect();
        let marks: Vec<[f32; 2]> =
            differing.iter().map(|(s, _)| self.f.point(s.pose_before.x_mm, s.pose_before.y_mm)).collect();
        if !marks.is_empty() {
            self.rec.log_static(
                self.e(life::DIFFERENT),
                &Points2D::update_fields().with_radii([3.0]).with_colors([KILL_COLOR]),
            )?;
            // Row k holds the first k marks: each stays from the step it was made.
            let positions: Vec<[f32; 2]> =
                (1..=marks.len()).flat_map(|k| marks[..k].iter().copied()).collect();
            self.rec.send_columns(
                self.e(life::DIFFERENT),
                [TimeColumn::new_sequence(paths::STEP, differing.iter().map(|(s, _)| s.step as i64))],
                Points2D::update_fields().with_positions(positions).columns(1..=marks.len())?,
            )?;
        }
        Ok(differing
            .iter()
            .map(|(s, a)| {
                let text = format!(
                    "step {}: the robot took {}, the net decides {} (sums {:.3}, {:.3})",
                    s.step,
                    a.name(),
                    s.decision.action.name(),
                    s.decision.net[0],
                    s.decision.net[1]
                );
                (s.step as i64, text, TextLogLevel::WARN)
            })
            .collect())
    }

    /// Each recharge marked where it happened, from its step on: a green dot on the path.
    fn recharge_marks(&self) -> rerun::RecordingStreamResult<()> {
        let mut marks = Vec::new();
        let (mut steps, mut rows) = (Vec::new(), Vec::new());
        for s in self.life.steps.iter().filter(|s| s.battery.is_some_and(|b| b.charged)) {
            marks.push(self.f.point(s.pose.x_mm, s.pose.y_mm));
            steps.push(s.step as i64);
            rows.push(marks.len());
        }
        if marks.is_empty() {
            return Ok(());
        }
        self.rec.log_static(
            self.e(life::RECHARGES),
            &Points2D::update_fields().with_radii([5.0]).with_colors([RECHARGE_COLOR]),
        )?;
        // Row k holds the first k marks: each stays from the step it was made.
        let positions: Vec<[f32; 2]> = rows.iter().flat_map(|k| marks[..*k].iter().copied()).collect();
        self.rec.send_columns(
            self.e(life::RECHARGES),
            [TimeColumn::new_sequence(paths::STEP, steps)],
            Points2D::update_fields().with_positions(positions).columns(rows.iter().copied())?,
        )
    }

    /// The end: where and why it was killed (a mark, from that step on), and how the life went.
    fn end(&self) -> rerun::RecordingStreamResult<Vec<Event>> {
        let Some(last) = self.life.steps.last() else { return Ok(Vec::new()) };
        let mut events = Vec::new();
        let title = &self.r.title;
        if let Some(k) = last.kill {
            events.push((
                last.step as i64,
                format!("killed at step {} ({}) · {title}", last.step, k.name()),
                TextLogLevel::WARN,
            ));
            self.rec.send_columns(
                self.e("killed"),
                [TimeColumn::new_sequence(paths::STEP, [last.step as i64])],
                Points2D::update_fields()
                    .with_positions([self.f.point(last.pose.x_mm, last.pose.y_mm)])
                    .with_radii([self.robot.radius_mm * 0.6])
                    .with_colors([KILL_COLOR])
                    .columns_of_unit_batches()?,
            )?;
        }
        let o = &self.life.outcome;
        let text = format!(
            "lived {} steps, fitness {:.4}, {} blocked moves, {} recharges{} · {title}",
            o.steps_lived,
            o.fitness,
            o.collisions,
            o.charges,
            o.kill.map_or(String::new(), |k| format!(", killed ({})", k.name()))
        );
        events.push((last.step as i64, text, TextLogLevel::INFO));
        Ok(events)
    }

    /// The events, one chunk: the start, each recharge, a kill, the end; each led by whose it is
    /// (short: where a narrow panel cuts the text, the subject stays).
    fn events(&self, events: &[Event]) -> rerun::RecordingStreamResult<()> {
        let who = series_name(&self.r.label);
        self.rec.send_columns(
            self.e("events"),
            [TimeColumn::new_sequence(paths::STEP, events.iter().map(|ev| ev.0))],
            TextLog::update_fields()
                .with_many_text(events.iter().map(|ev| format!("{who}: {}", ev.1)))
                .with_many_level(events.iter().map(|ev| ev.2))
                .columns_of_unit_batches()?,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::series_name;

    #[test]
    fn a_replay_is_named_for_people_in_a_legend() {
        assert_eq!(series_name("env2/lives/avoider/life_001"), "avoider, life 1");
        assert_eq!(series_name("generation_050/rank_000"), "generation 50, rank 0");
        assert_eq!(series_name("after"), "after");
        assert_eq!(series_name("best_of_gen"), "best of gen");
    }
}
