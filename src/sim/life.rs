//! One robot life, stepped in the paper's order: sense, think, act, move, score, kill check.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::modular::{Battery, BatteryState, Behaviour, follow_light, light_contrast};
use super::robot::{Action, Motion, Pose};
use super::world::{Contact, World};
use crate::brain::{Decision, Genome, Perceptron};
use crate::error::InputError;
use crate::sensors::{NUM_SENSORS, SensorTables};
use crate::settings::{ActivationTerm, BlockedSpeeds, Noise, OneCellRule, Settings, SpeedDifference};
use crate::sim::EnvironmentSpec;

/// Why a life was ended early.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KillCause {
    /// One cell for the whole window, turning (every step, under the `pure` one-cell rule).
    Spinning,
    /// One cell for the whole window without turning (e.g. pushing a wall).
    Stuck,
    /// Two cells for the whole window, going back and forth between them.
    Oscillating,
    /// Modular mode: the battery ran out.
    BatteryEmpty,
}

impl KillCause {
    pub fn name(self) -> &'static str {
        match self {
            KillCause::Spinning => "spinning",
            KillCause::Stuck => "stuck",
            KillCause::Oscillating => "oscillating",
            KillCause::BatteryEmpty => "battery empty",
        }
    }
}

/// Everything a life needs that does not change during it: shared by every thread.
pub struct Sim {
    pub settings: Settings,
    pub environment: EnvironmentSpec,
    pub world: World,
    pub tables: SensorTables,
    motions: [Motion; 4],
    /// `V * sqrt(1 - dv)` of each action's commanded wheel speeds.
    speed_score: [f32; 4],
    sensor_directions_rad: [f32; NUM_SENSORS],
}

/// What one step did: enough to replay, plot and check it.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// 1 for the first step.
    pub step: usize,
    pub pose_before: Pose,
    pub pose: Pose,
    /// The net's inputs: used sensors' activations, frozen ones 0.
    pub inputs: [f32; NUM_SENSORS],
    pub decision: Decision,
    pub blocked: bool,
    pub increment: f32,
    pub cumulative: f64,
    pub kill: Option<KillCause>,
    /// Modular mode: the ambient light sensors, the floor sensor (1 on the charging area) and the
    /// battery after this step.
    pub light: [f32; NUM_SENSORS],
    pub floor: f32,
    pub battery: Option<BatteryState>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LifeOutcome {
    pub fitness: f64,
    pub steps_lived: usize,
    pub kill: Option<KillCause>,
    pub collisions: usize,
    /// Modular mode: how often the battery was refilled.
    #[serde(default)]
    pub charges: usize,
}

impl Sim {
    pub fn new(
        settings: Settings,
        environment: EnvironmentSpec,
        tables: SensorTables,
    ) -> Result<Sim, InputError> {
        let r = &settings.robot;
        // Every query is at the robot's own centre (its pose, or the pose a move would reach), so the
        // broad phase needs the objects within body radius plus sensor range (plus 1 mm for rounding).
        // Cells of a quarter of that list few objects a robot there cannot sense.
        let reach = r.radius_mm + tables.ir_range_mm().max(0.0) + 1.0;
        let world = World::new(&environment, reach, (reach / 4.0).max(5.0));
        let motions = Action::ALL.map(|a| Motion::of_action(a, r));
        let speed_score = motions.map(|m| {
            let vmax2 = 2.0 * r.v_max_mm_per_s;
            let v = (m.v_left_mm_per_s.abs() + m.v_right_mm_per_s.abs()) / vmax2;
            let dv = match settings.fitness.speed_difference {
                SpeedDifference::SignedDifference => (m.v_left_mm_per_s - m.v_right_mm_per_s).abs() / vmax2,
                SpeedDifference::PrintedSum => (m.v_left_mm_per_s + m.v_right_mm_per_s).abs() / vmax2,
            };
            v * (1.0 - dv.min(1.0)).sqrt()
        });
        let sensor_directions_rad = settings.robot.sensor_angles_deg.map(f32::to_radians);
        if settings.is_modular() && (environment.lamp.is_none() || environment.charging_area.is_none()) {
            return Err(InputError::Field {
                file: format!("environment `{}`", environment.name),
                field: "lamp, charging_area".into(),
                expected: "a [lamp] and a [charging_area] for the modular mode (env1 has both)".into(),
            });
        }
        let sim = Sim { settings, environment, world, tables, motions, speed_score, sensor_directions_rad };
        sim.check_free_pose_exists()?;
        Ok(sim)
    }

