//! The maze's walls and the robot's queries of them: parry2d 0.25's `Segment::cast_local_ray`
//! (a laser) and `Segment::project_local_point` (the touch test and the bumpers), written out
//! over walls prepared once. Every query does parry's float operations on the same operands in
//! the same order (nalgebra's 2-D dot product is `x1 * x2 + y1 * y2`, no fused multiply-add), so
//! every result is parry's bit for bit; the tests check it against parry on many poses.

use std::cmp::Ordering;
use std::f32::consts::FRAC_PI_2;

use crate::sim::Pose;

mod lanes;

pub use lanes::{LANES, LanePoses, LaneSenses, Lanes};

/// parry's `DEFAULT_EPSILON` in f32.
const EPS: f32 = f32::EPSILON;
/// 2^-100: see [`Wall::cast`].
const SURELY_NEGATIVE: f32 = f32::from_bits(27 << 23);
/// 1 + 2^-16: see [`Wall::cast`].
const SURELY_ABOVE: f32 = 1.0 + 1.0 / 65536.0;

/// A wall with what parry recomputes at every query computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wall {
    a: [f32; 2],
    b: [f32; 2],
    /// `scaled_direction()`: b - a.
    d: [f32; 2],
    /// Its squared norm.
    e: f32,
    /// `normal()`: (d.y, -d.x) normalised, zero for a wall of no length.
    n: [f32; 2],
    /// Its bounding box: the least and the greatest x and y of its ends.
    low: [f32; 2],
    high: [f32; 2],
    /// The x for which parry's `t = x / e` passes `0 <= t <= 1`, exactly: [t_low, t_high].
    t_low: f32,
    t_high: f32,
}

impl Wall {
    fn new([a, b]: [[f32; 2]; 2]) -> Wall {
        let d = [b[0] - a[0], b[1] - a[1]];
        let e = dot(d, d);
        let scaled = [d[1], -d[0]];
        // nalgebra's `Unit::try_new(v, eps)`: v / |v| when |v|^2 > eps^2.
        let sq = dot(scaled, scaled);
        let n = if sq > EPS * EPS {
            let norm = sq.sqrt();
            [scaled[0] / norm, scaled[1] / norm]
        } else {
            [0.0, 0.0]
        };
        let low = [a[0].min(b[0]), a[1].min(b[1])];
        let high = [a[0].max(b[0]), a[1].max(b[1])];
        let (t_low, t_high) = t_bounds(e);
        Wall { a, b, d, e, n, low, high, t_low, t_high }
    }

    /// The squared distance from `o` to the wall's bounding box: no farther than the wall itself.
    #[inline(always)]
    fn box_distance_sq(&self, o: [f32; 2]) -> f32 {
        let gap = |k: usize| (self.low[k] - o[k]).max(o[k] - self.high[k]).max(0.0);
        let (x, y) = (gap(0), gap(1));
        x * x + y * y
    }

    /// The time of impact of the ray from `o` along `v` (`vv` = v . v) within `max`, given
    /// `r` = o - a and `f` = d . r (`closest_points_line_line_parameters_eps`, then parry's ray
    /// test of the segment).
    #[inline(always)]
    fn cast(&self, o: [f32; 2], v: [f32; 2], vv: f32, r: [f32; 2], f: f32, max: f32) -> Option<f32> {
        let e = self.e;
        if vv <= EPS || e <= EPS {
            return self.cast_degenerate(o, v, vv, r, f, max);
        }
        let c = dot(v, r);
        let b = dot(v, self.d);
        let (ae, bb) = (vv * e, b * b);
        let denom = ae - bb;
        if denom <= EPS || ulps_eq(ae, bb) {
            return self.cast_parallel(o, v, vv, max);
        }
        let num = b * f - c * e;
        // parry's s = num / denom (denom > 0) is certainly below 0 (not -0) when num is below
        // -denom * 2^-100 (a power of two's scaling, exact and above the subnormals), and certainly
        // above `max` when num exceeds max * denom * (1 + 2^-16) (two roundings cannot close that
        // gap): no division needed to say no hit.
        if num < -(denom * SURELY_NEGATIVE) || (max >= 1.0 && num > max * denom * SURELY_ABOVE) {
            return None;
        }
        let s = num / denom;
        // parry's t = x / e lies in [0, 1] exactly when x lies in [t_low, t_high].
        let x = b * s + f;
        if (0.0..=max).contains(&s) && (self.t_low..=self.t_high).contains(&x) {
            self.facing(v).then_some(s)
        } else {
            None
        }
    }

