//! The simulator: everything a life needs that does not change during it (the settings, the
//! compiled world, the sensor tables, each action's motion and speed score), shared by every
//! thread. The stepper that changes is `Life` (`life.rs`).

use rand::Rng;

use super::robot::{Motion, Pose};
use super::world::World;
use crate::error::InputError;
use crate::sensors::SensorTables;
use crate::spec::{
    Action, EnvironmentSource, EnvironmentSpec, KheperaSettings, NUM_SENSORS, Settings, SpeedDifference,
    TablesSource,
};

/// What every life of an experiment shares, built once: its settings, the compiled world, the
/// sensor tables, each action's motion and speed score.
pub struct Sim {
    /// The experiment's settings.
    pub settings: Settings,
    /// The Khepera task's own part of them.
    pub khepera: KheperaSettings,
    /// The environment, as its file describes it.
    pub environment: EnvironmentSpec,
    /// The environment compiled for collisions and sensing.
    pub world: World,
    /// The sensor tables the robot senses through.
    pub tables: SensorTables,
    pub(super) motions: [Motion; 4],
    /// `V * sqrt(1 - dv)` of each action's commanded wheel speeds.
    pub(super) speed_score: [f32; 4],
    pub(super) sensor_directions_rad: [f32; NUM_SENSORS],
    /// 1 for a sensor that feeds the net, 0 for a frozen one (`sensors.used`).
    pub(super) input_mask: [f32; NUM_SENSORS],
    /// The simulators of the other training environments (`evaluation.environments`), in order:
    /// an individual lives its evaluation's lives in this one and in each of these.
    pub training: Vec<Sim>,
}

impl Sim {
    /// The simulator the settings describe: their environment and sensor tables loaded and
    /// checked, a seed genome's file read in, the environment written inline into the settings so that they are a complete
    /// record of the experiment.
    pub fn from_settings(mut settings: Settings) -> Result<Sim, InputError> {
        crate::brain::resolve_seed_genome(&mut settings)?;
        let environment = settings.environment_spec()?;
        let k = Self::khepera_of(&mut settings)?;
        let s = &k.sensors;
        let tables = match &k.tables {
            TablesSource::Builtin => SensorTables::builtin(s.distance_lookup)?,
            TablesSource::Folder(dir) => SensorTables::from_dir(dir, s.angle_index, s.distance_lookup)?,
        };
        k.environment = EnvironmentSource::Inline(environment.clone());
        let training = settings.training_environments("settings")?;
        settings.evaluation.environments = training.iter().cloned().map(EnvironmentSource::Inline).collect();
        let mut sim = Sim::new(settings, environment, tables)?;
        sim.training = training
            .into_iter()
            .map(|spec| {
                let mut s = sim.settings.clone();
                Self::khepera_of(&mut s)?.environment = EnvironmentSource::Inline(spec.clone());
                s.evaluation.environments.clear();
                Sim::new(s, spec, sim.tables.clone())
            })
            .collect::<Result<_, _>>()?;
        Ok(sim)
    }

    /// The Khepera task's settings of `settings`; refused for another task's.
    fn khepera_of(settings: &mut Settings) -> Result<&mut KheperaSettings, InputError> {
        let name = settings.name.clone();
        settings.khepera_mut().ok_or_else(|| {
            InputError::refused(
                format!("the settings of `{name}`"),
                "they are not the Khepera task's: build their task with neurogen::task::build",
            )
        })
    }

    /// The genome's length: the Khepera's net's.
    pub fn genome_len(&self) -> usize {
        self.khepera.controller.genome_len()
    }

    /// The simulator of training environment `k` of the evaluation: 0 this one, then
    /// [`Sim::training`]'s.
    pub fn training_sim(&self, k: usize) -> Option<&Sim> {
        if k == 0 { Some(self) } else { self.training.get(k - 1) }
    }