    pub fn speed_score(&self, a: Action) -> f32 {
        self.speed_score[a.index()]
    }

    /// A random collision-free start pose, by rejection.
    pub fn random_pose<R: Rng>(&self, rng: &mut R) -> Option<Pose> {
        let r = self.settings.robot.radius_mm;
        let clearance = self.settings.ga.start_clearance_mm;
        let (w, h) = (self.world.width_mm, self.world.height_mm);
        for _ in 0..self.settings.ga.start_pose_attempts {
            let x = r + rng.random::<f32>() * (w - 2.0 * r).max(0.0);
            let y = r + rng.random::<f32>() * (h - 2.0 * r).max(0.0);
            let heading = (rng.random::<f32>() * 2.0 - 1.0) * std::f32::consts::PI;
            let pose = Pose { x_mm: x, y_mm: y, heading_rad: heading };
            if self.world.is_free(&pose.position(), r, clearance) {
                return Some(pose);
            }
        }
        None
    }

    fn check_free_pose_exists(&self) -> Result<(), InputError> {
        let mut rng = crate::rng::stream(0, &[crate::rng::Stream::Check as u64]);
        match self.random_pose(&mut rng) {
            Some(_) => Ok(()),
            None => Err(InputError::Field {
                file: format!("environment `{}`", self.environment.name),
                field: "obstacles".into(),
                expected: format!(
                    "room for the robot (radius {} mm, clearance {} mm) somewhere in the arena: no free start pose \
                     was found in {} attempts; move or shrink obstacles, or lower ga.start_clearance_mm",
                    self.settings.robot.radius_mm,
                    self.settings.ga.start_clearance_mm,
                    self.settings.ga.start_pose_attempts
                ),
            }),
        }
    }

    /// Lives one whole life, calling `observe` after every step.
    pub fn live<R: Rng>(
        &self,
        genome: &Genome,
        start: Pose,
        rng: &mut R,
        mut observe: impl FnMut(&StepRecord),
    ) -> LifeOutcome {
        let mut life = Life::new(self, genome, start);
        while !life.finished() {
            let rec = life.step(rng);
            observe(&rec);
        }
        life.outcome()
    }
}

/// The IR inputs of a step; `nonzero` false when nothing was in range (every value +0), so that
/// thinking and scoring skip their sums, to the same result.
#[derive(Debug, Clone, Copy)]
struct Reading {
    values: [f32; NUM_SENSORS],
    nonzero: bool,
}

impl Reading {
    #[inline(always)]
    fn highest(&self) -> f32 {
        if self.nonzero { highest(&self.values) } else { 0.0 }
    }
}

/// What a step did beyond the life's own state.
struct Stepped {
    inputs: [f32; NUM_SENSORS],
    decision: Decision,
    blocked: bool,
    increment: f32,
    light: [f32; NUM_SENSORS],
    floor: bool,
    battery: Option<BatteryState>,
}

pub struct Life<'a> {
    sim: &'a Sim,
    net: Perceptron,
    pose: Pose,
    step: usize,
    sum: f64,
    collisions: usize,
    kill: Option<KillCause>,
    /// Contacts at the current pose, and at the candidate pose of a move.
    contacts: Vec<Contact>,
    candidate: Vec<Contact>,
    /// The sensed inputs at the current pose, when already known (after_move scoring).
    sensed: Option<Reading>,
    window: KillWindow,
    /// `(sin, cos)` of the current heading, recomputed only when it turns.
    heading_sin_cos: (f32, f32),
    battery: Option<Battery>,
    /// No battery, no noise, no lifetime learning, the activation term as sensed: the stages of
    /// most experiments' lives, stepped by a loop compiled for them alone.
    plain: bool,
}

