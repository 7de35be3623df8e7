//! The maze task (`task = "maze"`): Kheperax's / libfastsim's maze robot, a disk in a world of
//! wall segments, driven by two wheel displacements a step, sensing with laser range finders
//! (parry2d ray casts) and two bumpers, as Kheperax 0.2.0 steps it (`kheperax/simu/robot.py`,
//! `posture.py`, `laser.py`), with its MLP policy and its fitness and descriptor.

use nalgebra::{Point2, Vector2};
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::Segment;

use super::robot::Pose;
use crate::brain::Genome;
use crate::spec::{MazeFile, MazeSettings, maze_genome_len, maze_inputs};

/// Kheperax's angle normalisation: into [-pi, pi).
fn normalise(a: f32) -> f32 {
    use std::f32::consts::PI;
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// The pose after the wheels move `d_l` and `d_r` on an axle `wheel_base` long: libfastsim's
/// `Posture::move`, an arc about the instantaneous centre of rotation.
pub fn moved(p: Pose, d_l: f32, d_r: f32, wheel_base: f32) -> Pose {
    let alpha = (d_r - d_l) / wheel_base;
    if alpha.abs() > 1e-10 {
        let r = d_l / alpha + wheel_base / 2.0;
        let (dx0, dy0) = ((alpha.cos() - 1.0) * r, alpha.sin() * r);
        let phi = p.heading_rad - std::f32::consts::FRAC_PI_2;
        let (dx, dy) = (dx0 * phi.cos() - dy0 * phi.sin(), dx0 * phi.sin() + dy0 * phi.cos());
        Pose {
            x_mm: p.x_mm + dx,
            y_mm: p.y_mm + dy,
            heading_rad: normalise(p.heading_rad + normalise(alpha)),
        }
    } else {
        let (dx, dy) = (d_l * p.heading_rad.cos(), d_l * p.heading_rad.sin());
        Pose { x_mm: p.x_mm + dx, y_mm: p.y_mm + dy, heading_rad: normalise(p.heading_rad) }
    }
}

/// The maze task every episode shares: the walls, the robot, the episode's length and the
/// policy's size.
#[derive(Debug, Clone)]
pub struct MazeTask {
    /// The maze as its file describes it (drawn by the recordings).
    pub file: MazeFile,
    walls: Vec<Segment>,
    radius_mm: f32,
    unit_mm: f32,
    wheel_step_mm: f32,
    laser_angles_rad: Vec<f32>,
    laser_range_mm: f32,
    laser_no_hit: f32,
    /// Where every episode starts.
    pub start: Pose,
    /// Steps in an episode.
    pub steps: usize,
    hidden: usize,
}

/// One step of an episode, as a replay draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct MazeStep {
    /// The pose the step was sensed and decided at.
    pub pose_before: Pose,
    /// The pose after it.
    pub pose: Pose,
    /// Each laser's reading (a distance in the maze's unit, or the no-hit value).
    pub lasers: Vec<f32>,
    /// The left and right bumpers the policy read: 1 touching, -1 not.
    pub bumpers: [f32; 2],
    /// The policy's two actions, each in -1..1 (left, right).
    pub actions: [f32; 2],
    /// The body touched a wall before the move, so it did not move.
    pub stuck: bool,
    /// The fitness so far.
    pub cumulative: f64,
}

/// How an episode went.
#[derive(Debug, Clone, PartialEq)]
pub struct MazeLife {
    /// Kheperax's fitness: minus the wheels' squared displacements (in the maze's unit) summed.
    pub fitness: f64,
    /// The descriptor's position: where the robot was before the last step.
    pub described_mm: [f32; 2],
    /// Steps it spent against a wall, unable to move.
    pub stuck_steps: usize,
    /// Every step, when asked for.
    pub steps: Vec<MazeStep>,
}

