//! The modular mode (Algorithm 2): a battery, a floor sensor over the charging area, and the
//! switch between obstacle avoidance (the evolved net) and homing (a fixed light follower).

use serde::{Deserialize, Serialize};

use crate::spec::{Action, ModularSettings, NUM_SENSORS};

/// Which of the two behaviours of the modular mode drives the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// The evolved net drives.
    Avoid,
    /// Battery low: avoid what the IR sensors see, otherwise follow the light.
    Home,
}

impl Behaviour {
    /// The behaviour as logs name it: `avoid` or `home`.
    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Avoid => "avoid",
            Behaviour::Home => "home",
        }
    }
}

/// The battery and the behaviour it selects, after a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BatteryState {
    /// Steps of energy left.
    pub level: usize,
    /// The behaviour after the step.
    pub behaviour: Behaviour,
    /// True on the step the robot entered the charging area and was refilled.
    pub charged: bool,
    /// What moved the robot this step: the net, or the light follower.
    pub followed_light: bool,
}

/// The modular mode's simulated battery and the behaviour it selects, over one life.
#[derive(Debug, Clone)]
pub struct Battery {
    /// Steps of energy left.
    pub level: usize,
    /// A full battery, in steps (`modular.battery_steps`).
    pub capacity: usize,
    low: usize,
    /// The behaviour now.
    pub behaviour: Behaviour,
    /// The floor sensor after the last step: the robot's centre is over the charging area.
    pub on_charger: bool,
    /// How often the battery was refilled.
    pub charges: usize,
    /// Steps the net keeps driving after it last avoided something while homing.
    avoiding_for: usize,
}

impl Battery {
    /// A full battery, avoiding, with the settings' capacity and low level.
    pub fn new(m: &ModularSettings) -> Battery {
        let capacity = m.battery_steps;
        Battery {
            level: capacity,
            capacity,
            low: (capacity as f32 * m.low_fraction).floor() as usize,
            behaviour: Behaviour::Avoid,
            on_charger: false,
            charges: 0,
            avoiding_for: 0,
        }
    }

    /// "Check battery level; if energy minimized, switch to the modular mode".
    pub fn select(&mut self) -> Behaviour {
        if self.behaviour == Behaviour::Avoid && self.level <= self.low {
            self.behaviour = Behaviour::Home;
        }
        self.behaviour
    }

    /// While homing: true when the light follower may steer. An obstacle (highest IR above the
    /// threshold) hands the robot to the net, which keeps it for `avoid_persistence_steps` more
    /// steps, so that it finishes turning away before the light pulls it back.
    pub fn clear_of_obstacles(&mut self, highest_ir: f32, m: &ModularSettings) -> bool {
        if highest_ir > m.obstacle_threshold {
            self.avoiding_for = m.avoid_persistence_steps;
            return false;
        }
        if self.avoiding_for > 0 {
            self.avoiding_for -= 1;
            return false;
        }
        true
    }

    /// One step's energy, then the floor sensor: entering the charging area fills the battery at
    /// once and switches back to avoidance. Returns true when it charged.
    pub fn after_step(&mut self, floor: bool, charge_while_avoiding: bool) -> bool {
        self.level = self.level.saturating_sub(1);
        let entered = floor && !self.on_charger;
        self.on_charger = floor;
        if entered && (charge_while_avoiding || self.behaviour == Behaviour::Home) {
            self.level = self.capacity;
            self.charges += 1;
            self.behaviour = Behaviour::Avoid;
            return true;
        }
        false
    }

    /// No energy left: the life ends (`battery empty`).
    pub fn is_empty(&self) -> bool {
        self.level == 0
    }
}

/// How much brighter the brightest ambient sensor reads than the dimmest: the light's contrast.
/// Ambient sensors share a background level (about 0.04 in the real table), which says nothing
/// about where the lamp is.
pub fn light_contrast(light: &[f32; NUM_SENSORS]) -> f32 {
    let max = light.iter().copied().fold(f32::MIN, f32::max);
    let min = light.iter().copied().fold(f32::MAX, f32::min);
    max - min
}

/// The fixed light-following rule: turn toward the mean direction of the ambient light sensors
/// weighted by what each reads above the dimmest; go forward once that direction is within
/// `dead_zone_rad` of the heading.
pub fn follow_light(
    light: &[f32; NUM_SENSORS],
    directions_rad: &[f32; NUM_SENSORS],
    dead_zone_rad: f32,
) -> Action {
    let min = light.iter().copied().fold(f32::MAX, f32::min);
    let (mut x, mut y) = (0.0f32, 0.0f32);
    for (a, d) in light.iter().zip(directions_rad) {
        x += (a - min) * d.cos();
        y += (a - min) * d.sin();
    }
    let bearing = y.atan2(x);
    if bearing.abs() <= dead_zone_rad {
        Action::Forward
    } else if bearing > 0.0 {
        Action::TurnLeft
    } else {
        Action::TurnRight
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn directions() -> [f32; 8] {
        [70.0f32, 44.0, 8.0, -18.0, -44.0, -68.0, -172.0, 162.0].map(f32::to_radians)
    }

    #[test]
    fn the_follower_turns_toward_the_brighter_side() {
        let d = directions();
        let dz = 20f32.to_radians();
        assert_eq!(follow_light(&[0.9, 0.5, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0], &d, dz), Action::TurnLeft);
        assert_eq!(follow_light(&[0.0, 0.0, 0.0, 0.1, 0.5, 0.9, 0.0, 0.0], &d, dz), Action::TurnRight);
        assert_eq!(follow_light(&[0.0, 0.2, 0.8, 0.8, 0.2, 0.0, 0.0, 0.0], &d, dz), Action::Forward);
        // Light from behind: turn, not forward.
        assert_ne!(follow_light(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.9, 0.9], &d, dz), Action::Forward);
        // A uniform background is no direction: no contrast.
        assert_eq!(light_contrast(&[0.04; 8]), 0.0);
        assert!(light_contrast(&[0.04, 0.1, 0.3, 0.3, 0.1, 0.04, 0.04, 0.04]) > 0.25);
    }

    #[test]
    fn the_battery_switches_to_homing_when_low_and_back_when_refilled() {
        let m = ModularSettings {
            battery_steps: 150,
            low_fraction: 1.0 / 3.0,
            obstacle_threshold: 0.1,
            light_threshold: 0.02,
            follow_dead_zone_deg: 20.0,
            avoid_persistence_steps: 5,
            charge_while_avoiding: true,
        };
        let mut b = Battery::new(&m);
        for _ in 0..100 {
            assert_eq!(b.select(), Behaviour::Avoid);
            assert!(!b.after_step(false, true));
        }
        assert_eq!(b.level, 50);
        assert_eq!(b.select(), Behaviour::Home);
        assert!(b.after_step(true, true), "entering the area charges");
        assert_eq!((b.level, b.behaviour, b.charges), (150, Behaviour::Avoid, 1));
        assert!(!b.after_step(true, true), "staying on it does not charge again");
        assert_eq!(b.level, 149);
    }
}
