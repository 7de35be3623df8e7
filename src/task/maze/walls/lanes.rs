//! [`Walls::sense`] for [`LANES`] robots at once, one a lane: each loop over the lanes does the
//! same IEEE operations on each lane's operands as the single query does, in the same order, so
//! the compiler can run it in vector registers and each lane's result is the single query's bit
//! for bit. The branches become masks: every wall is tested in every lane (a wall the single
//! query skips by its box is one no cast hits and no body touches, so the results are the same).
//! A lane whose ray meets parry's rare branches (a ray parallel to a wall, or of no length) is
//! sensed again by [`Walls::sense`] itself; `atan2`, for a bumper, runs lane by lane, and only for
//! a wall nearer than the radius.

#![allow(clippy::needless_range_loop, reason = "a loop over the lanes indexes each lane's values alike")]

use super::{Contacts, EPS, LaserRay, Sensed, Walls};
use crate::sim::Pose;

/// Robots sensed at once.
pub const LANES: usize = 16;

/// One value a lane.
pub type Lanes = [f32; LANES];

/// Where the robot of each lane is.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LanePoses {
    /// The centres' x.
    pub x_mm: Lanes,
    /// The centres' y.
    pub y_mm: Lanes,
    /// The headings.
    pub heading_rad: Lanes,
}

impl LanePoses {
    /// The pose of lane `l`.
    #[inline(always)]
    pub fn get(&self, l: usize) -> Pose {
        Pose { x_mm: self.x_mm[l], y_mm: self.y_mm[l], heading_rad: self.heading_rad[l] }
    }

    /// Lane `l` set to `p`.
    #[inline(always)]
    pub fn set(&mut self, l: usize, p: Pose) {
        (self.x_mm[l], self.y_mm[l], self.heading_rad[l]) = (p.x_mm, p.y_mm, p.heading_rad);
    }
}

/// One laser's direction in each lane and its squared norm: [`LaserRay`] a lane.
#[derive(Debug, Clone, Copy, Default)]
struct LaneRay {
    v: [Lanes; 2],
    vv: Lanes,
}

impl LaneRay {
    /// The ray at each lane's heading plus `angle_rad`, as [`LaserRay::at`] makes it.
    #[inline(always)]
    fn at(heading_rad: &Lanes, angle_rad: f32) -> LaneRay {
        let mut ray = LaneRay::default();
        for l in 0..LANES {
            let a = heading_rad[l] + angle_rad;
            (ray.v[0][l], ray.v[1][l]) = (a.cos(), a.sin());
        }
        for l in 0..LANES {
            ray.vv[l] = 0.0 + (ray.v[0][l] * ray.v[0][l] + ray.v[1][l] * ray.v[1][l]);
        }
        ray
    }
}

impl Walls {
    /// [`Walls::sense`] of the robot of each lane at `at`, its lasers at `laser_angles_rad` from
    /// the heading, into `out` (made for these walls).
    #[inline(always)]
    pub fn sense_lanes(&self, at: &LanePoses, laser_angles_rad: &[f32], out: &mut LaneSenses) {
        let mut odd = [false; LANES];
        for (ray, &angle) in out.rays.iter_mut().zip(laser_angles_rad) {
            *ray = LaneRay::at(&at.heading_rad, angle);
            for l in 0..LANES {
                odd[l] |= ray.vv[l] <= EPS;
            }
        }
        out.nearest.fill([f32::INFINITY; LANES]);
        let body = out.body;
        let mut contacts: [Contacts; LANES] = Default::default();
        for w in &self.walls {
            let (mut seen, mut touched) = (false, false);
            for l in 0..LANES {
                let apart = w.box_distance_sq([at.x_mm[l], at.y_mm[l]]);
                seen |= apart <= body.seen_sq;
                touched |= apart <= body.touched_sq;
            }
            if !(seen || touched) {
                continue;
            }
            let (mut r, mut f) = ([[0.0; LANES]; 2], [0.0; LANES]);
            for l in 0..LANES {
                (r[0][l], r[1][l]) = (at.x_mm[l] - w.a[0], at.y_mm[l] - w.a[1]);
                f[l] = w.d[0] * r[0][l] + w.d[1] * r[1][l];
            }
            if seen {
                for (ray, best) in out.rays.iter().zip(out.nearest.iter_mut()) {
                    w.cast_lanes(ray, &r, &f, body.range_mm, best, &mut odd);
                }
            }
            if touched {
                w.touch_lanes(at, &f, &body, &mut contacts);
            }
        }
        for l in 0..LANES {
            out.sensed[l] = contacts[l].sensed();
        }
        if odd.contains(&true) {
            self.sense_odd_lanes(at, laser_angles_rad, &body, &odd, out);
        }
    }