impl MazeTask {
    /// The task of `file` with the episode and policy of `settings`.
    pub fn new(file: &MazeFile, settings: &MazeSettings) -> MazeTask {
        let segment = |[a, b]: [[f32; 2]; 2]| Segment::new(Point2::from(a), Point2::from(b));
        let r = &file.maze.robot;
        MazeTask {
            file: file.clone(),
            walls: file.all_walls_mm().into_iter().map(segment).collect(),
            radius_mm: r.radius_mm,
            unit_mm: file.maze.unit_mm,
            wheel_step_mm: r.wheel_step_mm,
            laser_angles_rad: r.laser_angles_deg.iter().map(|a| a.to_radians()).collect(),
            laser_range_mm: r.laser_range_mm,
            laser_no_hit: r.laser_no_hit,
            start: Pose {
                x_mm: r.start_mm[0],
                y_mm: r.start_mm[1],
                heading_rad: normalise(r.start_heading_deg.to_radians()),
            },
            steps: settings.episode_steps,
            hidden: settings.hidden_units,
        }
    }

    /// The policy's inputs: each laser, then the two bumpers.
    pub fn inputs(&self) -> usize {
        maze_inputs(self.laser_angles_rad.len())
    }

    /// The genes a policy takes.
    pub fn genome_len(&self) -> usize {
        maze_genome_len(self.inputs(), self.hidden)
    }

    /// The body's radius.
    pub fn radius_mm(&self) -> f32 {
        self.radius_mm
    }

    /// The lasers' directions from the heading and their range, for drawing.
    pub fn lasers_drawn(&self) -> (&[f32], f32) {
        (&self.laser_angles_rad, self.laser_range_mm)
    }

    /// The lowest fitness an episode can have: both wheels at full displacement every step.
    pub fn lowest_fitness(&self) -> f64 {
        let d = f64::from(self.wheel_step_mm / self.unit_mm);
        -2.0 * d * d * self.steps as f64
    }

    /// Whether a body at `p` touches a wall (`Disk.does_intersect_segment`: a centre at most a
    /// radius from it).
    pub fn touches(&self, p: &Pose) -> bool {
        let c = p.position();
        self.walls.iter().any(|w| w.distance_to_local_point(&c, true) <= self.radius_mm)
    }

    /// Each laser's reading at `p` into `out`: the distance from the centre to the nearest wall
    /// along it in the maze's unit, or the no-hit value.
    pub fn lasers(&self, p: &Pose, out: &mut [f32]) {
        let origin = p.position();
        for (o, a) in out.iter_mut().zip(&self.laser_angles_rad) {
            let dir = Vector2::new((p.heading_rad + a).cos(), (p.heading_rad + a).sin());
            let ray = Ray::new(origin, dir);
            let hit = self
                .walls
                .iter()
                .filter_map(|w| w.cast_local_ray(&ray, self.laser_range_mm, true))
                .fold(f32::INFINITY, f32::min);
            *o = if hit.is_finite() { hit / self.unit_mm } else { self.laser_no_hit };
        }
    }

    /// The left and right bumpers: a wall nearer than the radius whose nearest point lies within a
    /// quarter turn clockwise (left, as libfastsim names it) or counter-clockwise (right) of the
    /// heading.
    pub fn bumpers(&self, p: &Pose) -> [f32; 2] {
        let c = p.position();
        let (mut left, mut right) = (false, false);
        for w in &self.walls {
            let q = w.project_local_point(&c, true).point;
            if (q - c).norm() < self.radius_mm {
                let a = normalise((q.y - c.y).atan2(q.x - c.x) - p.heading_rad);
                left |= -std::f32::consts::FRAC_PI_2 < a && a <= 0.0;
                right |= (0.0..std::f32::consts::FRAC_PI_2).contains(&a);
            }
        }
        [if left { 1.0 } else { -1.0 }, if right { 1.0 } else { -1.0 }]
    }

    /// The pose after one step of wheel displacements `d_l`, `d_r`: a body that touches a wall
    /// before the move does not move (Kheperax tests the pose before the move, so the first
    /// touching move is made and the robot then stays).
    pub fn step(&self, p: Pose, d_l: f32, d_r: f32) -> (Pose, bool) {
        if self.touches(&p) { (p, true) } else { (moved(p, d_l, d_r, 2.0 * self.radius_mm), false) }
    }

