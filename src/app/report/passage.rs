//! The passage between two groups of obstacles, and whether a life's path goes through it: what
//! a claim that a controller "finds the passage" is measured by.

use crate::brain::Genome;
use crate::rng::SimRng;
use crate::spec::{EnvironmentSpec, ObstacleSpec};
use crate::task::Task;

/// How many of a champion's test lives crossed the passage between its environment's two groups
/// of obstacles, of how many; or why that cannot be measured there.
pub type PassageCount = Result<(usize, usize), String>;

/// The segments a body of radius `radius_mm` passes through between groups of obstacles: still
/// cylinders closer than the body's width, surface to surface, are one group (it cannot pass
/// between them); between each two groups, the shortest segment from surface to surface.
pub fn passages(env: &EnvironmentSpec, radius_mm: f32) -> Vec<[[f32; 2]; 2]> {
    let circles: Vec<([f32; 2], f32)> = env
        .obstacles
        .iter()
        .filter_map(|o| match o {
            ObstacleSpec::Circle { center_mm, radius_mm, motion: None, .. } => Some((*center_mm, *radius_mm)),
            _ => None,
        })
        .collect();
    let gap = |a: &([f32; 2], f32), b: &([f32; 2], f32)| (a.0[0] - b.0[0]).hypot(a.0[1] - b.0[1]) - a.1 - b.1;
    // Groups by joining every two cylinders the body cannot pass between, until none changes.
    let mut group: Vec<usize> = (0..circles.len()).collect();
    let mut changed = true;
    while changed {
        changed = false;
        for i in 0..circles.len() {
            for j in 0..circles.len() {
                if gap(&circles[i], &circles[j]) < 2.0 * radius_mm && group[j] > group[i] {
                    group[j] = group[i];
                    changed = true;
                }
            }
        }
    }
    let mut ids: Vec<usize> = group.clone();
    ids.sort_unstable();
    ids.dedup();
    let mut segments = Vec::new();
    for (k, &a) in ids.iter().enumerate() {
        for &b in &ids[k + 1..] {
            let pairs = (0..circles.len())
                .filter(|i| group[*i] == a)
                .flat_map(|i| (0..circles.len()).filter(|j| group[*j] == b).map(move |j| (i, j)));
            let Some((i, j)) = pairs.min_by(|p, q| {
                gap(&circles[p.0], &circles[p.1]).total_cmp(&gap(&circles[q.0], &circles[q.1]))
            }) else {
                continue;
            };
            let ((c1, r1), (c2, r2)) = (circles[i], circles[j]);
            let d = (c2[0] - c1[0]).hypot(c2[1] - c1[1]);
            let unit = [(c2[0] - c1[0]) / d, (c2[1] - c1[1]) / d];
            segments.push([
                [c1[0] + unit[0] * r1, c1[1] + unit[1] * r1],
                [c2[0] - unit[0] * r2, c2[1] - unit[1] * r2],
            ]);
        }
    }
    segments
}

/// Whether the segments `p` and `q` cross (touching counts).
fn crosses(p: [[f32; 2]; 2], q: [[f32; 2]; 2]) -> bool {
    let side = |a: [f32; 2], b: [f32; 2], c: [f32; 2]| {
        let v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if v > 0.0 {
            1
        } else if v < 0.0 {
            -1
        } else {
            0
        }
    };
    let (d1, d2) = (side(q[0], q[1], p[0]), side(q[0], q[1], p[1]));
    let (d3, d4) = (side(p[0], p[1], q[0]), side(p[0], p[1], q[1]));
    d1 * d2 <= 0 && d3 * d4 <= 0 && (d1, d2, d3, d4) != (0, 0, 0, 0)
}

/// Whether a path (the body's centre, step by step) crosses `passage`.
pub fn passes(path: &[[f32; 2]], passage: [[f32; 2]; 2]) -> bool {
    path.windows(2).any(|w| crosses([w[0], w[1]], passage))
}

/// `genome`'s lives `0..lives` (life `l` from `rng_of(l)`, as the report tests it) that cross the
/// passage between the two groups of obstacles of the task's environment.
pub fn passage_count(
    task: &dyn Task,
    genome: &Genome,
    lives: usize,
    rng_of: impl Fn(usize) -> SimRng,
) -> PassageCount {
    let env = task.home();
    let segments = passages(env, task.body_radius_mm());
    let [passage] = segments[..] else {
        return Err(format!(
            "{} has {} passages between groups of obstacles, not the one this claim is about",
            env.name,
            segments.len()
        ));
    };
    let crossed = (0..lives)
        .filter(|&l| {
            let mut rng = rng_of(l);
            let Some(start) = task.start(0, &mut rng) else { return false };
            passes(&task.relive(0, genome, start, &mut rng).positions(), passage)
        })
        .count();
    Ok((crossed, lives))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env3() -> EnvironmentSpec {
        EnvironmentSpec::load("env3").unwrap()
    }

    #[test]
    fn env3_has_one_passage_between_its_two_groups() {
        let p = passages(&env3(), 27.5);
        assert_eq!(p.len(), 1, "{p:?}");
        let [[x0, y0], [x1, y1]] = p[0];
        assert!((x0 - 345.0).abs() < 1e-3 && (x1 - 655.0).abs() < 1e-3, "{p:?}");
        assert!((y0 - 500.0).abs() < 1e-3 && (y1 - 500.0).abs() < 1e-3, "{p:?}");
        // A body wider than the passage finds none: the six cylinders are one group.
        assert!(passages(&env3(), 160.0).is_empty());
    }

    #[test]
    fn a_path_passes_only_through_the_gap() {
        let passage = passages(&env3(), 27.5)[0];
        assert!(passes(&[[500.0, 400.0], [505.0, 480.0], [510.0, 560.0]], passage));
        // Beside the gap, across the line of obstacles' centres, or never reaching it.
        assert!(!passes(&[[200.0, 400.0], [200.0, 600.0]], passage));
        assert!(!passes(&[[500.0, 400.0], [500.0, 499.0], [600.0, 450.0]], passage));
    }
}