    /// The lanes marked `odd` sensed again, each by [`Walls::sense`].
    #[cold]
    #[inline(never)]
    fn sense_odd_lanes(
        &self,
        at: &LanePoses,
        laser_angles_rad: &[f32],
        body: &Body,
        odd: &[bool; LANES],
        out: &mut LaneSenses,
    ) {
        let mut hits = vec![0.0; laser_angles_rad.len()];
        for l in (0..LANES).filter(|&l| odd[l]) {
            let p = at.get(l);
            let rays: Vec<LaserRay> =
                laser_angles_rad.iter().map(|a| LaserRay::at(p.heading_rad + a)).collect();
            out.sensed[l] = self.sense(&p, &rays, body.range_mm, body.radius_mm, &mut hits);
            for (best, hit) in out.nearest.iter_mut().zip(&hits) {
                best[l] = *hit;
            }
        }
    }
}

/// What the robot of each lane sensed: laser k's nearest hit in `nearest[k]` (infinite: none),
/// and what its body senses; and what sensing needs of the body and its lasers.
#[derive(Debug, Clone)]
pub struct LaneSenses {
    body: Body,
    rays: Vec<LaneRay>,
    /// Each laser's nearest hit, a lane each.
    pub nearest: Vec<Lanes>,
    /// Each lane's touch test and bumpers.
    pub sensed: [Sensed; LANES],
}

/// A body of `radius_mm` with lasers of `range_mm` among the walls, and its tests as squared
/// distances: a wall nearer than the radius presses a bumper (`distance < radius`), one at most
/// that near touches (`distance <= radius`). A square root rounds correctly, so is monotone: the
/// squared distances whose root passes a test are those up to the largest one that passes.
#[derive(Debug, Clone, Copy)]
struct Body {
    range_mm: f32,
    radius_mm: f32,
    touch_sq: f32,
    press_sq: f32,
    /// A wall whose box is farther than these (squared) is out of the lasers' or the body's reach.
    seen_sq: f32,
    touched_sq: f32,
}

impl LaneSenses {
    /// Room for `lasers` lasers of `range_mm` on a body of `radius_mm` among `walls`; none when
    /// the lanes do not give [`Walls::sense`]'s results there (walls of no length, a body of no
    /// size).
    pub fn new(walls: &Walls, lasers: usize, range_mm: f32, radius_mm: f32) -> Option<LaneSenses> {
        if !walls.walls.iter().all(|w| w.e > EPS && w.e.is_finite()) || !radius_mm.is_finite() {
            return None;
        }
        let body = Body {
            range_mm,
            radius_mm,
            touch_sq: largest_square(|d| d <= radius_mm, radius_mm)?,
            press_sq: largest_square(|d| d < radius_mm, radius_mm)?,
            seen_sq: walls.reach_sq(range_mm),
            touched_sq: walls.reach_sq(radius_mm),
        };
        Some(LaneSenses {
            body,
            rays: vec![LaneRay::default(); lasers],
            nearest: vec![[f32::INFINITY; LANES]; lasers],
            sensed: [Sensed::default(); LANES],
        })
    }
}