    /// A whole episode of the policy of `genome` (of [`MazeTask::genome_len`] genes), its steps
    /// kept when `record`: the fitness, and the position after all steps but the last (Kheperax's
    /// descriptor is the state the last step starts from).
    pub fn live(&self, genome: &Genome, record: bool) -> MazeLife {
        let mut policy = Mlp::new(self.inputs(), self.hidden, &genome.0);
        let n_lasers = self.laser_angles_rad.len();
        let mut observation = vec![0.0; self.inputs()];
        let mut p = self.start;
        let mut life =
            MazeLife { fitness: 0.0, described_mm: [p.x_mm, p.y_mm], stuck_steps: 0, steps: Vec::new() };
        // Kheperax reads the bumpers of the pose before the last move: they lag a step.
        let mut bumpers = self.bumpers(&p);
        let mut fitness = 0.0f32;
        for step in 0..self.steps {
            self.lasers(&p, &mut observation[..n_lasers]);
            observation[n_lasers..].copy_from_slice(&bumpers);
            let actions = policy.act(&observation).map(|a| a.clamp(-1.0, 1.0));
            let [d_l, d_r] = actions.map(|a| a * self.wheel_step_mm);
            let (u_l, u_r) = (d_l / self.unit_mm, d_r / self.unit_mm);
            fitness -= u_l * u_l + u_r * u_r;
            if step + 1 == self.steps {
                life.described_mm = [p.x_mm, p.y_mm];
            }
            let next_bumpers = self.bumpers(&p);
            let (next, stuck) = self.step(p, d_l, d_r);
            life.stuck_steps += usize::from(stuck);
            if record {
                life.steps.push(MazeStep {
                    pose_before: p,
                    pose: next,
                    lasers: observation[..n_lasers].to_vec(),
                    bumpers,
                    actions,
                    stuck,
                    cumulative: f64::from(fitness),
                });
            }
            (bumpers, p) = (next_bumpers, next);
        }
        life.fitness = f64::from(fitness);
        life
    }
}

/// Kheperax's policy: an MLP from the observation through `hidden` ReLU units to two tanh
/// outputs, the wheels' actions; each layer's weights (input-major, as QDax's `MLP` flattens a
/// dense layer's kernel) then its biases.
struct Mlp<'a> {
    inputs: usize,
    genes: &'a [f32],
    hidden: Vec<f32>,
}