    /// parry's hit faces the ray (the normal's dot with it below 0) or away (above); a zero dot
    /// (a wall of no length) is no hit.
    #[inline(always)]
    fn facing(&self, v: [f32; 2]) -> bool {
        matches!(dot(self.n, v).partial_cmp(&0.0), Some(Ordering::Less | Ordering::Greater))
    }

    /// [`Wall::cast`] for a ray or a wall of (almost) no length: parry's other branches, as written.
    #[cold]
    #[inline(never)]
    fn cast_degenerate(
        &self,
        o: [f32; 2],
        v: [f32; 2],
        vv: f32,
        r: [f32; 2],
        f: f32,
        max: f32,
    ) -> Option<f32> {
        let e = self.e;
        let (s, t) = if vv <= EPS && e <= EPS {
            (0.0, 0.0)
        } else if vv <= EPS {
            (0.0, f / e)
        } else if e <= EPS {
            (-dot(v, r) / vv, 0.0)
        } else {
            return self.cast(o, v, vv, r, f, max);
        };
        ((0.0..=max).contains(&s) && (0.0..=1.0).contains(&t) && self.facing(v)).then_some(s)
    }

    /// parry's branch for a ray parallel to the wall: a hit only when they are collinear.
    #[cold]
    #[inline(never)]
    fn cast_parallel(&self, o: [f32; 2], v: [f32; 2], vv: f32, max: f32) -> Option<f32> {
        let dpos = [self.a[0] - o[0], self.a[1] - o[1]];
        if dot(dpos, self.n).abs() >= EPS {
            return None;
        }
        let dist1 = dot(dpos, v);
        let dist2 = dist1 + dot(self.d, v);
        match (dist1 >= 0.0, dist2 >= 0.0) {
            (true, true) => {
                let toi = dist1.min(dist2) / vv;
                if toi > max {
                    None
                } else if dist1 <= dist2 {
                    Some(toi)
                } else {
                    Some(dist2 / vv)
                }
            }
            (true, false) | (false, true) => Some(0.0),
            (false, false) => None,
        }
    }

    /// The point of the wall nearest to `c`, given `f` = d . (c - a) (parry's `ab . ap`).
    #[inline(always)]
    fn nearest(&self, f: f32) -> [f32; 2] {
        if f <= 0.0 {
            self.a
        } else if f >= self.e {
            self.b
        } else {
            let u = f / self.e;
            [self.a[0] + self.d[0] * u, self.a[1] + self.d[1] * u]
        }
    }
}

/// The floats x with `0 <= x / e <= 1` (e > 0) are those of one interval, division by e being
/// monotone: its ends. Below 0 it reaches the x whose quotient rounds to -0, which passes.
/// (For e of no length, which the casts do not test with it, an empty interval.)
fn t_bounds(e: f32) -> (f32, f32) {
    if !(e > EPS && e.is_finite()) {
        return (f32::NAN, f32::NAN);
    }
    let mut high = e;
    while high.next_up() / e <= 1.0 {
        high = high.next_up();
    }
    while high / e > 1.0 {
        high = high.next_down();
    }
    // Bisect on the bits of -x: -bits(passes) passes, -1 does not (-1 / e < 0).
    let (mut passes, mut fails) = (0u32, 1.0f32.to_bits());
    while fails - passes > 1 {
        let mid = passes + (fails - passes) / 2;
        if -f32::from_bits(mid) / e >= 0.0 { passes = mid } else { fails = mid }
    }
    (-f32::from_bits(passes), high)
}

/// nalgebra's `dot` of two 2-vectors.
#[inline(always)]
fn dot(x: [f32; 2], y: [f32; 2]) -> f32 {
    x[0] * y[0] + x[1] * y[1]
}

