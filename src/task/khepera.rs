//! The paper's task: a Khepera in its arenas, sensing through the IR tables, driven by the
//! perceptron or a general net; obstacle avoidance (Set 1) or the modular mode (Set 2). Its
//! world, tables and stepper are `sim`'s; this is its face to the rest of the program.

use super::{Agent, AgentStep, Blocked, Drive, Episode, GenomeInit, OutcomeTerms, Panels, Task};
use crate::brain::{Genome, ModularExport, NetExport, Pilot, Wiring};
use crate::error::InputError;
use crate::rng::SimRng;
use crate::sim::{Life, LifeOutcome, Pose, RobotLog, Sim};
use crate::spec::{EnvironmentSpec, Mode, Motors, NUM_SENSORS, Settings};

/// The Khepera task is its simulator: `Sim` holds its environment, each other training
/// environment's simulator, its tables and settings.
impl Task for Sim {
    fn settings(&self) -> &Settings {
        &self.settings
    }

    fn genome_len(&self) -> usize {
        self.khepera.controller.genome_len()
    }

    fn genome_init(&self) -> GenomeInit {
        GenomeInit::Levels { genes: self.genome_len() }
    }

    fn fitness_range(&self) -> [f32; 2] {
        [0.0, 1.0]
    }

    fn environments(&self) -> usize {
        1 + self.training.len()
    }

    fn home(&self) -> &EnvironmentSpec {
        &self.environment
    }

    fn environment(&self, env: usize) -> Option<&EnvironmentSpec> {
        self.training_sim(env).map(|s| &s.environment)
    }

    fn body_radius_mm(&self) -> f32 {
        self.khepera.robot.radius_mm
    }

    fn start(&self, env: usize, rng: &mut SimRng) -> Option<Pose> {
        in_env(self, env).random_pose(rng)
    }

    fn is_free(&self, env: usize, pose: &Pose) -> bool {
        in_env(self, env).world.is_free(&pose.position(), self.khepera.robot.radius_mm, 0.0)
    }

    fn live_described(
        &self,
        env: usize,
        genome: &Genome,
        start: Pose,
        rng: &mut SimRng,
    ) -> (LifeOutcome, Pose) {
        in_env(self, env).live_to_end_at(genome, start, rng)
    }

    fn life_steps(&self) -> usize {
        self.settings.ga.life_steps
    }

    fn relive(&self, env: usize, genome: &Genome, start: Pose, rng: &mut SimRng) -> Episode {
        Episode::Khepera(in_env(self, env).trajectory(genome, start, rng))
    }

    fn wiring(&self, genome: &Genome) -> Wiring {
        let k = &self.khepera;
        Wiring::new(genome, &k.controller, &k.sensors.used)
    }

    fn panels(&self) -> Panels {
        Panels {
            wheel_plot: false,
            battery_steps: self.settings.is_modular().then_some(self.khepera.modular.battery_steps),
            first_best_spins: every_initial_genome_spins(&self.settings),
            fitness_so_far: "cumulative fitness",
            fitness_words: "the paper's, 0 to 1",
            taken_lane: false,
        }
    }

    fn outcome_terms(&self) -> OutcomeTerms {
        OutcomeTerms { blocked: Blocked::MOVES, kills: true, recharges: true }
    }

    fn describe(&self) -> String {
        let s = &self.settings;
        format!(
            "{}: {} mode in {}, seed {}, population {}, {} generations, {} life steps, sensors {:?}",
            s.name,
            if s.is_modular() { "modular" } else { "obstacle avoidance" },
            self.environment.name,
            s.seed,
            s.ga.population,
            s.ga.generations,
            s.ga.life_steps,
            self.khepera.sensors.used
        )
    }

    fn observation_size(&self) -> usize {
        if self.settings.is_modular() { 2 * NUM_SENSORS + 2 } else { NUM_SENSORS }
    }

    fn observation_bounds(&self) -> [f32; 2] {
        [0.0, 1.0]
    }

    fn takes_actions(&self) -> bool {
        true
    }

