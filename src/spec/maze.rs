//! Maze files: the walls of a maze task (`task = "maze"`) and its robot, as data: Kheperax's
//! standard maze is `assets/mazes/kheperax-standard.toml`.

use serde::{Deserialize, Serialize};

use super::environment::{ArenaSpec, MAX_OBSTACLES};
use crate::error::InputError;

/// The most lasers a maze robot may have: each is an input of its policy.
pub const MAX_LASERS: usize = 64;

/// A maze file (TOML): an arena from (0, 0) to (width, height), y up, walled, with walls inside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeFile {
    /// The maze's name, in errors, reports and recordings.
    pub name: String,
    /// What it is, in words.
    #[serde(default)]
    pub description: String,
    /// The walled arena.
    pub arena: ArenaSpec,
    /// The walls inside it and the robot.
    pub maze: MazeSpec,
}

/// A maze's walls, its unit and its robot (`[maze]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeSpec {
    /// The length the lasers read and the fitness adds up in (Kheperax's unit square's side).
    pub unit_mm: f32,
    /// The walls inside the arena, each from one end to the other.
    #[serde(deserialize_with = "walls")]
    pub walls_mm: Vec<[[f32; 2]; 2]>,
    /// The robot (`[maze.robot]`).
    pub robot: MazeRobotSpec,
    /// Where the robot is to go, for a task that has a goal (`[maze.target]`, optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<MazeTargetSpec>,
}

/// A maze's target: a disk the robot is to reach (`[maze.target]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeTargetSpec {
    /// Its centre.
    #[serde(deserialize_with = "point")]
    pub position_mm: [f32; 2],
    /// Its radius: a robot whose centre is nearer than this is in it.
    pub radius_mm: f32,
}

/// The maze robot: a disk with two wheels, lasers and two bumpers (`[maze.robot]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeRobotSpec {
    /// The body's radius; the wheels are a diameter apart.
    pub radius_mm: f32,
    /// Where every episode starts.
    #[serde(deserialize_with = "point")]
    pub start_mm: [f32; 2],
    /// The heading it starts with, counter-clockwise from +x.
    pub start_heading_deg: f32,
    /// A wheel's displacement in a step at action 1 (actions are clipped to -1..1).
    pub wheel_step_mm: f32,
    /// The lasers' directions, counter-clockwise from the heading.
    pub laser_angles_deg: Vec<f32>,
    /// How far a laser sees, from the centre.
    pub laser_range_mm: f32,
    /// What a laser that sees no wall reads.
    pub laser_no_hit: f32,
}

/// A point of exactly two numbers: a longer or shorter list is refused, not cut.
fn point<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f32; 2], D::Error> {
    exactly_two(Vec::<f32>::deserialize(d)?, "a point of 2 numbers (x, y in mm)")
}

/// Walls of exactly two points of two numbers each.
fn walls<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[[f32; 2]; 2]>, D::Error> {
    Vec::<Vec<Vec<f32>>>::deserialize(d)?
        .into_iter()
        .map(|wall| {
            let ends = wall
                .into_iter()
                .map(|p| exactly_two(p, "a wall's end of 2 numbers (x, y in mm)"))
                .collect::<Result<Vec<_>, _>>()?;
            exactly_two(ends, "a wall of 2 ends")
        })
        .collect()
}

fn exactly_two<T: Copy, E: serde::de::Error>(v: Vec<T>, what: &str) -> Result<[T; 2], E> {
    <[T; 2]>::try_from(v.as_slice()).map_err(|_| E::custom(format!("{what}, not {}", v.len())))
}

/// The built-in mazes (`assets/mazes`), embedded: `(name, TOML text)`. Kheperax 0.2.0's maps
/// (`kheperax/envs/maze_maps.py`), plain and made "quad" (`kheperax/tasks/quad.py`); the standard
/// maze first.
pub const BUILTIN_MAZES: [(&str, &str); 6] = [
    ("kheperax-standard", include_str!("../../assets/mazes/kheperax-standard.toml")),
    ("kheperax-pointmaze", include_str!("../../assets/mazes/kheperax-pointmaze.toml")),
    ("kheperax-snake", include_str!("../../assets/mazes/kheperax-snake.toml")),
    ("kheperax-standard-quad", include_str!("../../assets/mazes/kheperax-standard-quad.toml")),
    ("kheperax-pointmaze-quad", include_str!("../../assets/mazes/kheperax-pointmaze-quad.toml")),
    ("kheperax-snake-quad", include_str!("../../assets/mazes/kheperax-snake-quad.toml")),
];