/// approx's `ulps_eq!(x, y)` for f32 as parry calls it: within `f32::EPSILON`, or of one sign and
/// at most 4 units in the last place apart.
fn ulps_eq(x: f32, y: f32) -> bool {
    if (x - y).abs() <= EPS {
        return true;
    }
    if x.signum() != y.signum() {
        return false;
    }
    x.to_bits().abs_diff(y.to_bits()) <= 4
}

/// What the robot's body senses of the walls at a pose.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sensed {
    /// The body touches a wall: a centre at most a radius from it.
    pub touches: bool,
    /// The left and right bumpers: 1 pressed, -1 not.
    pub bumpers: [f32; 2],
}

/// Touch and bumpers summed over the walls, one wall's nearest point at a time.
#[derive(Debug, Clone, Copy, Default)]
struct Contacts {
    touches: bool,
    left: bool,
    right: bool,
}

impl Contacts {
    /// The wall point `q` nearest to the centre of the body at `p` of radius `radius_mm`:
    /// parry's distance (`(q - c).norm()`) against the radius, and for a bumper the side of the
    /// heading it lies on.
    #[inline(always)]
    fn add(&mut self, p: &Pose, q: [f32; 2], radius_mm: f32) {
        let (ex, ey) = (q[0] - p.x_mm, q[1] - p.y_mm);
        let distance = (ex * ex + ey * ey).sqrt();
        self.touches |= distance <= radius_mm;
        if distance < radius_mm {
            self.press(ex, ey, p.heading_rad);
        }
    }

    /// A wall point nearer than the radius, `(ex, ey)` from the centre of a body heading
    /// `heading_rad`: the bumper on its side of the heading is pressed.
    #[inline(always)]
    fn press(&mut self, ex: f32, ey: f32, heading_rad: f32) {
        let a = super::angle::normalise(ey.atan2(ex) - heading_rad);
        self.left |= -FRAC_PI_2 < a && a <= 0.0;
        self.right |= (0.0..FRAC_PI_2).contains(&a);
    }

    fn sensed(&self) -> Sensed {
        let pressed = |b: bool| if b { 1.0 } else { -1.0 };
        Sensed { touches: self.touches, bumpers: [pressed(self.left), pressed(self.right)] }
    }
}

/// The walls of a maze, the arena's sides among them, in the maze file's order.
///
/// A wall whose bounding box is farther from the robot than a laser's range, or than the body's
/// radius, by more than `margin_mm`, is skipped for that query: parry's cast finds no hit within
/// the range there, and its nearest point is beyond the radius, so the results are the same. The
/// margin is far above the rounding of these sums (a millimetre and a ten-thousandth of the
/// maze's extent, against errors of a millionth of it).
#[derive(Debug, Clone, PartialEq)]
pub struct Walls {
    walls: Vec<Wall>,
    margin_mm: f32,
}

impl Walls {
    /// The walls of `segments` (each two end points, in mm).
    pub fn new(segments: &[[[f32; 2]; 2]]) -> Walls {
        let extent = segments.iter().flatten().flatten().fold(0.0f32, |m, v| m.max(v.abs()));
        Walls { walls: segments.iter().copied().map(Wall::new).collect(), margin_mm: 1.0 + 1e-4 * extent }
    }

    /// The square of `reach_mm` and the margin: a wall whose box is farther is out of reach.
    fn reach_sq(&self, reach_mm: f32) -> f32 {
        let reach = reach_mm.abs() + self.margin_mm;
        reach * reach
    }

    /// The distance to the nearest wall along the ray from `p` at `angle_rad` within `range_mm`,
    /// infinite when there is none: parry's casts folded with `min` in the walls' order.
    pub fn nearest_hit(&self, p: &Pose, angle_rad: f32, range_mm: f32) -> f32 {
        let o = [p.x_mm, p.y_mm];
        let ray = LaserRay::at(angle_rad);
        let reach = self.reach_sq(range_mm);
        let mut nearest = f32::INFINITY;
        for w in self.walls.iter().filter(|w| w.box_distance_sq(o) <= reach) {
            let r = [o[0] - w.a[0], o[1] - w.a[1]];
            if let Some(s) = w.cast(o, ray.v, ray.vv, r, dot(w.d, r), range_mm) {
                nearest = nearest.min(s);
            }
        }
        nearest
    }

