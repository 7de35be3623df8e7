//! How far a sensor's cone reaches before it meets a wall or a fixed obstacle, so that a cone is
//! never drawn through what it senses. Drawing only: the readings come from the tables.

use crate::spec::{EnvironmentSpec, ObstacleSpec};

/// The distance from `from` along the unit direction `dir` to the first wall or fixed obstacle
/// of `env`, at most `max_mm`. Moving obstacles are left out (they are drawn where they are).
pub fn reach_mm(env: &EnvironmentSpec, from: [f32; 2], dir: [f32; 2], max_mm: f32) -> f32 {
    let (w, h) = (env.arena.width_mm, env.arena.height_mm);
    let mut t = max_mm;
    // The walls, from inside the arena.
    for (d, o, edge) in [(dir[0], from[0], w), (dir[1], from[1], h)] {
        if d > 0.0 {
            t = t.min((edge - o) / d);
        } else if d < 0.0 {
            t = t.min(-o / d);
        }
    }
    for obstacle in &env.obstacles {
        match obstacle {
            ObstacleSpec::Circle { center_mm, radius_mm, motion: None, .. } => {
                if let Some(hit) = to_circle(from, dir, *center_mm, *radius_mm) {
                    t = t.min(hit);
                }
            }
            ObstacleSpec::Circle { .. } => {}
            ObstacleSpec::Polygon { points_mm, .. } => {
                for (a, b) in points_mm.iter().zip(points_mm.iter().cycle().skip(1)) {
                    if let Some(hit) = to_segment(from, dir, *a, *b) {
                        t = t.min(hit);
                    }
                }
            }
        }
    }
    t.max(0.0)
}

/// The nearest non-negative distance along the ray to a circle's edge (0 from inside it).
fn to_circle(from: [f32; 2], dir: [f32; 2], center: [f32; 2], radius: f32) -> Option<f32> {
    let (ox, oy) = (from[0] - center[0], from[1] - center[1]);
    let b = ox * dir[0] + oy * dir[1];
    let c = ox * ox + oy * oy - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let disc = b * b - c;
    (disc >= 0.0 && -b - disc.sqrt() >= 0.0).then(|| -b - disc.sqrt())
}

/// The distance along the ray to the segment `a`–`b`, if it crosses it.
fn to_segment(from: [f32; 2], dir: [f32; 2], a: [f32; 2], b: [f32; 2]) -> Option<f32> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let denom = dir[0] * e[1] - dir[1] * e[0];
    if denom.abs() < 1e-9 {
        return None;
    }
    let d = [a[0] - from[0], a[1] - from[1]];
    let t = (d[0] * e[1] - d[1] * e[0]) / denom;
    let u = (d[0] * dir[1] - d[1] * dir[0]) / denom;
    (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arena_with(obstacles: &str) -> EnvironmentSpec {
        EnvironmentSpec::parse(
            &format!("name = 't'\n[arena]\nwidth_mm = 1000\nheight_mm = 800\n{obstacles}"),
            "t",
        )
        .unwrap()
    }

    #[test]
    fn a_ray_stops_at_the_first_wall_circle_or_polygon_edge() {
        let empty = arena_with("");
        assert_eq!(reach_mm(&empty, [990.0, 400.0], [1.0, 0.0], 50.0), 10.0, "the east wall");
        assert_eq!(reach_mm(&empty, [500.0, 400.0], [1.0, 0.0], 50.0), 50.0, "nothing in range");
        let circle = arena_with("[[obstacles]]\nshape = 'circle'\ncenter_mm = [500, 400]\nradius_mm = 20\n");
        assert!((reach_mm(&circle, [450.0, 400.0], [1.0, 0.0], 50.0) - 30.0).abs() < 1e-4);
        assert_eq!(reach_mm(&circle, [450.0, 450.0], [1.0, 0.0], 50.0), 50.0, "it passes by");
        let square = arena_with(
            "[[obstacles]]\nshape = 'polygon'\npoints_mm = [[600, 300], [700, 300], [700, 500], [600, 500]]\n",
        );
        assert!((reach_mm(&square, [580.0, 400.0], [1.0, 0.0], 50.0) - 20.0).abs() < 1e-4);
    }
}