    fn agent(&self, start: Pose, rng: SimRng) -> Box<dyn Agent + '_> {
        let life_steps = self.settings.ga.life_steps.max(1) as f64;
        Box::new(KheperaAgent { life: Life::with_brain(self, Pilot::new(), start), rng, life_steps })
    }

    fn draws_fitness_figure(&self) -> bool {
        true
    }

    fn relive_log(&self, genome: &Genome, log: &RobotLog, origin: &str) -> Result<Episode, InputError> {
        if self.settings.is_modular() {
            return Err(InputError::Refused {
                file: origin.into(),
                message: "a log of the obstacle-avoidance mode: the modular mode's light and floor sensors are not read from a log".into(),
            });
        }
        if self.settings.ga.lifetime_learning {
            return Err(InputError::Refused {
                file: origin.into(),
                message: "a genome without lifetime learning (ga.lifetime_learning = false): a log is relived through the genome's own net".into(),
            });
        }
        Ok(Episode::Khepera(self.relive_log(genome, log)))
    }

    fn export(&self, genome: &Genome, source: &str) -> Result<super::Exported, InputError> {
        let refuse = |field: &str, why: &str| InputError::Field {
            file: std::path::Path::new("the genome's settings").into(),
            field: field.into(),
            expected: why.into(),
        };
        if self.settings.ga.lifetime_learning {
            return Err(refuse(
                "ga.lifetime_learning",
                "false: a net that learns in its life is not the genome's net",
            ));
        }
        let k = &self.khepera;
        let e = NetExport {
            genome,
            controller: &k.controller,
            used: &k.sensors.used,
            v_max_mm_per_s: k.robot.v_max_mm_per_s,
            source,
            modular: self.settings.is_modular().then(|| ModularExport {
                settings: k.modular.clone(),
                light_directions_rad: *self.sensor_directions_rad(),
            }),
        };
        Ok(super::Exported { header: e.header(), source: e.source(), onnx: e.onnx() })
    }
}

/// The simulator of training environment `env` (0: the run's own; one past the last reads as the
/// first, as a replay of an environment the evaluation no longer has).
fn in_env(sim: &Sim, env: usize) -> &Sim {
    sim.training_sim(env).unwrap_or(sim)
}

/// A Khepera driven from outside: its life under a pilot, and the life's generator.
struct KheperaAgent<'a> {
    life: Life<'a, Pilot>,
    rng: SimRng,
    /// The maximum life: a step's reward is its increment over it.
    life_steps: f64,
}

impl Agent for KheperaAgent<'_> {
    /// The IR readings, and in the modular mode the light, the floor sensor and the battery's
    /// level as a fraction of a full one.
    fn observe(&mut self, out: &mut [f32]) {
        let (ir, light) = self.life.observe(&mut self.rng);
        out[..NUM_SENSORS].copy_from_slice(&ir);
        if out.len() > NUM_SENSORS {
            out[NUM_SENSORS..2 * NUM_SENSORS].copy_from_slice(&light);
            out[2 * NUM_SENSORS] = f32::from(u8::from(self.life.on_charger()));
            out[2 * NUM_SENSORS + 1] =
                self.life.battery().map_or(0.0, |b| b.level as f32 / b.capacity.max(1) as f32);
        }
    }

    /// The step's fitness increment over the maximum life (an episode's return is its fitness);
    /// a kill terminates, the maximum life truncates.
    fn act(&mut self, drive: Drive) -> AgentStep {
        match drive {
            Drive::Action(a) => self.life.brain_mut().take(a),
            Drive::Wheels(w) => self.life.brain_mut().drive(w),
        }
        let rec = self.life.step(&mut self.rng);
        let terminated = rec.kill.is_some();
        let truncated = !terminated && self.life.finished();
        AgentStep {
            reward: f64::from(rec.increment) / self.life_steps,
            terminated,
            truncated,
            fitness: (terminated || truncated).then(|| self.life.outcome().fitness),
            kill: rec.kill,
        }
    }
}

/// Whether every genome of a random initial population turns right on the spot at every step
/// whatever its sensors read: the paper's perceptron (fixed weights, four actions, obstacle
/// avoidance) with genes that start at or above 0 and a threshold at or below 0, so that both
/// sums of non-negative weights over readings in 0…1 reach the threshold. Then generation 0's best
/// spins until the kill rule ends its life, in every run (panel (b) of the paper's figures).
pub fn every_initial_genome_spins(s: &Settings) -> bool {
    spinning_threshold(s).is_some()
}

/// The perceptron's threshold, when [`every_initial_genome_spins`] holds: what the report's note
/// on panel (b) names.
pub fn spinning_threshold(s: &Settings) -> Option<f32> {
    let k = s.khepera()?;
    let c = &k.controller;
    let spins = c.hidden_units == 0
        && c.motors == Motors::Actions
        && c.threshold <= 0.0
        && k.mode == Mode::ObstacleAvoidance
        && !s.ga.lifetime_learning
        && s.ga.seed_genome.is_none()
        // An evolution strategy's generation 0 is sampled about one drawn genome, genes of
        // either sign.
        && !s.ga.algorithm.keeps_search()
        && s.ga.init_divisor > 0.0;
    spins.then_some(c.threshold)
}
