//! Environment files: the arena, its obstacles, the lamp and the charging area, as data.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// The most obstacles an environment may have: each is looked at by the broad phase's build and,
/// when it moves, by every step.
pub const MAX_OBSTACLES: usize = 10_000;

/// Which activation matrix an object is sensed through.

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableKind {
    /// A wall's table (`wall.sam`).
    Wall,
    /// A large cylinder's table (`round.sam`).
    Round,
    /// A small cylinder's table (`small.sam`).
    Small,
}

impl TableKind {
    /// Every kind, in the order above.
    pub const ALL: [TableKind; 3] = [TableKind::Wall, TableKind::Round, TableKind::Small];

    /// The kind's name in files, and its table's file name without `.sam`.
    pub fn file_stem(self) -> &'static str {
        match self {
            TableKind::Wall => "wall",
            TableKind::Round => "round",
            TableKind::Small => "small",
        }
    }
}

/// One obstacle as an environment file describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A cylinder (`shape = "circle"`), still or moving.
    Circle {
        /// Its centre (a moving one's start).
        center_mm: [f32; 2],
        /// Its radius.
        radius_mm: f32,
        /// The table it is sensed through; `round` by default.
        #[serde(default = "default_round")]
        table: TableKind,
        /// A moving cylinder: how it moves from `center_mm`, where it starts.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<ObstacleMotion>,
    },
    /// A convex polygon, vertices in counter-clockwise or clockwise order.
    Polygon {
        /// Its vertices.
        points_mm: Vec<[f32; 2]>,
        /// The table it is sensed through; `wall` by default.
        #[serde(default = "default_wall")]
        table: TableKind,
    },
}

/// How a moving circle moves, at a constant speed along its track. It never pushes into the robot:
/// a move that would overlap the robot's body is not made that step (the obstacle waits).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleMotion {
    /// Back and forth along the segment from its `center_mm` to `to_mm`.
    Segment {
        /// The far end of the segment.
        to_mm: [f32; 2],
        /// Its speed along the track.
        speed_mm_per_s: f32,
    },
    /// Around `around_mm`, counter-clockwise, at the distance its `center_mm` starts from it.
    Orbit {
        /// The centre of the orbit.
        around_mm: [f32; 2],
        /// Its speed along the track.
        speed_mm_per_s: f32,
    },
}

impl ObstacleMotion {
    /// The centre after travelling `travelled_mm` along the track from `start`.
    pub fn position(&self, start: [f32; 2], travelled_mm: f32) -> [f32; 2] {
        match *self {
            ObstacleMotion::Segment { to_mm, .. } => {
                let (dx, dy) = (to_mm[0] - start[0], to_mm[1] - start[1]);
                let length = (dx * dx + dy * dy).sqrt();
                if length <= 0.0 {
                    return start;
                }
                let u = travelled_mm.rem_euclid(2.0 * length);
                let along = if u <= length { u } else { 2.0 * length - u } / length;
                [start[0] + dx * along, start[1] + dy * along]
            }
            ObstacleMotion::Orbit { around_mm, .. } => {
                let (dx, dy) = (start[0] - around_mm[0], start[1] - around_mm[1]);
                let r = (dx * dx + dy * dy).sqrt();
                if r <= 0.0 {
                    return start;
                }
                let angle = dy.atan2(dx) + travelled_mm / r;
                [around_mm[0] + r * angle.cos(), around_mm[1] + r * angle.sin()]
            }
        }
    }

    /// The length of one whole cycle of the track from `start`: there and back along a segment,
    /// once round an orbit.
    pub fn cycle_mm(&self, start: [f32; 2]) -> f32 {
        let to = |p: [f32; 2]| ((p[0] - start[0]).powi(2) + (p[1] - start[1]).powi(2)).sqrt();
        match *self {
            ObstacleMotion::Segment { to_mm, .. } => 2.0 * to(to_mm),
            ObstacleMotion::Orbit { around_mm, .. } => std::f32::consts::TAU * to(around_mm),
        }
    }

    /// `points + 1` centres evenly along one cycle of the track from `start`, both ends included:
    /// what the world views and the figures draw the track with.
    pub fn track(&self, start: [f32; 2], points: usize) -> Vec<[f32; 2]> {
        let cycle = self.cycle_mm(start);
        (0..=points).map(|k| self.position(start, cycle * k as f32 / points.max(1) as f32)).collect()
    }

    /// The obstacle's speed along its track.
    pub fn speed_mm_per_s(&self) -> f32 {
        match *self {
            ObstacleMotion::Segment { speed_mm_per_s, .. } | ObstacleMotion::Orbit { speed_mm_per_s, .. } => {
                speed_mm_per_s
            }
        }
    }
}

fn default_round() -> TableKind {
    TableKind::Round
}
fn default_wall() -> TableKind {
    TableKind::Wall
}

/// The walled arena, from (0, 0) to (width, height).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaSpec {
    /// Its size along x.
    pub width_mm: f32,
    /// Its size along y.
    pub height_mm: f32,
}