    /// The touch test and the bumpers of a body of `radius_mm` at `p`.
    pub fn contacts(&self, p: &Pose, radius_mm: f32) -> Sensed {
        let o = [p.x_mm, p.y_mm];
        let reach = self.reach_sq(radius_mm);
        let mut contacts = Contacts::default();
        for w in self.walls.iter().filter(|w| w.box_distance_sq(o) <= reach) {
            let r = [o[0] - w.a[0], o[1] - w.a[1]];
            contacts.add(p, w.nearest(dot(w.d, r)), radius_mm);
        }
        contacts.sensed()
    }

    /// [`Walls::contacts`] and the [`Walls::nearest_hit`] of each of `rays` (into `nearest`, as
    /// long) from `p`, in one pass: each wall's `r` and `f` serve every ray and the nearest point,
    /// and each ray's minimum is still taken in the walls' order.
    #[inline(always)]
    pub fn sense(
        &self,
        p: &Pose,
        rays: &[LaserRay],
        range_mm: f32,
        radius_mm: f32,
        nearest: &mut [f32],
    ) -> Sensed {
        let o = [p.x_mm, p.y_mm];
        let (seen, touched) = (self.reach_sq(range_mm), self.reach_sq(radius_mm));
        let mut contacts = Contacts::default();
        nearest.fill(f32::INFINITY);
        for w in &self.walls {
            let apart = w.box_distance_sq(o);
            if apart > seen && apart > touched {
                continue;
            }
            let r = [o[0] - w.a[0], o[1] - w.a[1]];
            let f = dot(w.d, r);
            if apart <= seen {
                for (ray, best) in rays.iter().zip(nearest.iter_mut()) {
                    if let Some(s) = w.cast(o, ray.v, ray.vv, r, f, range_mm) {
                        *best = best.min(s);
                    }
                }
            }
            if apart <= touched {
                contacts.add(p, w.nearest(f), radius_mm);
            }
        }
        contacts.sensed()
    }
}

/// A laser's direction at a pose, and that direction's squared norm (parry's `a`).
#[derive(Debug, Clone, Copy, Default)]
pub struct LaserRay {
    v: [f32; 2],
    vv: f32,
}

impl LaserRay {
    /// The ray at `angle_rad` (the heading plus the laser's angle).
    #[inline(always)]
    pub fn at(angle_rad: f32) -> LaserRay {
        let v = [angle_rad.cos(), angle_rad.sin()];
        // nalgebra's `norm_squared`: 0 plus the dot product.
        LaserRay { v, vv: 0.0 + dot(v, v) }
    }
}

#[cfg(test)]
mod tests {
    //! Against parry itself: the casts, the nearest points and the bumpers of the code this
    //! replaced, at many poses in every built-in maze, bit for bit.
    use super::*;
    use crate::spec::{BUILTIN_MAZES, MazeFile};
    use nalgebra::{Point2, Vector2};
    use parry2d::query::{PointQuery, Ray, RayCast};
    use parry2d::shape::Segment;

    fn parry_walls(segments: &[[[f32; 2]; 2]]) -> Vec<Segment> {
        segments.iter().map(|&[a, b]| Segment::new(Point2::from(a), Point2::from(b))).collect()
    }

    fn parry_hit(walls: &[Segment], p: &Pose, angle: f32, range: f32) -> f32 {
        let ray = Ray::new(p.position(), Vector2::new(angle.cos(), angle.sin()));
        walls.iter().filter_map(|w| w.cast_local_ray(&ray, range, true)).fold(f32::INFINITY, f32::min)
    }

    fn parry_contacts(walls: &[Segment], p: &Pose, radius: f32) -> Sensed {
        let c = p.position();
        let touches = walls.iter().any(|w| w.distance_to_local_point(&c, true) <= radius);
        let (mut left, mut right) = (false, false);
        for w in walls {
            let q = w.project_local_point(&c, true).point;
            if (q - c).norm() < radius {
                let a = (q.y - c.y).atan2(q.x - c.x) - p.heading_rad;
                let a =
                    (a + std::f32::consts::PI).rem_euclid(2.0 * std::f32::consts::PI) - std::f32::consts::PI;
                left |= -FRAC_PI_2 < a && a <= 0.0;
                right |= (0.0..FRAC_PI_2).contains(&a);
            }
        }
        let pressed = |b: bool| if b { 1.0 } else { -1.0 };
        Sensed { touches, bumpers: [pressed(left), pressed(right)] }
    }