impl<'a> Life<'a> {
    pub fn new(sim: &'a Sim, genome: &Genome, start: Pose) -> Life<'a> {
        let s = &sim.settings;
        let net = Perceptron::new(genome, &s.sensors.used, s.controller.threshold);
        let mut contacts = Vec::with_capacity(16);
        sim.world.contacts(&start.position(), s.robot.radius_mm, &mut contacts);
        Life {
            sim,
            net,
            pose: start,
            step: 0,
            sum: 0.0,
            collisions: 0,
            kill: None,
            contacts,
            candidate: Vec::with_capacity(16),
            sensed: None,
            window: KillWindow::new(s.kill.window_steps),
            heading_sin_cos: start.heading_rad.sin_cos(),
            battery: s.is_modular().then(|| Battery::new(&s.modular)),
            plain: !s.is_modular()
                && s.sensors.noise == Noise::None
                && !s.ga.lifetime_learning
                && s.fitness.activation_term == ActivationTerm::Sensed,
        }
    }

    pub fn pose(&self) -> Pose {
        self.pose
    }

    pub fn finished(&self) -> bool {
        self.kill.is_some() || self.step >= self.sim.settings.ga.life_steps
    }

    pub fn outcome(&self) -> LifeOutcome {
        LifeOutcome {
            // (f / steps) * (steps / max_life), Algorithm 1 step 5 with equation 6.
            fitness: self.sum / self.sim.settings.ga.life_steps as f64,
            steps_lived: self.step,
            kill: self.kill,
            collisions: self.collisions,
            charges: self.battery.as_ref().map_or(0, |b| b.charges),
        }
    }

    pub fn battery(&self) -> Option<&Battery> {
        self.battery.as_ref()
    }

    /// The ambient light sensors: the lamp through the light table, clipped, with the IR noise.
    fn sense_light<R: Rng>(&self, rng: &mut R) -> [f32; NUM_SENSORS] {
        let mut acc = [0.0f32; NUM_SENSORS];
        if let Some(lamp) = self.sim.environment.lamp_position() {
            let d = lamp - self.pose.position();
            let gap = d.norm() - self.sim.settings.robot.radius_mm;
            self.sim.tables.light.accumulate(gap, d.y.atan2(d.x) - self.pose.heading_rad, &mut acc);
        }
        let s = &self.sim.settings.sensors;
        for v in &mut acc {
            *v = add_noise(v.min(1.0), s.noise, s.noise_amplitude, rng);
        }
        acc
    }

    /// The floor sensor: 1 over the charging area (the robot's centre inside it), else 0.
    pub fn on_charger(&self) -> bool {
        self.sim.environment.charging_area.as_ref().is_some_and(|c| {
            let (dx, dy) = (self.pose.x_mm - c.center_mm[0], self.pose.y_mm - c.center_mm[1]);
            dx * dx + dy * dy <= c.radius_mm * c.radius_mm
        })
    }

    /// The IR activations at the current pose: AM rows summed, clipped to 1, noise, frozen inputs 0.
    #[inline(always)]
    fn sense<const PLAIN: bool, R: Rng>(&self, contacts: &[Contact], heading: f32, rng: &mut R) -> Reading {
        let mut acc = [0.0f32; NUM_SENSORS];
        let mut any = false;
        for c in contacts {
            let table = self.sim.tables.ir(c.table);
            any |= table.accumulate_with(c.gap_mm, || c.bearing_rad() - heading, &mut acc);
        }
        let s = &self.sim.settings.sensors;
        if PLAIN || s.noise == Noise::None {
            if !any {
                // Nothing in range: the clipped, masked sums would be +0 everywhere.
                return Reading { values: acc, nonzero: false };
            }
            // Sums of table rows are finite: a plain select clips as `min` would, without its NaN
            // handling, and vectorises.
            for (v, m) in acc.iter_mut().zip(&self.net.mask) {
                *v = if *v > 1.0 { 1.0 } else { *v } * m;
            }
        } else {
            for (v, m) in acc.iter_mut().zip(&self.net.mask) {
                *v = add_noise(v.min(1.0), s.noise, s.noise_amplitude, rng) * m;
            }
        }
        Reading { values: acc, nonzero: true }
    }

    /// One step with the action the net chooses.
    pub fn step<R: Rng>(&mut self, rng: &mut R) -> StepRecord {
        self.step_with(rng, |_, d| d.action)
    }

    /// One step whose action is `choose(inputs, the net's decision)`: how a fixed behaviour (the
    /// light follower, a test's scripted robot) takes over from the net.
    pub fn step_with<R: Rng>(
        &mut self,
        rng: &mut R,
        choose: impl FnOnce(&[f32; NUM_SENSORS], &Decision) -> Action,
    ) -> StepRecord {
        let pose_before = self.pose;
        let s = self.advance::<false, false, R>(rng, choose);
        StepRecord {
            step: self.step,
            pose_before,
            pose: self.pose,
            inputs: s.inputs,
            decision: s.decision,
            blocked: s.blocked,
            increment: s.increment,
            cumulative: self.sum,
            kill: self.kill,
            light: s.light,
            floor: f32::from(u8::from(s.floor)),
            battery: s.battery,
        }
    }

    /// Lives the rest of the life with the net's actions, unobserved: evaluation's path, where no
    /// step's record is built.
    pub fn run_to_end<R: Rng>(&mut self, rng: &mut R) {
        #[cfg(target_arch = "x86_64")]
        if x86_64_v3() {
            // SAFETY: the CPU was found at run time to have every feature `run_v3` enables.
            unsafe { self.run_v3(rng) };
            return;
        }
        self.run::<false, R>(rng);
    }

    /// The rest of the life, by the loop compiled for its stages (`SSE41`: see [`Life::advance`]).
    #[inline(always)]
    fn run<const SSE41: bool, R: Rng>(&mut self, rng: &mut R) {
        if self.plain {
            while !self.finished() {
                self.advance::<true, SSE41, R>(rng, |_, d| d.action);
            }
        } else {
            while !self.finished() {
                self.advance::<false, SSE41, R>(rng, |_, d| d.action);
            }
        }
    }

    /// [`Life::run`] compiled for x86-64-v3 CPUs (AVX2, BMI, SSE4 and the rest, but not FMA):
    /// the same IEEE operations in the same order in fewer instructions, so the same bits
    /// (`tests/golden.rs`, `tests/model.rs`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse3,ssse3,sse4.1,sse4.2,popcnt,avx,avx2,bmi1,bmi2,lzcnt,movbe")]
    fn run_v3<R: Rng>(&mut self, rng: &mut R) {
        self.run::<true, R>(rng);
    }

    /// The step itself, in the paper's order; what a record needs beyond the life's own state.
    /// `PLAIN` (see [`Life::plain`]) compiles the step without the stages such a life never takes
    /// and their branches and copies; any life may take `PLAIN = false`. `SSE41` only where the
    /// caller is compiled with SSE4.1 ([`Life::run_v3`]), for its one-instruction floor.
    #[inline(always)]
    fn advance<const PLAIN: bool, const SSE41: bool, R: Rng>(
        &mut self,
        rng: &mut R,
        choose: impl FnOnce(&[f32; NUM_SENSORS], &Decision) -> Action,
    ) -> Stepped {
        let sim = self.sim;
        let settings = &sim.settings;
        let radius = settings.robot.radius_mm;

        // Sense.
        // (A plain life scores the activation as sensed: it never keeps a reading for later.)
        let reading = match if PLAIN { None } else { self.sensed.take() } {
            Some(x) => x,
            None => self.sense::<PLAIN, R>(&self.contacts, self.pose.heading_rad, rng),
        };
        let inputs = reading.values;
        let light = if !PLAIN && self.battery.is_some() { self.sense_light(rng) } else { [0.0; NUM_SENSORS] };
        // Think: the net, or in homing mode the light follower when no obstacle is near.
        let mut decision = if reading.nonzero { self.net.decide(&inputs) } else { self.net.idle() };
        let mut followed_light = false;
        if let Some(battery) = self.battery.as_mut().filter(|_| !PLAIN) {
            let m = &settings.modular;
            let highest_ir = reading.highest();
            if battery.select() == Behaviour::Home
                && battery.clear_of_obstacles(highest_ir, m)
                && light_contrast(&light) > m.light_threshold
            {
                decision.action =
                    follow_light(&light, &sim.sensor_directions_rad, m.follow_dead_zone_deg.to_radians());
                followed_light = true;
            }
        }
        decision.action = choose(&inputs, &decision);
        // Act and move: the move is made only if the new pose overlaps nothing.
        let motion = &sim.motions[decision.action.index()];
        let target = motion.apply_with(&self.pose, self.heading_sin_cos);
        let blocked = sim.world.contacts(&target.position(), radius, &mut self.candidate);
        if blocked {
            self.collisions += 1;
        } else {
            if target.heading_rad != self.pose.heading_rad {
                self.heading_sin_cos = target.heading_rad.sin_cos();
            }
            self.pose = target;
            std::mem::swap(&mut self.contacts, &mut self.candidate);
        }
        self.step += 1;

        // Score.
        let highest = match settings.fitness.activation_term {
            _ if PLAIN => reading.highest(),
            ActivationTerm::Sensed => reading.highest(),
            ActivationTerm::AfterMove => {
                let after = self.sense::<PLAIN, R>(&self.contacts, self.pose.heading_rad, rng);
                self.sensed = Some(after);
                after.highest()
            }
        };
        let speed = if blocked && settings.fitness.blocked_speeds == BlockedSpeeds::Zero {
            0.0
        } else {
            sim.speed_score[decision.action.index()]
        };
        let increment = speed * (1.0 - highest);
        self.sum += f64::from(increment);
        if !PLAIN && settings.ga.lifetime_learning {
            self.net.learn(&inputs, &decision, increment, settings.ga.learning_rate);
        }

        // Kill check. The rule judges the evolved net: a step steered by the fixed light follower
        // (turning toward the lamp can take more steps than the window) starts the window afresh.
        if !PLAIN && followed_light {
            self.window.clear();
        } else if settings.kill.enabled {
            self.kill = self.kill_check::<SSE41>(decision.action);
        }

        // Modular mode: the battery drains; the floor sensor refills it on the charging area.
        let floor = !PLAIN && self.on_charger();
        let battery = match self.battery.as_mut().filter(|_| !PLAIN) {
            Some(b) => {
                let charged = b.after_step(floor, settings.modular.charge_while_avoiding);
                if b.is_empty() && self.kill.is_none() {
                    self.kill = Some(KillCause::BatteryEmpty);
                }
                Some(BatteryState { level: b.level, behaviour: b.behaviour, charged, followed_light })
            }
            None => None,
        };

        Stepped { inputs, decision, blocked, increment, light, floor, battery }
    }

    /// The window rule: the cells occupied after each of the last `window_steps` steps.
    #[inline(always)]
    fn kill_check<const SSE41: bool>(&mut self, action: Action) -> Option<KillCause> {
        let k = &self.sim.settings.kill;
        let cell = cell_key(
            cell_index::<SSE41>(self.pose.x_mm, k.cell_size_mm),
            cell_index::<SSE41>(self.pose.y_mm, k.cell_size_mm),
        );
        let turned = matches!(action, Action::TurnLeft | Action::TurnRight);
        let w = &mut self.window;
        w.push(cell, turned);
        // Only a full window spent in at most two cells can kill.
        if !w.full() || w.streak < w.len() {
            return None;
        }
        if w.cur_run >= w.len() {
            let turns = w.turns();
            return match k.one_cell {
                OneCellRule::Always if turns > 0 => Some(KillCause::Spinning),
                OneCellRule::Always => Some(KillCause::Stuck),
                OneCellRule::Pure if turns == w.len() => Some(KillCause::Spinning),
                OneCellRule::Pure if turns == 0 => Some(KillCause::Stuck),
                OneCellRule::Pure => None,
            };
        }
        (w.switches_in_window() >= k.oscillation_min_switches).then_some(KillCause::Oscillating)
    }
}

/// Whether this CPU has every feature [`Life::run_v3`] is compiled with (std caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
fn x86_64_v3() -> bool {
    use std::arch::is_x86_feature_detected as has;
    has!("sse3")
        && has!("ssse3")
        && has!("sse4.1")
        && has!("sse4.2")
        && has!("popcnt")
        && has!("avx")
        && has!("avx2")
        && has!("bmi1")
        && has!("bmi2")
        && has!("lzcnt")
        && has!("movbe")
}

/// The highest of the activations (all finite, 0 or more).
#[inline]
fn highest(x: &[f32; NUM_SENSORS]) -> f32 {
    let mut m = 0.0f32;
    for &v in x {
        if v > m {
            m = v;
        }
    }
    m
}

/// A cell's two indices as one comparable word.
#[inline]
fn cell_key(x: i32, y: i32) -> u64 {
    (u64::from(x as u32) << 32) | u64::from(y as u32)
}

/// The kill grid's cell of a coordinate: `floor(v / cell)`. `SSE41`: compiled for a CPU that
/// rounds in one instruction (the caller has SSE4.1 enabled); else without a libm call, by
/// truncation and a correction: the same integer either way.
#[inline(always)]
fn cell_index<const SSE41: bool>(v: f32, cell: f32) -> i32 {
    let q = v / cell;
    if SSE41 {
        return q.floor() as i32;
    }
    let t = q as i32;
    if (t as f32) > q { t - 1 } else { t }
}

/// The kill rule's memory of the last `window_steps` steps, kept so that a step costs the same few
/// instructions whatever the window's length: per-step flags (turned; left the previous step's
/// cell), and the streak of steps spent in the last two cells.
#[derive(Debug, Clone)]
struct KillWindow {
    len: usize,
    /// Steps pushed since the window was last emptied, at most `len`: it is full at `len`.
    filled: usize,
    flags: StepFlags,
    /// The last two distinct cells visited, `cur` the latest (both the first cell until a second).
    cur: u64,
    prev: u64,
    /// The length of the run of `cur` at the end.
    cur_run: usize,
    /// How many of the latest steps lie in `cur` or `prev`; 0 before the first step.
    streak: usize,
}

/// The window's per-step flags.
#[derive(Debug, Clone)]
enum StepFlags {
    /// A window of at most 64 steps (the paper's is 10): one bit a step, bit 0 the latest and bit
    /// `len - 1` the oldest, so a push is two shifts and a count is one `popcnt`.
    Bits { turned: u64, switched: u64, mask: u64 },
    /// A longer window: a ring with running counts. `head` is the slot the next step writes (once
    /// full, the oldest step's); `switches` counts the oldest step's switch too.
    Ring { flags: Vec<u8>, head: usize, turns: usize, switches: usize },
}

const TURNED: u8 = 1;
const SWITCHED: u8 = 2;

impl KillWindow {
    fn new(window_steps: usize) -> KillWindow {
        let len = window_steps.max(1);
        let flags = if len <= 64 {
            StepFlags::Bits { turned: 0, switched: 0, mask: u64::MAX >> (64 - len) }
        } else {
            StepFlags::Ring { flags: vec![0; len], head: 0, turns: 0, switches: 0 }
        };
        KillWindow { len, filled: 0, flags, cur: 0, prev: 0, cur_run: 0, streak: 0 }
    }