/// The largest float `x` of 0 or more whose square root `passes` (a test that, passed by a
/// distance, is passed by every shorter one), searched from `radius`'s square; none if not even
/// 0's passes.
fn largest_square(passes: impl Fn(f32) -> bool, radius: f32) -> Option<f32> {
    let mut x = (radius * radius).max(0.0);
    while !passes(x.sqrt()) {
        if x == 0.0 {
            return None;
        }
        x = x.next_down().max(0.0);
    }
    while x.next_up().is_finite() && passes(x.next_up().sqrt()) {
        x = x.next_up();
    }
    Some(x)
}

impl super::Wall {
    /// [`Wall::cast`](super::Wall) in every lane, its hit folded into `best` (the single query's
    /// `min`, as a select: equal values either way); a lane that would take parry's branch for a
    /// parallel ray is marked `odd` instead.
    #[inline(always)]
    fn cast_lanes(
        &self,
        ray: &LaneRay,
        r: &[Lanes; 2],
        f: &Lanes,
        max: f32,
        best: &mut Lanes,
        odd: &mut [bool; LANES],
    ) {
        let e = self.e;
        for l in 0..LANES {
            let v = [ray.v[0][l], ray.v[1][l]];
            let c = v[0] * r[0][l] + v[1] * r[1][l];
            let b = v[0] * self.d[0] + v[1] * self.d[1];
            let (ae, bb) = (ray.vv[l] * e, b * b);
            let denom = ae - bb;
            // approx's ulps_eq (both are 0 or more, so of one sign).
            let close = (ae - bb).abs() <= EPS || ae.to_bits().abs_diff(bb.to_bits()) <= 4;
            let parallel = denom <= EPS || close;
            let s = (b * f[l] - c * e) / denom;
            let x = b * s + f[l];
            let facing = self.n[0] * v[0] + self.n[1] * v[1];
            let hit = !parallel
                & (s >= 0.0)
                & (s <= max)
                & (x >= self.t_low)
                & (x <= self.t_high)
                & ((facing < 0.0) | (facing > 0.0))
                & (s < best[l]);
            best[l] = if hit { s } else { best[l] };
            odd[l] |= parallel;
        }
    }

    /// The nearest point to each lane's centre ([`Wall::nearest`](super::Wall), `f` its
    /// `d . (c - a)`) added to the lane's contacts.
    #[inline(always)]
    fn touch_lanes(&self, at: &LanePoses, f: &Lanes, body: &Body, contacts: &mut [Contacts; LANES]) {
        let mut pressed = [false; LANES];
        let mut gap = [[0.0; LANES]; 2];
        for l in 0..LANES {
            let u = f[l] / self.e;
            let inner = [self.a[0] + self.d[0] * u, self.a[1] + self.d[1] * u];
            let q = if f[l] <= 0.0 {
                self.a
            } else if f[l] >= self.e {
                self.b
            } else {
                inner
            };
            let (ex, ey) = (q[0] - at.x_mm[l], q[1] - at.y_mm[l]);
            let square = ex * ex + ey * ey;
            contacts[l].touches |= square <= body.touch_sq;
            pressed[l] = square <= body.press_sq;
            (gap[0][l], gap[1][l]) = (ex, ey);
        }
        if pressed.contains(&true) {
            for l in (0..LANES).filter(|&l| pressed[l]) {
                contacts[l].press(gap[0][l], gap[1][l], at.heading_rad[l]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_squared_distance_passes_exactly_when_its_root_does() {
        for radius in [15.0f32, 10.0, 0.3, 1e-3, 7.25, 123.456] {
            let touch = largest_square(|d| d <= radius, radius).unwrap();
            let press = largest_square(|d| d < radius, radius).unwrap();
            let mut x = f32::from_bits((radius * radius).to_bits() - 2000);
            for _ in 0..4000 {
                assert_eq!(x <= touch, x.sqrt() <= radius, "{x} for {radius}");
                assert_eq!(x <= press, x.sqrt() < radius, "{x} for {radius}");
                x = x.next_up();
            }
            assert!(press < touch, "{radius}");
        }
        assert_eq!(largest_square(|d| d < 0.0, 0.0), None, "no distance is below 0");
        assert_eq!(largest_square(|d| d <= 0.0, 0.0), Some(0.0));
    }
}