    /// A small generator of poses (the tests need spread, not a stream of the program's).
    fn poses(n: usize, size: [f32; 2]) -> impl Iterator<Item = Pose> {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..n).map(move |_| Pose {
            x_mm: next() * size[0],
            y_mm: next() * size[1],
            heading_rad: (next() - 0.5) * 7.0,
        })
    }

    #[test]
    fn every_query_is_parrys_bit_for_bit() {
        for (name, text) in BUILTIN_MAZES {
            let file = MazeFile::parse(text, "builtin").unwrap();
            let segments = file.all_walls_mm();
            let (ours, theirs) = (Walls::new(&segments), parry_walls(&segments));
            let size = [file.arena.width_mm, file.arena.height_mm];
            let angles = [-45.0f32, 0.0, 45.0].map(f32::to_radians);
            let mut touching = 0;
            for p in poses(20_000, size) {
                let expected = parry_contacts(&theirs, &p, 15.0);
                assert_eq!(ours.contacts(&p, 15.0), expected, "{name} at {p:?}");
                touching += usize::from(expected.touches);
                let rays = angles.map(|a| LaserRay::at(p.heading_rad + a));
                let mut hits = [0.0; 3];
                let sensed = ours.sense(&p, &rays, 200.0, 15.0, &mut hits);
                assert_eq!(sensed, expected, "{name} at {p:?}");
                for (a, hit) in angles.iter().zip(hits) {
                    let want = parry_hit(&theirs, &p, p.heading_rad + a, 200.0);
                    assert_eq!(hit.to_bits(), want.to_bits(), "{name} at {p:?}, laser {a}");
                    let alone = ours.nearest_hit(&p, p.heading_rad + a, 200.0);
                    assert_eq!(alone.to_bits(), want.to_bits(), "{name} at {p:?}, laser {a}");
                }
            }
            assert!(touching > 100, "{name}: the poses touch walls too ({touching})");
        }
    }

    #[test]
    fn the_shortcuts_constants_are_the_powers_of_two_they_say() {
        assert_eq!(f64::from(SURELY_NEGATIVE), 2f64.powi(-100));
        assert_eq!(f64::from(SURELY_ABOVE), 1.0 + 2f64.powi(-16));
    }

    #[test]
    fn the_t_bounds_are_the_division_exactly() {
        for (_, text) in BUILTIN_MAZES {
            let file = MazeFile::parse(text, "builtin").unwrap();
            for segment in file.all_walls_mm() {
                let w = Wall::new(segment);
                for x in [w.t_low, w.t_high, 0.0, -0.0, w.e, 1e-40, -1e-40, -1e-38, -1e-30, w.e * 1.000_001] {
                    for y in [x, x.next_up(), x.next_down()] {
                        let t = y / w.e;
                        assert_eq!(
                            (0.0..=1.0).contains(&t),
                            (w.t_low..=w.t_high).contains(&y),
                            "{y} / {}",
                            w.e
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn rays_along_a_wall_take_parrys_collinear_branch() {
        // Rays along the arena's bottom side and from its corner: parry's parallel branch.
        let segments = [[[0.0, 0.0], [1000.0, 0.0]], [[500.0, 0.0], [500.0, 300.0]]];
        let (ours, theirs) = (Walls::new(&segments), parry_walls(&segments));
        for (x, y, h) in [
            (100.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            (1100.0, 0.0, std::f32::consts::PI),
            (500.0, -50.0, FRAC_PI_2),
        ] {
            let p = Pose { x_mm: x, y_mm: y, heading_rad: h };
            let want = parry_hit(&theirs, &p, h, 200.0);
            assert_eq!(ours.nearest_hit(&p, h, 200.0).to_bits(), want.to_bits(), "{p:?}");
        }
    }
}
