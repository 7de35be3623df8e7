//! One robot life, stepped in the paper's order: sense, think, act, move, score (and learn), kill
//! check, then the modular mode's battery. Each stage is a function of its own below.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::kill::{KillCause, KillWindow};
use super::modular::{Battery, BatteryState, Behaviour, follow_light, light_contrast};
use super::robot::{Motion, Pose};
use super::simulator::Sim;
use super::world::Contact;
use crate::brain::{Brain, Controller, Decision, Genome, Thought};
use crate::spec::{Action, ActivationTerm, BlockedSpeeds, NUM_SENSORS, Noise};

/// What one step did: enough to replay, plot and check it.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// 1 for the first step.
    pub step: usize,
    /// The pose at the start of the step.
    pub pose_before: Pose,
    /// The pose after the move (the same when it was blocked).
    pub pose: Pose,
    /// The net's inputs: used sensors' activations, frozen ones 0.
    pub inputs: [f32; NUM_SENSORS],
    /// Every sensor's activation before noise and the mask (the tables' rows summed, clipped to
    /// 1): what a noise-free robot reads, its count / 1023.
    pub sensed: [f32; NUM_SENSORS],
    /// The net's decision, its action replaced by the light follower's (or `choose`'s) when
    /// another behaviour drove.
    pub decision: Decision,
    /// The move would have overlapped an object or a wall, so it was not made.
    pub blocked: bool,
    /// The step's fitness increment, `V * sqrt(1 - dv) * (1 - i)`.
    pub increment: f32,
    /// The increments summed so far (over the maximum life, the fitness so far).
    pub cumulative: f64,
    /// Why the life was killed, on the step that killed it (its last).
    pub kill: Option<KillCause>,
    /// Modular mode: the ambient light sensors, the floor sensor (1 on the charging area) and the
    /// battery after this step.
    pub light: [f32; NUM_SENSORS],
    /// The floor sensor: 1 over the charging area, else 0.
    pub floor: f32,
    /// The battery after this step; None outside the modular mode.
    pub battery: Option<BatteryState>,
    /// The moving obstacles' centres after this step, in the world's order.
    pub movers: Vec<[f32; 2]>,
    /// A net beyond the perceptron: the context it read, and its hidden units' activations.
    pub thought: Thought,
}

/// How a life went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LifeOutcome {
    /// The life's fitness: the summed increments over the maximum life, in [0, 1].
    pub fitness: f64,
    /// Steps lived, the killing step included.
    pub steps_lived: usize,
    /// Why the life was ended early, if it was.
    pub kill: Option<KillCause>,
    /// How many moves were blocked.
    pub collisions: usize,
    /// Modular mode: how often the battery was refilled.
    #[serde(default)]
    pub charges: usize,
    /// What the life added up besides its fitness, when the settings' algorithm selects by it
    /// (`Algorithm::keeps_tally`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tally: Option<LifeTally>,
}

/// What a life adds up step by step besides its fitness: the sums from which selection over
/// several objectives (`ga::Objectives`) is computed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LifeTally {
    /// `V * sqrt(1 - dv)` a step: the fitness without its obstacle term.
    pub speed: f64,
    /// `1 - i` a step, `i` the highest IR activation.
    pub clearance: f64,
    /// `1 - V` a step, `V` the wheels' mean speed over `v_max`.
    pub effort_saved: f64,
    /// Kill-grid cells visited, of the arena's `cells`.
    pub cells_visited: u32,
    /// The arena's kill-grid cells.
    pub cells: u32,
    /// Where the life ended, as a share of the arena's width from its left wall.
    #[serde(default)]
    pub final_x: f32,
    /// Where the life ended, as a share of the arena's height from its bottom wall.
    #[serde(default)]
    pub final_y: f32,
}

/// The running tally of a life, with the cells it has visited (a bit each).
#[derive(Debug, Clone)]
struct Tally {
    sums: LifeTally,
    visited: Vec<u64>,
    columns: usize,
}

impl Tally {
    fn new(sim: &Sim) -> Tally {
        let cell = sim.khepera.kill.cell_size_mm;
        let columns = (sim.world.width_mm / cell).ceil().max(1.0) as usize;
        let rows = (sim.world.height_mm / cell).ceil().max(1.0) as usize;
        let cells = columns * rows;
        Tally {
            // At most `MAX_COVERAGE_CELLS` (checked when the simulator is built).
            sums: LifeTally { cells: cells as u32, ..LifeTally::default() },
            visited: vec![0; cells.div_ceil(64)],
            columns,
        }
    }