impl<'a> Mlp<'a> {
    /// The policy of `genes`; genes missing read 0 (the genome's length is checked where it is read).
    fn new(inputs: usize, hidden: usize, genes: &'a [f32]) -> Mlp<'a> {
        Mlp { inputs, genes, hidden: vec![0.0; hidden] }
    }

    fn gene(&self, k: usize) -> f32 {
        self.genes.get(k).copied().unwrap_or(0.0)
    }

    /// The two actions, each in -1..1, for observation `o`.
    fn act(&mut self, o: &[f32]) -> [f32; 2] {
        let (n, h) = (self.inputs, self.hidden.len());
        for j in 0..h {
            let sum = (0..n).fold(self.gene(n * h + j), |s, i| s + o[i] * self.gene(i * h + j));
            self.hidden[j] = sum.max(0.0);
        }
        let second = (n + 1) * h;
        std::array::from_fn(|k| {
            let bias = self.gene(second + 2 * h + k);
            (0..h).fold(bias, |s, j| s + self.hidden[j] * self.gene(second + j * 2 + k)).tanh()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{BUILTIN_MAZES, MazeFile};
    use std::f32::consts::FRAC_PI_2;

    fn standard(steps: usize) -> MazeTask {
        let file = MazeFile::parse(BUILTIN_MAZES[0].1, "builtin").unwrap();
        MazeTask::new(&file, &MazeSettings { episode_steps: steps, ..MazeSettings::default() })
    }

    const START: Pose = Pose { x_mm: 150.0, y_mm: 150.0, heading_rad: FRAC_PI_2 };

    #[test]
    fn one_step_moves_as_kheperax_moves() {
        // Kheperax 0.2.0, action (0.5, 1.0) scaled by 0.025, from the start: (0.146150, 0.168212, 1.987463).
        let p = moved(START, 12.5, 25.0, 30.0);
        assert!((p.x_mm - 146.150).abs() < 1e-2 && (p.y_mm - 168.212).abs() < 1e-2, "{p:?}");
        assert!((p.heading_rad - 1.987463).abs() < 1e-5, "{p:?}");
        assert_eq!(standard(1).start, START);
    }

    #[test]
    fn the_first_touching_move_is_made_and_the_robot_then_stays() {
        // Kheperax: driving (1, 1) from the start, y is 0.15, 0.175, ..., 0.45, then stays 0.45.
        let maze = standard(1);
        let mut p = START;
        let mut ys = vec![p.y_mm];
        for _ in 0..20 {
            p = maze.step(p, 25.0, 25.0).0;
            ys.push(p.y_mm);
        }
        let reached = ys.iter().position(|y| (y - 450.0).abs() < 0.1).expect("reaches 0.45");
        assert_eq!(reached, 12, "{ys:?}");
        assert!(ys[reached..].iter().all(|y| (y - 450.0).abs() < 0.1), "then stays: {ys:?}");
    }

    #[test]
    fn lasers_and_bumpers_read_the_walls_as_kheperax_does() {
        let maze = standard(1);
        // At the start the right-front laser meets wall 0's end (0.25, 0.25); the others see nothing.
        let mut l = [0.0; 3];
        maze.lasers(&START, &mut l);
        assert!((l[0] - 0.141_421).abs() < 1e-4 && l[1] == -1.0 && l[2] == -1.0, "{l:?}");
        assert_eq!(maze.bumpers(&START), [-1.0, -1.0]);
        // Heading -0.5 with a wall 10 mm below: the clockwise ("left") bumper fires.
        let near = Pose { x_mm: 600.0, y_mm: 10.0, heading_rad: -0.5 };
        assert_eq!(maze.bumpers(&near), [1.0, -1.0]);
    }

    #[test]
    fn the_policy_is_kheperaxs_mlp_and_a_still_one_costs_nothing() {
        let maze = standard(250);
        assert_eq!(maze.genome_len(), 66, "Kheperax's 66 parameters");
        let life = maze.live(&Genome(vec![0.0; 66]), false);
        assert_eq!((life.fitness, life.described_mm), (0.0, [150.0, 150.0]), "a policy that never moves");
        // Output biases of atanh(0.5): both wheels at half speed every step, straight up until the wall.
        let mut genes = vec![0.0; 66];
        genes[64] = 0.5f32.atanh();
        genes[65] = 0.5f32.atanh();
        let life = standard(10).live(&Genome(genes), true);
        assert!((life.fitness + 10.0 * 2.0 * 0.0125f64.powi(2)).abs() < 1e-6, "{}", life.fitness);
        let at = life.described_mm;
        assert!((at[0] - 150.0).abs() < 1e-2 && (at[1] - (150.0 + 9.0 * 12.5)).abs() < 1e-2, "{at:?}");
        assert_eq!(life.steps.len(), 10);
        assert!(life.steps.iter().all(|s| s.actions == [0.5, 0.5].map(|a: f32| a.atanh().tanh())));
        assert!(maze.lowest_fitness() < -0.31 && maze.lowest_fitness() > -0.32, "-250 x 2 x 0.025²");
    }

    #[test]
    fn the_hidden_layer_is_relu_and_reads_weights_input_major() {
        // One input weight into hidden unit 1 (of 8) and its weight to the right wheel.
        let maze = standard(1);
        let (n, h) = (5, 8);
        let mut genes = vec![0.0; 66];
        genes[h + 1] = 2.0; // input 1 (the front laser) to hidden unit 1
        genes[(n + 1) * h + 2 + 1] = 1.0; // hidden unit 1 to output 1 (right)
        let mut mlp = Mlp::new(n, h, &genes);
        let [l, r] = mlp.act(&[0.0, 0.25, 0.0, -1.0, -1.0]);
        assert_eq!((l, r), (0.0, 0.5f32.tanh()));
        // A negative sum is cut to 0 by the ReLU.
        assert_eq!(mlp.act(&[0.0, -0.25, 0.0, -1.0, -1.0]), [0.0, 0.0]);
        assert_eq!(maze.inputs(), n);
    }
}