    fn len(&self) -> usize {
        self.len
    }

    fn full(&self) -> bool {
        self.filled == self.len
    }

    /// Empties the window in place (a light-following step does, every step of homing).
    fn clear(&mut self) {
        match &mut self.flags {
            StepFlags::Bits { turned, switched, .. } => (*turned, *switched) = (0, 0),
            StepFlags::Ring { flags, head, turns, switches } => {
                flags.fill(0);
                (*head, *turns, *switches) = (0, 0, 0);
            }
        }
        self.filled = 0;
        (self.cur, self.prev, self.cur_run, self.streak) = (0, 0, 0, 0);
    }

    #[inline(always)]
    fn push(&mut self, cell: u64, turned: bool) {
        let switched = self.streak > 0 && cell != self.cur;
        if self.streak == 0 {
            (self.cur, self.prev, self.cur_run, self.streak) = (cell, cell, 1, 1);
        } else if !switched {
            self.cur_run += 1;
            self.streak += 1;
        } else if cell == self.prev {
            (self.prev, self.cur, self.cur_run) = (self.cur, cell, 1);
            self.streak += 1;
        } else {
            self.streak = self.cur_run + 1;
            (self.prev, self.cur, self.cur_run) = (self.cur, cell, 1);
        }
        let was_full = self.full();
        self.filled = (self.filled + 1).min(self.len);
        match &mut self.flags {
            StepFlags::Bits { turned: t, switched: s, mask } => {
                *t = ((*t << 1) | u64::from(turned)) & *mask;
                *s = ((*s << 1) | u64::from(switched)) & *mask;
            }
            StepFlags::Ring { flags, head, turns, switches } => {
                if was_full {
                    let old = flags[*head];
                    *turns -= usize::from(old & TURNED != 0);
                    *switches -= usize::from(old & SWITCHED != 0);
                }
                flags[*head] = u8::from(turned) | (u8::from(switched) << 1);
                *turns += usize::from(turned);
                *switches += usize::from(switched);
                *head += 1;
                if *head == flags.len() {
                    *head = 0;
                }
            }
        }
    }