    fn visit(&mut self, pose: &Pose, cell_mm: f32) {
        let cells = self.sums.cells as usize;
        let (c, r) = ((pose.x_mm / cell_mm).max(0.0) as usize, (pose.y_mm / cell_mm).max(0.0) as usize);
        let i = (r * self.columns + c.min(self.columns - 1)).min(cells - 1);
        self.visited[i / 64] |= 1 << (i % 64);
    }

    fn sums(&self, end: Pose, world: &super::World) -> LifeTally {
        LifeTally {
            cells_visited: self.visited.iter().map(|w| w.count_ones()).sum(),
            final_x: (end.x_mm / world.width_mm).clamp(0.0, 1.0),
            final_y: (end.y_mm / world.height_mm).clamp(0.0, 1.0),
            ..self.sums
        }
    }
}

/// A whole life with every step kept ([`Sim::trajectory`]): what replays, recordings and figures
/// show.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// The start pose.
    pub start: Pose,
    /// Every step, in order.
    pub steps: Vec<StepRecord>,
    /// How the life went.
    pub outcome: LifeOutcome,
    /// The maximum life (`ga.life_steps`): the fitness is the score summed over it.
    pub life_steps: usize,
    /// The net's weights after each step, when lifetime learning changes them; else empty.
    pub weights: Vec<Genome>,
    /// The body and sensors the life had, as a replay draws them.
    pub robot: crate::spec::RobotSettings,
}

impl Sim {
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

    /// Lives one whole life and keeps every step: the same life as evaluation's for the same
    /// genome, start and generator.
    pub fn trajectory<R: Rng>(&self, genome: &Genome, start: Pose, rng: &mut R) -> Trajectory {
        let learning = self.settings.ga.lifetime_learning;
        let (mut steps, mut weights) = (Vec::with_capacity(self.settings.ga.life_steps), Vec::new());
        let mut life = Life::new(self, genome, start);
        while !life.finished() {
            steps.push(life.step(rng));
            if learning && let Some(w) = life.brain.weights() {
                weights.push(w);
            }
        }
        let life_steps = self.settings.ga.life_steps;
        Trajectory {
            start,
            steps,
            outcome: life.outcome(),
            life_steps,
            weights,
            robot: self.khepera.robot.clone(),
        }
    }
}

/// The IR inputs of a step; `nonzero` false when nothing was in range (every value +0), so that
/// thinking and scoring skip their sums, to the same result.
#[derive(Debug, Clone, Copy)]
struct Reading {
    values: [f32; NUM_SENSORS],
    nonzero: bool,
    /// Each sensor's activation before the noise and the mask: what a noise-free robot reads.
    sensed: [f32; NUM_SENSORS],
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
    sensed: [f32; NUM_SENSORS],
    decision: Decision,
    blocked: bool,
    increment: f32,
    light: [f32; NUM_SENSORS],
    floor: bool,
    battery: Option<BatteryState>,
}

/// A step turned (for the kill rule) when its heading changed by more than this: an action's turn,
/// or an arc of the wheels (continuous motors).
const TURN_RAD: f32 = std::f32::consts::PI / 180.0;

/// One life, stepped: its controller and its own state, each stage's state apart, and the scratch
/// buffers its steps reuse. The controller is a type parameter so that the paper's perceptron
/// (`Life<Perceptron>`) compiles into the step itself; `Life` (the [`Controller`] chosen at run
/// time) steps any.
pub struct Life<'a, B: Brain = Controller> {
    sim: &'a Sim,
    brain: B,
    body: Body,
    score: Score,
    window: KillWindow,
    battery: Option<Battery>,
    /// The moving obstacles, where this life has them.
    movers: Movers,
    /// The sums for selection over several objectives, when the settings' algorithm keeps them.
    tally: Option<Tally>,
    scratch: Scratch,
    /// No battery, no noise, no lifetime learning, no tally, the activation term as sensed: the
    /// stages of most experiments' lives, stepped by a loop compiled for them alone.
    plain: bool,
}

/// Where the body is.
struct Body {
    pose: Pose,
    /// `(sin, cos)` of the heading, recomputed only when it turns.
    heading_sin_cos: (f32, f32),
    /// Steps lived.
    step: usize,
}

/// How the life is scoring.
struct Score {
    sum: f64,
    collisions: usize,
    kill: Option<KillCause>,
}

/// How far each moving obstacle has travelled along its track, and the contacts with them added
/// to the still ones' (what the sensors read when there are moving obstacles).
struct Movers {
    travelled: Vec<f32>,
    contacts: Vec<Contact>,
}

impl Movers {
    fn any(&self) -> bool {
        !self.travelled.is_empty()
    }
}