    /// The simulator of `settings` in `environment`, sensing through `tables`; refused when the
    /// environment does not suit the settings (the modular mode needs a lamp and a charging area;
    /// the kill grid's cells are bounded) or has no free start pose.
    pub fn new(
        mut settings: Settings,
        environment: EnvironmentSpec,
        tables: SensorTables,
    ) -> Result<Sim, InputError> {
        let khepera = Self::khepera_of(&mut settings)?.clone();
        let r = &khepera.robot;
        // Every query is at the robot's own centre (its pose, or the pose a move would reach), so the
        // broad phase needs the objects within body radius plus sensor range (plus 1 mm for rounding).
        // Cells of a quarter of that list few objects a robot there cannot sense.
        let reach = r.radius_mm + tables.ir_range_mm().max(0.0) + 1.0;
        let world = World::new(&environment, reach, (reach / 4.0).max(5.0));
        let motions = Action::ALL.map(|a| Motion::of_action(a, r));
        let speed_score = motions.map(|m| {
            let vmax2 = 2.0 * r.v_max_mm_per_s;
            let v = khepera.fitness.speed.of(m.v_left_mm_per_s, m.v_right_mm_per_s, vmax2);
            let dv: f32 = match khepera.fitness.speed_difference {
                SpeedDifference::SignedDifference => (m.v_left_mm_per_s - m.v_right_mm_per_s).abs() / vmax2,
                SpeedDifference::PrintedSum => (m.v_left_mm_per_s + m.v_right_mm_per_s).abs() / vmax2,
            };
            v * (1.0 - dv.min(1.0)).sqrt()
        });
        let sensor_directions_rad = khepera.robot.sensor_angles_deg.map(f32::to_radians);
        let mut input_mask = [0.0; NUM_SENSORS];
        for &i in &khepera.sensors.used {
            input_mask[i] = 1.0;
        }
        if settings.is_modular() && !environment.has_charger() {
            return Err(InputError::Field {
                file: format!("environment `{}`", environment.name).into(),
                field: "lamp, charging_area".into(),
                expected: "a [lamp] and a [charging_area] for the modular mode (env1 has both)".into(),
            });
        }
        settings
            .check_environment(&environment, &format!("settings with environment `{}`", environment.name))?;
        let sim = Sim {
            settings,
            khepera,
            environment,
            world,
            tables,
            motions,
            speed_score,
            sensor_directions_rad,
            input_mask,
            training: Vec::new(),
        };
        sim.check_free_pose_exists()?;
        Ok(sim)
    }

    /// The sensors' directions from the heading (the IR and the ambient light sensors').
    pub fn sensor_directions_rad(&self) -> &[f32; NUM_SENSORS] {
        &self.sensor_directions_rad
    }

    /// `V * sqrt(1 - dv)` of action `a`'s commanded wheel speeds: its speed score per step.
    pub fn speed_score(&self, a: Action) -> f32 {
        self.speed_score[a.index()]
    }

    /// `V * sqrt(1 - dv)` of wheel speeds given as fractions of `v_max` (continuous motors), as
    /// the actions' scores are of theirs.
    pub fn wheel_score(&self, [left, right]: [f32; 2]) -> f32 {
        let v = self.khepera.fitness.speed.of(left, right, 2.0);
        let dv: f32 = match self.khepera.fitness.speed_difference {
            SpeedDifference::SignedDifference => (left - right).abs() / 2.0,
            SpeedDifference::PrintedSum => (left + right).abs() / 2.0,
        };
        v * (1.0 - dv.min(1.0)).sqrt()
    }

    /// A random collision-free start pose, by rejection.
    pub fn random_pose<R: Rng>(&self, rng: &mut R) -> Option<Pose> {
        let r = self.khepera.robot.radius_mm;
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
                file: format!("environment `{}`", self.environment.name).into(),
                field: "obstacles".into(),
                expected: format!(
                    "room for the robot (radius {} mm, clearance {} mm) somewhere in the arena: no free start pose \
                     was found in {} attempts; move or shrink obstacles, or lower ga.start_clearance_mm",
                    self.khepera.robot.radius_mm,
                    self.settings.ga.start_clearance_mm,
                    self.settings.ga.start_pose_attempts
                ),
            }),
        }
    }
}

#[cfg(test)]
mod speed_tests {
    use super::Sim;
    use crate::spec::{Action, Settings, Speed};

    fn sim(speed: Speed) -> Sim {
        let mut settings = Settings::defaults().unwrap();
        settings.task.khepera_mut().unwrap().fitness.speed = speed;
        Sim::from_settings(settings).unwrap()
    }

    #[test]
    fn under_the_forward_reading_backing_up_scores_nothing_and_the_rest_as_before() {
        let (absolute, forward) = (sim(Speed::Absolute), sim(Speed::Forward));
        assert_eq!(absolute.speed_score(Action::Backward), 1.0, "the paper's: backward is motion");
        assert_eq!(forward.speed_score(Action::Backward), 0.0);
        for a in [Action::Forward, Action::TurnLeft, Action::TurnRight] {
            assert_eq!(absolute.speed_score(a), forward.speed_score(a), "{a:?}");
        }
        assert_eq!(forward.wheel_score([-0.5, -0.5]), 0.0);
        assert_eq!(forward.wheel_score([0.5, 0.3]), absolute.wheel_score([0.5, 0.3]));
        assert!(forward.wheel_score([0.6, -0.2]) < absolute.wheel_score([0.6, -0.2]));
    }
}