/// The lamp the modular mode homes toward, sensed by the ambient light sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LampSpec {
    /// Where it is.
    pub position_mm: [f32; 2],
}

/// The charging area: a disc on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChargingAreaSpec {
    /// Its centre.
    pub center_mm: [f32; 2],
    /// Its radius.
    pub radius_mm: f32,
}

/// An environment file (TOML): arena from (0, 0) to (width, height), y up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// The environment's name (`env1`), in errors, reports and recordings.
    pub name: String,
    /// What it is, in words.
    #[serde(default)]
    pub description: String,
    /// The walled arena.
    pub arena: ArenaSpec,
    /// The obstacles inside it (the walls are the arena's).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The light the modular mode homes toward.
    #[serde(default)]
    pub lamp: Option<LampSpec>,
    /// Where the modular mode's battery is refilled; the floor sensor reads 1 over it.
    #[serde(default)]
    pub charging_area: Option<ChargingAreaSpec>,
}

/// The built-in environments (`assets/environments`), embedded: `(name, TOML text)`.
pub const BUILTIN_ENVIRONMENTS: [(&str, &str); 4] = [
    ("env1", include_str!("../../assets/environments/env1.toml")),
    ("env2", include_str!("../../assets/environments/env2.toml")),
    ("env3", include_str!("../../assets/environments/env3.toml")),
    ("env4", include_str!("../../assets/environments/env4.toml")),
];

impl EnvironmentSpec {
    /// A lamp and a charging area: what the modular mode needs to home and recharge.
    pub fn has_charger(&self) -> bool {
        self.lamp.is_some() && self.charging_area.is_some()
    }

    /// The environment's identity as a number: FNV-1a over its description (its name, arena and
    /// obstacles), so that two commands that test in it draw the same poses. (It writes the whole
    /// description: compute it once per environment, not per life.)
    pub fn key(&self) -> u64 {
        let text = serde_json::to_string(self).unwrap_or_else(|_| self.name.clone());
        text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    }

    /// A built-in environment by name, or an environment file by path.
    pub fn load(name_or_path: &str) -> Result<Self, InputError> {
        let builtin = || BUILTIN_ENVIRONMENTS.map(|(n, _)| n).join(", ");
        if name_or_path.trim().is_empty() {
            return Err(InputError::Syntax {
                file: "an empty name".into(),
                message: format!("give a built-in environment ({}) or an environment file's path", builtin()),
            });
        }
        if let Some((_, text)) = BUILTIN_ENVIRONMENTS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::parse(text, &format!("<builtin {name_or_path}>"));
        }
        let text = crate::error::read_text_for(
            std::path::Path::new(name_or_path),
            format!(" (built-in environments are {})", builtin()),
        )?;
        Self::parse(&text, name_or_path)
    }

    /// An environment from its TOML text, validated; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, InputError> {
        let spec: EnvironmentSpec = toml::from_str(text).map_err(|e| InputError::toml(origin, &e))?;
        spec.validate(origin)?;
        Ok(spec)
    }

    /// Checks what serde cannot: finite positive sizes, obstacles inside the arena, convex polygons.
    pub fn validate(&self, origin: &str) -> Result<(), InputError> {
        let bad = |field: String, expected: &str| InputError::Field {
            file: origin.into(),
            field,
            expected: expected.into(),
        };
        let (w, h) = (self.arena.width_mm, self.arena.height_mm);
        for (name, v) in [("arena.width_mm", w), ("arena.height_mm", h)] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0e6) {
                return Err(bad(name.into(), "a finite size in mm, above 0 and at most 1e6"));
            }
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(bad(
                "obstacles".into(),
                &format!("at most {MAX_OBSTACLES} obstacles, not {}", self.obstacles.len()),
            ));
        }
        let inside = |p: [f32; 2]| {
            p[0].is_finite() && p[1].is_finite() && (0.0..=w).contains(&p[0]) && (0.0..=h).contains(&p[1])
        };
        for (i, o) in self.obstacles.iter().enumerate() {
            self.check_obstacle(i, o, origin)?;
        }
        if let Some(l) = &self.lamp
            && !inside(l.position_mm)
        {
            return Err(bad("lamp.position_mm".into(), "a point inside the arena"));
        }
        if let Some(c) = &self.charging_area {
            if !inside(c.center_mm) {
                return Err(bad("charging_area.center_mm".into(), "a point inside the arena"));
            }
            if !(c.radius_mm.is_finite() && c.radius_mm > 0.0) {
                return Err(bad("charging_area.radius_mm".into(), "a finite radius above 0"));
            }
        }
        Ok(())
    }

    /// Obstacle `i`: inside the arena; a circle of a finite radius, moving (if it moves) at a
    /// sensible speed to a point inside the arena; a polygon convex and of 3 to 1024 vertices.
    fn check_obstacle(&self, i: usize, o: &ObstacleSpec, origin: &str) -> Result<(), InputError> {
        let bad = |field: String, expected: &str| InputError::Field {
            file: origin.into(),
            field,
            expected: expected.into(),
        };
        let (w, h) = (self.arena.width_mm, self.arena.height_mm);
        let inside = |p: [f32; 2]| self.inside(p);
        match o {
            ObstacleSpec::Circle { center_mm, radius_mm, motion, .. } => {
                if !inside(*center_mm) {
                    return Err(bad(
                        format!("obstacles[{i}].center_mm"),
                        &format!("a point inside the arena (0..{w}, 0..{h})"),
                    ));
                }
                if !(radius_mm.is_finite() && *radius_mm > 0.0 && *radius_mm <= w.max(h)) {
                    return Err(bad(format!("obstacles[{i}].radius_mm"), "a finite radius above 0"));
                }
                if let Some(m) = motion {
                    let speed = m.speed_mm_per_s();
                    if !(speed.is_finite() && speed > 0.0 && speed <= 10_000.0) {
                        return Err(bad(
                            format!("obstacles[{i}].motion.speed_mm_per_s"),
                            "a speed above 0 and at most 10000 mm/s",
                        ));
                    }
                    let point = match m {
                        ObstacleMotion::Segment { to_mm, .. } => ("to_mm", *to_mm),
                        ObstacleMotion::Orbit { around_mm, .. } => ("around_mm", *around_mm),
                    };
                    if !inside(point.1) || point.1 == *center_mm {
                        return Err(bad(
                            format!("obstacles[{i}].motion.{}", point.0),
                            &format!("a point inside the arena (0..{w}, 0..{h}), not the circle's centre"),
                        ));
                    }
                }
            }
            ObstacleSpec::Polygon { points_mm, .. } => {
                if points_mm.len() < 3 || points_mm.len() > 1024 {
                    return Err(bad(format!("obstacles[{i}].points_mm"), "3 to 1024 vertices"));
                }
                if let Some(j) = points_mm.iter().position(|p| !inside(*p)) {
                    return Err(bad(
                        format!("obstacles[{i}].points_mm[{j}]"),
                        &format!("a point inside the arena (0..{w}, 0..{h})"),
                    ));
                }
                if !is_convex(points_mm) {
                    return Err(bad(
                        format!("obstacles[{i}].points_mm"),
                        "the vertices of a convex polygon with non-zero area, in order",
                    ));
                }
            }
        }
        Ok(())
    }

    /// A finite point within the arena, its walls included.
    fn inside(&self, p: [f32; 2]) -> bool {
        let (w, h) = (self.arena.width_mm, self.arena.height_mm);
        p[0].is_finite() && p[1].is_finite() && (0.0..=w).contains(&p[0]) && (0.0..=h).contains(&p[1])
    }

    /// Where the lamp is, if there is one.
    pub fn lamp_position(&self) -> Option<Point2<f32>> {
        self.lamp.as_ref().map(|l| Point2::new(l.position_mm[0], l.position_mm[1]))
    }
}