/// What the steps reuse: the contacts at the current pose and at a move's candidate pose, a
/// reading already taken at the current pose (`after_move` scoring), what a general net thought
/// this step, and the simulator's sensor mask, kept beside them for the sensing loop.
struct Scratch {
    mask: [f32; NUM_SENSORS],
    contacts: Vec<Contact>,
    candidate: Vec<Contact>,
    sensed: Option<Reading>,
    /// The ambient light already read at the current pose ([`Life::observe`]).
    light_ahead: Option<[f32; NUM_SENSORS]>,
    thought: Thought,
}

impl<'a> Life<'a> {
    /// A life of `genome` under the settings' controller, from `start`.
    pub fn new(sim: &'a Sim, genome: &Genome, start: Pose) -> Life<'a> {
        let k = &sim.khepera;
        Life::with_brain(sim, Controller::new(genome, &k.controller, &k.sensors.used), start)
    }
}

impl Sim {
    /// One whole life of `genome` from `start`, unobserved: evaluation's path, the paper's
    /// perceptron compiled into the step.
    pub fn live_to_end<R: Rng>(&self, genome: &Genome, start: Pose, rng: &mut R) -> LifeOutcome {
        self.live_to_end_at(genome, start, rng).0
    }

    /// [`Sim::live_to_end`], and the pose the life ended at (what a behaviour descriptor reads).
    pub fn live_to_end_at<R: Rng>(&self, genome: &Genome, start: Pose, rng: &mut R) -> (LifeOutcome, Pose) {
        let k = &self.khepera;
        match Controller::new(genome, &k.controller, &k.sensors.used) {
            Controller::Perceptron(p) => {
                let mut life = Life::with_brain(self, p, start);
                life.run_to_end(rng);
                (life.outcome(), life.pose())
            }
            net => {
                let mut life = Life::with_brain(self, net, start);
                life.run_to_end(rng);
                (life.outcome(), life.pose())
            }
        }
    }
}

impl<'a, B: Brain> Life<'a, B> {
    /// A life driven by `brain`, from `start`.
    pub fn with_brain(sim: &'a Sim, brain: B, start: Pose) -> Life<'a, B> {
        let (s, k) = (&sim.settings, &sim.khepera);
        let mut contacts = Vec::with_capacity(16);
        sim.world.contacts(&start.position(), k.robot.radius_mm, &mut contacts);
        let tally = s.ga.algorithm.keeps_tally().then(|| Tally::new(sim));
        Life {
            sim,
            plain: brain.is_perceptron()
                && sim.world.movers.is_empty()
                && tally.is_none()
                && !s.is_modular()
                && k.sensors.noise == Noise::None
                && !s.ga.lifetime_learning
                && k.fitness.activation_term == ActivationTerm::Sensed,
            brain,
            body: Body { pose: start, heading_sin_cos: start.heading_rad.sin_cos(), step: 0 },
            score: Score { sum: 0.0, collisions: 0, kill: None },
            window: KillWindow::new(k.kill.window_steps),
            battery: s.is_modular().then(|| Battery::new(&k.modular)),
            movers: Movers { travelled: vec![0.0; sim.world.movers.len()], contacts: Vec::new() },
            tally,
            scratch: Scratch {
                mask: sim.input_mask,
                contacts,
                candidate: Vec::with_capacity(16),
                sensed: None,
                light_ahead: None,
                thought: Thought::default(),
            },
        }
    }

    /// The brain, to set an outside agent's next decision ([`crate::brain::Pilot`]).
    pub fn brain_mut(&mut self) -> &mut B {
        &mut self.brain
    }

    /// The robot's pose now.
    pub fn pose(&self) -> Pose {
        self.body.pose
    }

    /// The life is over: killed, or it has lived the maximum life.
    pub fn finished(&self) -> bool {
        self.score.kill.is_some() || self.body.step >= self.sim.settings.ga.life_steps
    }

    /// How the life has gone so far (whole once it is finished).
    pub fn outcome(&self) -> LifeOutcome {
        LifeOutcome {
            // (f / steps) * (steps / max_life), Algorithm 1 step 5 with equation 6.
            fitness: self.score.sum / self.sim.settings.ga.life_steps as f64,
            steps_lived: self.body.step,
            kill: self.score.kill,
            collisions: self.score.collisions,
            charges: self.battery.as_ref().map_or(0, |b| b.charges),
            tally: self.tally.as_ref().map(|t| t.sums(self.pose(), &self.sim.world)),
        }
    }

    /// The battery, in the modular mode.
    pub fn battery(&self) -> Option<&Battery> {
        self.battery.as_ref()
    }

    /// The floor sensor: 1 over the charging area (the robot's centre inside it), else 0.
    pub fn on_charger(&self) -> bool {
        self.sim.environment.charging_area.as_ref().is_some_and(|c| {
            let (dx, dy) = (self.body.pose.x_mm - c.center_mm[0], self.body.pose.y_mm - c.center_mm[1]);
            dx * dx + dy * dy <= c.radius_mm * c.radius_mm
        })
    }

    /// What the robot senses before its next step: the IR inputs (frozen sensors 0) and, in the
    /// modular mode, the ambient light. The next step senses nothing again but uses this reading,
    /// so a life observed before every step is the same life, draw for draw: how an agent outside
    /// (Python's vector environment) chooses each action from what the robot senses.
    pub fn observe<R: Rng>(&mut self, rng: &mut R) -> ([f32; NUM_SENSORS], [f32; NUM_SENSORS]) {
        let (reading, light) = self.sense::<false, R>(rng);
        self.scratch.sensed = Some(reading);
        if self.battery.is_some() {
            self.scratch.light_ahead = Some(light);
        }
        (reading.values, light)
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
        let pose_before = self.body.pose;
        let s = self.advance::<false, false, R>(rng, choose);
        StepRecord {
            step: self.body.step,
            pose_before,
            pose: self.body.pose,
            inputs: s.inputs,
            sensed: s.sensed,
            decision: s.decision,
            blocked: s.blocked,
            increment: s.increment,
            cumulative: self.score.sum,
            kill: self.score.kill,
            light: s.light,
            floor: f32::from(u8::from(s.floor)),
            battery: s.battery,
            movers: self
                .sim
                .world
                .movers
                .iter()
                .zip(&self.movers.travelled)
                .map(|(m, t)| m.center(*t).into())
                .collect(),
            thought: std::mem::take(&mut self.scratch.thought),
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
        self.run_portable(rng);
    }

    /// The rest of the life by the loop compiled for any CPU of the target.
    fn run_portable<R: Rng>(&mut self, rng: &mut R) {
        self.run::<false, R>(rng);
    }

    /// [`Life::run`] compiled for x86-64-v3 CPUs (AVX2, BMI, SSE4 and the rest, but not FMA):
    /// the same IEEE operations in the same order in fewer instructions, so the same bits (the
    /// unit test below and `tests/it/golden.rs`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse3,ssse3,sse4.1,sse4.2,popcnt,avx,avx2,bmi1,bmi2,lzcnt,movbe")]
    fn run_v3<R: Rng>(&mut self, rng: &mut R) {
        self.run::<true, R>(rng);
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

    /// One step, stage by stage in the paper's order. `PLAIN` (see [`Life::plain`]) compiles the
    /// step without the stages such a life never takes and their branches and copies; any life
    /// may take `PLAIN = false`. `SSE41` only where the caller is compiled with SSE4.1
    /// ([`Life::run_v3`]), for its one-instruction floor.
    #[inline(always)]
    fn advance<const PLAIN: bool, const SSE41: bool, R: Rng>(
        &mut self,
        rng: &mut R,
        choose: impl FnOnce(&[f32; NUM_SENSORS], &Decision) -> Action,
    ) -> Stepped {
        let (reading, light) = self.sense::<PLAIN, R>(rng);
        let (decision, followed_light) = self.think::<PLAIN>(&reading, &light, choose);
        let (target, turned) = self.act::<PLAIN>(&decision);
        let blocked = self.move_to::<PLAIN>(target);
        let increment = self.score::<PLAIN, R>(&reading, &decision, blocked, rng);
        self.learn::<PLAIN>(&reading.values, &decision, increment);
        self.check_kill::<PLAIN, SSE41>(turned, followed_light);
        let (floor, battery) = self.drain_battery::<PLAIN>(followed_light);
        Stepped {
            inputs: reading.values,
            sensed: reading.sensed,
            decision,
            blocked,
            increment,
            light,
            floor,
            battery,
        }
    }

    /// Sense: the IR inputs at the current pose (kept from the last step's scoring when it sensed
    /// there already), and in modular mode the ambient light.
    #[inline(always)]
    fn sense<const PLAIN: bool, R: Rng>(&mut self, rng: &mut R) -> (Reading, [f32; NUM_SENSORS]) {
        // A plain life scores the activation as sensed: it never keeps a reading for later.
        let heading = self.body.pose.heading_rad;
        let reading = match if PLAIN { None } else { self.scratch.sensed.take() } {
            Some(x) => x,
            None if !PLAIN && self.movers.any() => {
                self.gather_movers();
                self.read_ir::<PLAIN, R>(&self.movers.contacts, heading, rng)
            }
            None => self.read_ir::<PLAIN, R>(&self.scratch.contacts, heading, rng),
        };
        let light = match self.battery {
            Some(_) if !PLAIN => self.scratch.light_ahead.take().unwrap_or_else(|| self.read_light(rng)),
            _ => [0.0; NUM_SENSORS],
        };
        (reading, light)
    }

    /// Think: the net's decision, or in homing mode the light follower's action when no obstacle
    /// is near; then `choose` has the last word. True as the second value when the light led.
    #[inline(always)]
    fn think<const PLAIN: bool>(
        &mut self,
        reading: &Reading,
        light: &[f32; NUM_SENSORS],
        choose: impl FnOnce(&[f32; NUM_SENSORS], &Decision) -> Action,
    ) -> (Decision, bool) {
        let mut decision = self.brain.think(&reading.values, reading.nonzero, &mut self.scratch.thought);
        let mut followed_light = false;
        if let Some(battery) = self.battery.as_mut().filter(|_| !PLAIN) {
            let m = &self.sim.khepera.modular;
            if battery.select() == Behaviour::Home
                && battery.clear_of_obstacles(reading.highest(), m)
                && light_contrast(light) > m.light_threshold
            {
                decision.action =
                    follow_light(light, &self.sim.sensor_directions_rad, m.follow_dead_zone_deg.to_radians());
                decision.wheels = None;
                followed_light = true;
            }
        }
        let chosen = choose(&reading.values, &decision);
        if chosen != decision.action {
            // Another behaviour took over: it drives by its action.
            decision.wheels = None;
        }
        decision.action = chosen;
        (decision, followed_light)
    }

    /// Act: the motors turn the wheels for one step, at the action's speeds or the net's own (for
    /// continuous motors); the pose it reaches, and whether it turns.
    #[inline(always)]
    fn act<const PLAIN: bool>(&self, decision: &Decision) -> (Pose, bool) {
        match decision.wheels.filter(|_| !PLAIN) {
            None => {
                let target = self.sim.motions[decision.action.index()]
                    .apply_with(&self.body.pose, self.body.heading_sin_cos);
                (target, matches!(decision.action, Action::TurnLeft | Action::TurnRight))
            }
            Some([left, right]) => {
                let r = &self.sim.khepera.robot;
                let v = r.v_max_mm_per_s;
                let motion = Motion::arc(left * v, right * v, r.wheel_base_mm, r.step_secs);
                (
                    motion.apply_with(&self.body.pose, self.body.heading_sin_cos),
                    motion.turn_rad.abs() > TURN_RAD,
                )
            }
        }
    }

    /// Move: the body goes to `target` unless it would overlap an object or a wall, in which case
    /// it stays (a blocked move); then the moving obstacles move. True when blocked.
    #[inline(always)]
    fn move_to<const PLAIN: bool>(&mut self, target: Pose) -> bool {
        let sim = self.sim;
        let radius = sim.khepera.robot.radius_mm;
        let mut blocked = sim.world.contacts(&target.position(), radius, &mut self.scratch.candidate);
        if !PLAIN && self.movers.any() {
            let mut near = Vec::with_capacity(self.movers.travelled.len());
            blocked |=
                sim.world.mover_contacts(&target.position(), radius, &self.movers.travelled, &mut near);
        }
        if blocked {
            self.score.collisions += 1;
        } else {
            if target.heading_rad != self.body.pose.heading_rad {
                self.body.heading_sin_cos = target.heading_rad.sin_cos();
            }
            self.body.pose = target;
            std::mem::swap(&mut self.scratch.contacts, &mut self.scratch.candidate);
        }
        if !PLAIN && self.movers.any() {
            self.move_obstacles();
        }
        self.body.step += 1;
        blocked
    }

    /// The moving obstacles each travel a step along their track, unless the new position would
    /// overlap the robot's body: then that one waits (an obstacle never pushes into the robot).
    fn move_obstacles(&mut self) {
        let sim = self.sim;
        let (p, radius, dt) =
            (self.body.pose.position(), sim.khepera.robot.radius_mm, sim.khepera.robot.step_secs);
        for (m, travelled) in sim.world.movers.iter().zip(self.movers.travelled.iter_mut()) {
            let next = *travelled + m.motion.speed_mm_per_s() * dt;
            if (m.center(next) - p).norm() >= m.radius_mm + radius {
                *travelled = next;
            }
        }
    }

    /// The contacts at the current pose with the moving obstacles' added, into `with_movers`.
    fn gather_movers(&mut self) {
        let Movers { travelled, contacts } = &mut self.movers;
        contacts.clone_from(&self.scratch.contacts);
        let radius = self.sim.khepera.robot.radius_mm;
        self.sim.world.mover_contacts(&self.body.pose.position(), radius, travelled, contacts);
    }

    /// Score: `V * sqrt(1 - dv) * (1 - i)` added to the life's sum; the step's increment.
    #[inline(always)]
    fn score<const PLAIN: bool, R: Rng>(
        &mut self,
        reading: &Reading,
        decision: &Decision,
        blocked: bool,
        rng: &mut R,
    ) -> f32 {
        let settings = &self.sim.khepera;
        let heading = self.body.pose.heading_rad;
        let highest = match settings.fitness.activation_term {
            _ if PLAIN => reading.highest(),
            ActivationTerm::Sensed => reading.highest(),
            ActivationTerm::AfterMove if self.movers.any() => {
                self.gather_movers();
                let after = self.read_ir::<PLAIN, R>(&self.movers.contacts, heading, rng);
                self.scratch.sensed = Some(after);
                after.highest()
            }
            ActivationTerm::AfterMove => {
                let after = self.read_ir::<PLAIN, R>(&self.scratch.contacts, heading, rng);
                self.scratch.sensed = Some(after);
                after.highest()
            }
        };
        let speed = if blocked && settings.fitness.blocked_speeds == BlockedSpeeds::Zero {
            0.0
        } else if let Some(wheels) = decision.wheels.filter(|_| !PLAIN) {
            self.sim.wheel_score(wheels)
        } else {
            self.sim.speed_score[decision.action.index()]
        };
        let increment = speed * (1.0 - highest);
        self.score.sum += f64::from(increment);
        if let Some(t) = self.tally.as_mut().filter(|_| !PLAIN) {
            // The wheels' mean speed as a fraction of v_max: the four actions drive at full speed.
            let effort = match decision.wheels {
                _ if blocked && settings.fitness.blocked_speeds == BlockedSpeeds::Zero => 0.0,
                Some([left, right]) => (left.abs() + right.abs()) / 2.0,
                None => 1.0,
            };
            t.sums.speed += f64::from(speed);
            t.sums.clearance += f64::from(1.0 - highest);
            t.sums.effort_saved += f64::from(1.0 - effort);
            t.visit(&self.body.pose, settings.kill.cell_size_mm);
        }
        increment
    }

    /// Lifetime learning, when the experimenter turns it on: the life's copy of the weights moves
    /// with the step's score (the genome is untouched).
    #[inline(always)]
    fn learn<const PLAIN: bool>(&mut self, inputs: &[f32; NUM_SENSORS], decision: &Decision, increment: f32) {
        let ga = &self.sim.settings.ga;
        if !PLAIN && ga.lifetime_learning {
            self.brain.learn(inputs, decision, increment, ga.learning_rate);
        }
    }

    /// Kill check: the window rule (`kill.rs`) on where the step ended. It judges the evolved net:
    /// a step steered by the fixed light follower (turning toward the lamp can take more steps
    /// than the window) starts the window afresh.
    #[inline(always)]
    fn check_kill<const PLAIN: bool, const SSE41: bool>(&mut self, turned: bool, followed_light: bool) {
        let k = &self.sim.khepera.kill;
        if !PLAIN && followed_light {
            self.window.clear();
        } else if k.enabled {
            let p = &self.body.pose;
            self.score.kill = self.window.judge::<SSE41>(k, p.x_mm, p.y_mm, turned);
        }
    }

    /// Modular mode: the battery drains a step; the floor sensor refills it on the charging area.
    #[inline(always)]
    fn drain_battery<const PLAIN: bool>(&mut self, followed_light: bool) -> (bool, Option<BatteryState>) {
        let floor = !PLAIN && self.on_charger();
        let battery = match self.battery.as_mut().filter(|_| !PLAIN) {
            Some(b) => {
                let charged = b.after_step(floor, self.sim.khepera.modular.charge_while_avoiding);
                if b.is_empty() && self.score.kill.is_none() {
                    self.score.kill = Some(KillCause::BatteryEmpty);
                }
                Some(BatteryState { level: b.level, behaviour: b.behaviour, charged, followed_light })
            }
            None => None,
        };
        (floor, battery)
    }

    /// The IR activations at the current pose: AM rows summed, clipped to 1, noise, frozen inputs 0.
    #[inline(always)]
    fn read_ir<const PLAIN: bool, R: Rng>(&self, contacts: &[Contact], heading: f32, rng: &mut R) -> Reading {
        let mut acc = [0.0f32; NUM_SENSORS];
        let mut any = false;
        for c in contacts {
            let table = self.sim.tables.ir(c.table);
            any |= table.accumulate_with(c.gap_mm, || c.bearing_rad() - heading, &mut acc);
        }
        let s = &self.sim.khepera.sensors;
        if PLAIN || s.noise == Noise::None {
            if !any {
                // Nothing in range: the clipped, masked sums would be +0 everywhere.
                return Reading { values: acc, nonzero: false, sensed: acc };
            }
            // Sums of table rows are finite: a plain select clips as `min` would, without its NaN
            // handling, and vectorises.
            let mut sensed = acc;
            for ((v, m), clean) in acc.iter_mut().zip(&self.scratch.mask).zip(&mut sensed) {
                *clean = if *v > 1.0 { 1.0 } else { *v };
                *v = *clean * m;
            }
            return Reading { values: acc, nonzero: true, sensed };
        }
        let mut sensed = acc;
        for ((v, m), clean) in acc.iter_mut().zip(&self.scratch.mask).zip(&mut sensed) {
            *clean = v.min(1.0);
            *v = add_noise(*clean, s.noise, s.noise_amplitude, rng) * m;
        }
        Reading { values: acc, nonzero: true, sensed }
    }

    /// The ambient light sensors: the lamp through the light table, clipped, with the IR noise.
    fn read_light<R: Rng>(&self, rng: &mut R) -> [f32; NUM_SENSORS] {
        let mut acc = [0.0f32; NUM_SENSORS];
        if let Some(lamp) = self.sim.environment.lamp_position() {
            let d = lamp - self.body.pose.position();
            let gap = d.norm() - self.sim.khepera.robot.radius_mm;
            self.sim.tables.light.accumulate(gap, d.y.atan2(d.x) - self.body.pose.heading_rad, &mut acc);
        }
        let s = &self.sim.khepera.sensors;
        for v in &mut acc {
            *v = add_noise(v.min(1.0), s.noise, s.noise_amplitude, rng);
        }
        acc
    }
}

/// Whether this CPU has every feature [`Life::run_v3`] is compiled with (std caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn x86_64_v3() -> bool {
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
pub(super) fn highest(x: &[f32; NUM_SENSORS]) -> f32 {
    let mut m = 0.0f32;
    for &v in x {
        if v > m {
            m = v;
        }
    }
    m
}

/// Optional sensor noise after clipping, clipped again to [0, 1].
#[inline]
fn add_noise<R: Rng>(v: f32, noise: Noise, amplitude: f32, rng: &mut R) -> f32 {
    match noise {
        Noise::None => v,
        Noise::Uniform => (v + (rng.random::<f32>() * 2.0 - 1.0) * amplitude).clamp(0.0, 1.0),
        Noise::Gaussian => (v + crate::rng::standard_normal(rng) * amplitude).clamp(0.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream};
    use crate::spec::{EnvironmentSource, Mode, Settings};

    /// Net `i` of stream `seed`: a perceptron's genes drawn from -1..1.
    fn random_net(seed: u64, i: u64) -> Genome {
        let mut genes = stream(seed, &[Stream::Test as u64, i]);
        Genome((0..crate::brain::GENOME_LEN).map(|_| genes.random::<f32>() * 2.0 - 1.0).collect())
    }

    /// Evaluation's loop as this CPU runs it (the x86-64-v3 copy where it has AVX2) and the
    /// portable loop live the same lives to the bit, for random nets in every stage combination,
    /// with the kill rule on and (for whole lives) off: the portable one is what other CPUs run.
    #[test]
    fn the_portable_loop_lives_the_same_lives_as_the_chosen_one() {
        let mut checked = 0;
        let cases =
            [("env2", false, Noise::None), ("env3", false, Noise::Gaussian), ("env1", true, Noise::None)];
        for ((env, modular, noise), kill) in cases.into_iter().flat_map(|c| [(c, true), (c, false)]) {
            let mut settings = Settings::defaults().unwrap();
            settings.khepera_mut().unwrap().environment = EnvironmentSource::Named(env.into());
            settings.khepera_mut().unwrap().sensors.noise = noise;
            settings.khepera_mut().unwrap().kill.enabled = kill;
            if modular {
                settings.khepera_mut().unwrap().mode = Mode::Modular;
            }
            let sim = Sim::from_settings(settings).unwrap();
            for i in 0..40u64 {
                let genome = random_net(11, i);
                let mut draws = stream(12, &[Stream::Test as u64, i]);
                let Some(start) = sim.random_pose(&mut draws) else { continue };
                let (mut chosen, mut portable) =
                    (Life::new(&sim, &genome, start), Life::new(&sim, &genome, start));
                let (mut rng_chosen, mut rng_portable) = (draws.clone(), draws);
                chosen.run_to_end(&mut rng_chosen);
                portable.run_portable(&mut rng_portable);
                let (a, b) = (chosen.outcome(), portable.outcome());
                assert_eq!(a.fitness.to_bits(), b.fitness.to_bits(), "{env}, net {i}: {a:?} vs {b:?}");
                assert_eq!(a, b, "{env}, net {i}");
                assert_eq!(chosen.pose(), portable.pose(), "{env}, net {i}");
                checked += a.steps_lived;
            }
        }
        assert!(checked > 50_000, "the lives are long enough to compare: {checked} steps");
    }

    /// A life observed before every step (as an agent outside it sees the robot) is the same life,
    /// step for step and draw for draw, as one that is not: with noise, the modular mode's light,
    /// moving obstacles and scoring after the move, where a reading is kept between steps.
    #[test]
    fn observing_before_each_step_changes_nothing() {
        let cases = [
            ("env3", Mode::ObstacleAvoidance, Noise::Gaussian, ActivationTerm::Sensed),
            ("env1", Mode::Modular, Noise::Gaussian, ActivationTerm::Sensed),
            ("env4", Mode::ObstacleAvoidance, Noise::None, ActivationTerm::AfterMove),
        ];
        let mut observed_steps = 0;
        for ((env, mode, noise, term), kill) in cases.into_iter().flat_map(|c| [(c, true), (c, false)]) {
            let mut settings = Settings::defaults().unwrap();
            settings.khepera_mut().unwrap().environment = EnvironmentSource::Named(env.into());
            let k = settings.khepera_mut().unwrap();
            (k.mode, k.sensors.noise, k.fitness.activation_term) = (mode, noise, term);
            settings.khepera_mut().unwrap().kill.enabled = kill;
            let sim = Sim::from_settings(settings).unwrap();
            for i in 0..10u64 {
                let genome = random_net(13, i);
                let mut draws = stream(14, &[Stream::Test as u64, i]);
                let Some(start) = sim.random_pose(&mut draws) else { continue };
                let (mut plain, mut observed) =
                    (Life::new(&sim, &genome, start), Life::new(&sim, &genome, start));
                let (mut rng_plain, mut rng_observed) = (draws.clone(), draws);
                while !plain.finished() {
                    let (ir, light) = observed.observe(&mut rng_observed);
                    let (a, b) = (plain.step(&mut rng_plain), observed.step(&mut rng_observed));
                    assert_eq!((ir, light), (b.inputs, b.light), "{env}, net {i}, step {}", a.step);
                    assert_eq!(a, b, "{env}, net {i}, step {}", a.step);
                    observed_steps += 1;
                }
                assert!(observed.finished());
                assert_eq!(plain.outcome(), observed.outcome(), "{env}, net {i}");
            }
        }
        assert!(observed_steps > 1_000, "lives long enough to compare: {observed_steps} steps");
    }

    /// A pilot told, step by step, what the net would choose from the observed inputs lives the
    /// net's own life: what an agent outside (Python's vector environment) drives is the model.
    #[test]
    fn a_pilot_given_the_nets_choices_lives_the_nets_life() {
        use crate::brain::{Brain, Pilot};
        for (env, mode) in [("env2", Mode::ObstacleAvoidance), ("env1", Mode::Modular)] {
            let mut settings = Settings::defaults().unwrap();
            settings.khepera_mut().unwrap().environment = EnvironmentSource::Named(env.into());
            settings.khepera_mut().unwrap().mode = mode;
            let sim = Sim::from_settings(settings).unwrap();
            let s = &sim.settings;
            for i in 0..10u64 {
                let genome = random_net(15, i);
                let mut net = Controller::new(
                    &genome,
                    &s.khepera().unwrap().controller,
                    &s.khepera().unwrap().sensors.used,
                );
                let mut draws = stream(16, &[Stream::Test as u64, i]);
                let Some(start) = sim.random_pose(&mut draws) else { continue };
                let (mut rng_net, mut rng_pilot) = (draws.clone(), draws);
                let mut own = Life::new(&sim, &genome, start);
                let mut piloted = Life::with_brain(&sim, Pilot::new(), start);
                while !own.finished() {
                    let (inputs, _) = piloted.observe(&mut rng_pilot);
                    let any = inputs.iter().any(|v| *v != 0.0);
                    piloted.brain_mut().take(net.think(&inputs, any, &mut Thought::default()).action);
                    let (a, b) = (own.step(&mut rng_net), piloted.step(&mut rng_pilot));
                    assert_eq!((a.pose, a.increment, a.kill), (b.pose, b.increment, b.kill), "{env} net {i}");
                }
                assert!(piloted.finished(), "{env} net {i}");
                assert_eq!(own.outcome(), piloted.outcome(), "{env} net {i}");
            }
        }
    }
}