impl MazeFile {
    /// A built-in maze by name, or a maze file by path.
    pub fn load(name_or_path: &str) -> Result<MazeFile, InputError> {
        if let Some((_, text)) = BUILTIN_MAZES.iter().find(|(n, _)| *n == name_or_path) {
            return MazeFile::parse(text, &format!("<builtin {name_or_path}>"));
        }
        let text = crate::error::read_text_for(
            std::path::Path::new(name_or_path),
            format!(" (built-in mazes: {})", BUILTIN_MAZES.map(|(n, _)| n).join(", ")),
        )?;
        MazeFile::parse(&text, name_or_path)
    }

    /// A maze from its TOML text, validated; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<MazeFile, InputError> {
        let file: MazeFile = toml::from_str(text).map_err(|e| InputError::toml(origin, &e))?;
        file.validate(origin)?;
        Ok(file)
    }

    /// The four sides of the arena and the walls inside it: every segment a body meets.
    pub fn all_walls_mm(&self) -> Vec<[[f32; 2]; 2]> {
        let (w, h) = (self.arena.width_mm, self.arena.height_mm);
        let sides = [[[0.0, 0.0], [w, 0.0]], [[0.0, 0.0], [0.0, h]], [[0.0, h], [w, h]], [[w, h], [w, 0.0]]];
        self.maze.walls_mm.iter().copied().chain(sides).collect()
    }

    /// Checks what serde cannot: finite sizes, walls inside the arena, a robot that starts clear.
    pub fn validate(&self, origin: &str) -> Result<(), InputError> {
        let bad = |field: &str, expected: String| InputError::Field {
            file: origin.into(),
            field: field.into(),
            expected,
        };
        if self.name.trim().is_empty() || self.name.len() > 64 || self.name.chars().any(char::is_control) {
            return Err(bad(
                "name",
                format!(
                    "a name of 1-64 characters, no control characters, not `{}`",
                    self.name.escape_debug()
                ),
            ));
        }
        let (w, h) = (self.arena.width_mm, self.arena.height_mm);
        for (name, v) in [("arena.width_mm", w), ("arena.height_mm", h)] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0e6) {
                return Err(bad(name, format!("a finite size in mm, above 0 and at most 1e6, not {v}")));
            }
        }
        let m = &self.maze;
        if !(m.unit_mm.is_finite() && m.unit_mm > 0.0 && m.unit_mm <= 1.0e6) {
            return Err(bad(
                "maze.unit_mm",
                format!("a length above 0 and at most 1e6 mm, not {}", m.unit_mm),
            ));
        }
        if m.walls_mm.len() > MAX_OBSTACLES {
            return Err(bad(
                "maze.walls_mm",
                format!("at most {MAX_OBSTACLES} walls, not {}", m.walls_mm.len()),
            ));
        }
        let inside = |p: [f32; 2]| (0.0..=w).contains(&p[0]) && (0.0..=h).contains(&p[1]);
        for (i, [a, b]) in m.walls_mm.iter().enumerate() {
            if !inside(*a) || !inside(*b) || a == b {
                return Err(bad(
                    &format!("maze.walls_mm[{i}]"),
                    format!("a wall of two different ends inside the {w} x {h} mm arena, not {a:?} to {b:?}"),
                ));
            }
        }
        self.validate_robot(origin)?;
        self.validate_target(origin)
    }

    fn validate_target(&self, origin: &str) -> Result<(), InputError> {
        let Some(t) = &self.maze.target else { return Ok(()) };
        let bad = |field: &str, expected: String| InputError::Field {
            file: origin.into(),
            field: format!("maze.target.{field}"),
            expected,
        };
        let (w, h) = (self.arena.width_mm, self.arena.height_mm);
        let [x, y] = t.position_mm;
        if !(x.is_finite() && y.is_finite() && (0.0..=w).contains(&x) && (0.0..=h).contains(&y)) {
            return Err(bad(
                "position_mm",
                format!("a point inside the {w} x {h} mm arena, not {:?}", t.position_mm),
            ));
        }
        if !(t.radius_mm.is_finite() && t.radius_mm > 0.0 && t.radius_mm <= w.max(h)) {
            return Err(bad(
                "radius_mm",
                format!(
                    "a length above 0 and at most the arena's side ({} mm), not {}",
                    w.max(h),
                    t.radius_mm
                ),
            ));
        }
        Ok(())
    }

    fn validate_robot(&self, origin: &str) -> Result<(), InputError> {
        let bad = |field: &str, expected: String| InputError::Field {
            file: origin.into(),
            field: format!("maze.robot.{field}"),
            expected,
        };
        let r = &self.maze.robot;
        let side = self.arena.width_mm.min(self.arena.height_mm);
        if !(r.radius_mm.is_finite() && r.radius_mm > 0.0 && 2.0 * r.radius_mm < side) {
            return Err(bad(
                "radius_mm",
                format!("above 0 and under half the arena's side, not {}", r.radius_mm),
            ));
        }
        for (field, v, max) in [
            ("wheel_step_mm", r.wheel_step_mm, side),
            (
                "laser_range_mm",
                r.laser_range_mm,
                2.0 * side.max(self.arena.width_mm.max(self.arena.height_mm)),
            ),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return Err(bad(field, format!("a length above 0 and at most {max} mm, not {v}")));
            }
        }
        // The body cannot pass a wall in one step: a move shorter than its diameter that reaches a
        // wall ends touching it (and then stays, as Kheperax's does).
        if r.wheel_step_mm > 2.0 * r.radius_mm {
            return Err(bad(
                "wheel_step_mm",
                format!(
                    "a step of at most the body's diameter ({} mm), so that no move jumps a wall, not {}",
                    2.0 * r.radius_mm,
                    r.wheel_step_mm
                ),
            ));
        }
        // Lengths in the maze's unit stay within a million, so that readings and fitness sums are
        // finite whatever the policy.
        let unit = self.maze.unit_mm;
        if r.wheel_step_mm / unit > 1.0e3 || r.laser_range_mm / unit > 1.0e6 {
            return Err(InputError::Field {
                file: origin.into(),
                field: "maze.unit_mm".into(),
                expected: format!(
                    "a unit of at least wheel_step_mm / 1000 and laser_range_mm / 1e6 ({} mm), not {unit}",
                    (r.wheel_step_mm / 1.0e3).max(r.laser_range_mm / 1.0e6)
                ),
            });
        }
        if !(r.laser_no_hit.is_finite() && r.laser_no_hit.abs() <= 1.0e6) {
            return Err(bad("laser_no_hit", format!("a finite number within ±1e6, not {}", r.laser_no_hit)));
        }
        // An angle beyond a turn or two is a typo (1e30 degrees has no meaning left in f32).
        if !(r.start_heading_deg.is_finite() && r.start_heading_deg.abs() <= 720.0) {
            return Err(bad(
                "start_heading_deg",
                format!("an angle in degrees within ±720, not {}", r.start_heading_deg),
            ));
        }
        if r.laser_angles_deg.len() > MAX_LASERS
            || r.laser_angles_deg.iter().any(|a| !(a.is_finite() && a.abs() <= 720.0))
        {
            return Err(bad(
                "laser_angles_deg",
                format!("at most {MAX_LASERS} angles in degrees, each within ±720"),
            ));
        }
        let [x, y] = r.start_mm;
        let clear = |v: f32, size: f32| v.is_finite() && v > r.radius_mm && v < size - r.radius_mm;
        if !clear(x, self.arena.width_mm) || !clear(y, self.arena.height_mm) {
            return Err(bad(
                "start_mm",
                format!("a start at least a radius inside the arena, not {:?}", r.start_mm),
            ));
        }
        if let Some(i) =
            self.maze.walls_mm.iter().position(|&[a, b]| distance_to_segment([x, y], a, b) <= r.radius_mm)
        {
            return Err(bad(
                "start_mm",
                format!(
                    "a start clear of the walls: the body at {:?} touches maze.walls_mm[{i}]",
                    r.start_mm
                ),
            ));
        }
        Ok(())
    }
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_segment(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> f32 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * dx).powi(2) + (p[1] - a[1] - t * dy).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_maze_is_kheperaxs_standard_maze() {
        let m = MazeFile::load("kheperax-standard").unwrap();
        assert_eq!(m.maze.walls_mm.len(), 9);
        assert_eq!(m.all_walls_mm().len(), 13, "nine inside, four sides");
        assert_eq!((m.maze.robot.radius_mm, m.maze.robot.start_mm), (15.0, [150.0, 150.0]));
    }

    #[test]
    fn every_builtin_maze_parses_validates_and_has_its_target() {
        // (name, inside walls, arena side, start, target): Kheperax 0.2.0's maze_maps.py and quad.py.
        type Expected = (&'static str, usize, f32, [f32; 2], [f32; 2]);
        let expected: [Expected; 6] = [
            ("kheperax-standard", 9, 1000.0, [150.0, 150.0], [150.0, 900.0]),
            ("kheperax-pointmaze", 3, 1000.0, [150.0, 150.0], [900.0, 900.0]),
            ("kheperax-snake", 7, 1000.0, [150.0, 150.0], [900.0, 100.0]),
            ("kheperax-standard-quad", 36, 2000.0, [1000.0, 1000.0], [1150.0, 1900.0]),
            ("kheperax-pointmaze-quad", 12, 2000.0, [1000.0, 1000.0], [1900.0, 1900.0]),
            ("kheperax-snake-quad", 28, 2000.0, [1000.0, 1000.0], [1900.0, 1100.0]),
        ];
        assert_eq!(BUILTIN_MAZES.map(|(n, _)| n), expected.map(|e| e.0));
        for ((name, text), (_, walls, side, start, target)) in BUILTIN_MAZES.iter().zip(expected) {
            let m = MazeFile::parse(text, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(MazeFile::load(name).unwrap(), m, "{name}");
            assert_eq!(m.name, *name);
            assert_eq!(m.maze.walls_mm.len(), walls, "{name}");
            assert_eq!((m.arena.width_mm, m.arena.height_mm), (side, side), "{name}");
            let r = &m.maze.robot;
            assert_eq!((r.start_mm, r.start_heading_deg, r.radius_mm), (start, 90.0, 15.0), "{name}");
            assert_eq!((r.wheel_step_mm, r.laser_range_mm, r.laser_no_hit), (25.0, 200.0, -1.0), "{name}");
            assert_eq!(r.laser_angles_deg, [-45.0, 0.0, 45.0], "{name}");
            assert_eq!(
                m.maze.target,
                Some(MazeTargetSpec { position_mm: target, radius_mm: 50.0 }),
                "{name}"
            );
            // A quad maze is its plain maze's walls about the arena's centre, then with x negated,
            // with y negated and with both (make_quad_config's order).
            if let Some(plain) = name.strip_suffix("-quad") {
                let p = MazeFile::load(plain).unwrap();
                let n = p.maze.walls_mm.len();
                let moved =
                    |w: [[f32; 2]; 2], sx: f32, sy: f32| w.map(|[x, y]| [1000.0 + sx * x, 1000.0 + sy * y]);
                for (k, (sx, sy)) in
                    [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)].into_iter().enumerate()
                {
                    for (i, w) in p.maze.walls_mm.iter().enumerate() {
                        assert_eq!(
                            m.maze.walls_mm[k * n + i],
                            moved(*w, sx, sy),
                            "{name} wall {}",
                            k * n + i
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_maze_without_a_target_is_one_and_a_bad_target_names_its_field() {
        let text = BUILTIN_MAZES[0].1;
        let at = text.find("\n[maze.target]").unwrap();
        let none = MazeFile::parse(&text[..at], "m.toml").unwrap();
        assert_eq!(none.maze.target, None);
        let with = MazeFile::parse(text, "m.toml").unwrap();
        assert_eq!(MazeFile { maze: MazeSpec { target: None, ..with.maze.clone() }, ..with.clone() }, none);
        // Written out and read back, with or without one.
        for m in [&none, &with] {
            let back: MazeFile = toml::from_str(&toml::to_string(m).unwrap()).unwrap();
            assert_eq!(&back, m);
        }
        for (from, to, field) in [
            ("position_mm = [150.0, 900.0]", "position_mm = [150.0, 1900.0]", "maze.target.position_mm"),
            ("position_mm = [150.0, 900.0]", "position_mm = [-1.0, 900.0]", "maze.target.position_mm"),
            ("position_mm = [150.0, 900.0]", "position_mm = [nan, 900.0]", "maze.target.position_mm"),
            ("radius_mm = 50.0", "radius_mm = 0.0", "maze.target.radius_mm"),
            ("radius_mm = 50.0", "radius_mm = -5.0", "maze.target.radius_mm"),
            ("radius_mm = 50.0", "radius_mm = inf", "maze.target.radius_mm"),
        ] {
            let edited = text.replace(from, to);
            assert_ne!(edited, text, "{from}");
            match MazeFile::parse(&edited, "m.toml") {
                Err(InputError::Field { file, field: f, .. }) => {
                    assert_eq!((file.to_string().as_str(), f.as_str()), ("m.toml", field), "{to}")
                }
                other => panic!("{field}: {other:?}"),
            }
        }
        // Unknown fields, a missing radius and a point of three numbers are refused by the parser.
        for (from, to, says) in [
            ("radius_mm = 50.0\n", "radius_mm = 50.0\nreward = 1.0\n", "unknown field `reward`"),
            ("radius_mm = 50.0\n", "\n", "missing field `radius_mm`"),
            ("position_mm = [150.0, 900.0]", "position_mm = [150.0, 900.0, 1.0]", "a point of 2 numbers"),
        ] {
            let edited = text.replace(from, to);
            assert_ne!(edited, text, "{from}");
            match MazeFile::parse(&edited, "m.toml") {
                Err(e @ InputError::Syntax { .. }) => assert!(e.to_string().contains(says), "{e}"),
                other => panic!("{to}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_bad_maze_names_its_field() {
        let text = BUILTIN_MAZES[0].1;
        for (from, to, field) in [
            ("[[250.0, 250.0], [250.0, 750.0]]", "[[250.0, 250.0], [250.0, 1750.0]]", "maze.walls_mm[0]"),
            ("start_mm = [150.0, 150.0]", "start_mm = [250.0, 400.0]", "maze.robot.start_mm"),
            ("radius_mm = 15.0", "radius_mm = -1.0", "maze.robot.radius_mm"),
            ("unit_mm = 1000.0", "unit_mm = 0.0", "maze.unit_mm"),
            ("unit_mm = 1000.0", "unit_mm = 1e-30", "maze.unit_mm"),
            ("laser_no_hit = -1.0", "laser_no_hit = 3e38", "maze.robot.laser_no_hit"),
            ("wheel_step_mm = 25.0", "wheel_step_mm = 1000.0", "maze.robot.wheel_step_mm"),
            ("start_heading_deg = 90.0", "start_heading_deg = 1e30", "maze.robot.start_heading_deg"),
            ("[-45.0, 0.0, 45.0]", "[-45.0, 0.0, 4.5e9]", "maze.robot.laser_angles_deg"),
            ("name = \"kheperax-standard\"", "name = \"\"", "name"),
        ] {
            let edited = text.replace(from, to);
            assert_ne!(edited, text, "{from}");
            match MazeFile::parse(&edited, "m.toml") {
                Err(InputError::Field { file, field: f, .. }) => {
                    assert_eq!((file.to_string().as_str(), f.as_str()), ("m.toml", field))
                }
                other => panic!("{field}: {other:?}"),
            }
        }
        // A point or a wall of more numbers is refused, not cut to two.
        for (from, to) in [
            ("start_mm = [150.0, 150.0]", "start_mm = [150.0, 150.0, 400.0]"),
            ("[[250.0, 250.0], [250.0, 750.0]]", "[[250.0, 250.0, 9.0], [250.0, 750.0]]"),
            ("[[250.0, 250.0], [250.0, 750.0]]", "[[250.0, 250.0], [250.0, 750.0], [1.0, 1.0]]"),
        ] {
            let edited = text.replace(from, to);
            assert!(matches!(MazeFile::parse(&edited, "m.toml"), Err(InputError::Syntax { .. })), "{to}");
        }
    }
}