fn is_convex(points: &[[f32; 2]]) -> bool {
    let n = points.len();
    let mut sign = 0.0f32;
    let mut area2 = 0.0f32;
    for i in 0..n {
        let a = Vector2::from(points[i]);
        let b = Vector2::from(points[(i + 1) % n]);
        let c = Vector2::from(points[(i + 2) % n]);
        let cross = (b - a).perp(&(c - b));
        area2 += a.perp(&b);
        if cross.abs() > 1e-6 {
            if sign == 0.0 {
                sign = cross.signum();
            } else if cross.signum() != sign {
                return false;
            }
        }
    }
    area2.abs() > 1e-3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_environments_parse_and_validate() {
        for (name, _) in BUILTIN_ENVIRONMENTS {
            let env = EnvironmentSpec::load(name).unwrap();
            assert_eq!(env.name, name);
        }
        assert_eq!(EnvironmentSpec::load("env2").unwrap().obstacles.len(), 7);
        assert_eq!(EnvironmentSpec::load("env3").unwrap().obstacles.len(), 6);
        assert!(EnvironmentSpec::load("env1").unwrap().lamp.is_some());
    }

    #[test]
    fn rejects_obstacle_outside_and_concave_polygon() {
        let outside = "name='x'\n[arena]\nwidth_mm=100.0\nheight_mm=100.0\n[[obstacles]]\nshape='circle'\ncenter_mm=[150.0,50.0]\nradius_mm=5.0\n";
        let e = EnvironmentSpec::parse(outside, "f.toml").unwrap_err().to_string();
        assert!(e.contains("obstacles[0].center_mm"), "{e}");
        let concave = "name='x'\n[arena]\nwidth_mm=100.0\nheight_mm=100.0\n[[obstacles]]\nshape='polygon'\npoints_mm=[[10.0,10.0],[50.0,10.0],[30.0,20.0],[50.0,50.0],[10.0,50.0]]\n";
        let e = EnvironmentSpec::parse(concave, "f.toml").unwrap_err().to_string();
        assert!(e.contains("convex"), "{e}");
    }
}