    /// Turning steps in the window.
    fn turns(&self) -> usize {
        match &self.flags {
            StepFlags::Bits { turned, .. } => turned.count_ones() as usize,
            StepFlags::Ring { turns, .. } => *turns,
        }
    }

    /// Cell changes between consecutive steps of a full window (the oldest step's own switch, from
    /// a step outside the window, not counted).
    fn switches_in_window(&self) -> usize {
        match &self.flags {
            StepFlags::Bits { switched, mask, .. } => (switched & (mask >> 1)).count_ones() as usize,
            StepFlags::Ring { flags, head, switches, .. } => {
                switches - usize::from(flags[*head] & SWITCHED != 0)
            }
        }
    }
}

/// Optional sensor noise after clipping, clipped again to [0, 1].
#[inline]
fn add_noise<R: Rng>(v: f32, noise: Noise, amplitude: f32, rng: &mut R) -> f32 {
    match noise {
        Noise::None => v,
        Noise::Uniform => (v + (rng.random::<f32>() * 2.0 - 1.0) * amplitude).clamp(0.0, 1.0),
        Noise::Gaussian => (v + gaussian(rng) * amplitude).clamp(0.0, 1.0),
    }
}

/// A standard normal draw (Box-Muller), from the life's own generator.
fn gaussian<R: Rng>(rng: &mut R) -> f32 {
    let u1 = rng.random::<f32>().max(f32::MIN_POSITIVE);
    let u2 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The window as a ring, whatever its length (the representation of windows over 64 steps).
    fn ring_window(len: usize) -> KillWindow {
        let mut w = KillWindow::new(len);
        w.flags = StepFlags::Ring { flags: vec![0; len], head: 0, turns: 0, switches: 0 };
        w
    }

    /// Both representations of the step flags count the same turns and switches after every step,
    /// for walks that stay in few cells (so full windows in one or two cells happen), with clears.
    #[test]
    fn bit_and_ring_windows_count_alike() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for len in [1, 2, 3, 10, 63, 64] {
            let (mut bits, mut ring) = (KillWindow::new(len), ring_window(len));
            assert!(matches!(bits.flags, StepFlags::Bits { .. }));
            let mut full_checks = 0;
            for step in 0..20_000 {
                if step % 5_000 == 4_999 {
                    bits.clear();
                    ring.clear();
                }
                let cell = rng.random_range(0..3u64);
                let turned = rng.random_bool(0.5);
                bits.push(cell, turned);
                ring.push(cell, turned);
                assert_eq!(bits.full(), ring.full(), "len {len}, step {step}");
                assert_eq!((bits.streak, bits.cur_run), (ring.streak, ring.cur_run));
                if bits.full() {
                    assert_eq!(bits.turns(), ring.turns(), "len {len}, step {step}");
                    assert_eq!(
                        bits.switches_in_window(),
                        ring.switches_in_window(),
                        "len {len}, step {step}"
                    );
                    full_checks += 1;
                }
            }
            assert!(full_checks > 10_000, "len {len}");
        }
        assert!(matches!(KillWindow::new(65).flags, StepFlags::Ring { .. }));
    }
}
