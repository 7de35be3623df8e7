//! The compiled world: shapes ready for distance queries, and a grid broad phase over the arena.

use nalgebra::{Isometry2, Point2, Vector2};
use parry2d::query::PointQuery;
use parry2d::shape::ConvexPolygon;

use crate::spec::{EnvironmentSpec, ObstacleMotion, ObstacleSpec, TableKind};

/// An object's geometry. Circles and wall segments get closed forms; any other convex shape goes
/// through parry2d.
#[derive(Clone)]
pub enum Geometry {
    /// A still cylinder.
    Circle {
        /// Its centre.
        center: Point2<f32>,
        /// Its radius, in mm.
        radius: f32,
    },
    /// A wall: the segment from `a` to `b`.
    Segment {
        /// One end.
        a: Point2<f32>,
        /// The other end.
        b: Point2<f32>,
    },
    /// A convex polygon.
    Convex(ConvexPolygon),
}

impl Geometry {
    /// The point of the object nearest to `p` (or `p` itself when inside).
    #[inline(always)]
    pub fn nearest_point(&self, p: &Point2<f32>) -> (Point2<f32>, bool) {
        match self {
            Geometry::Circle { center, radius } => {
                let d = p - center;
                let n = d.norm();
                if n <= *radius { (*p, true) } else { (center + d * (*radius / n), false) }
            }
            Geometry::Segment { a, b } => {
                let ab = b - a;
                let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                (a + ab * t, false)
            }
            Geometry::Convex(poly) => {
                let proj = poly.project_point(&Isometry2::identity(), p, true);
                (proj.point, proj.is_inside)
            }
        }
    }

    /// Axis-aligned bounds `(min, max)`.
    pub fn bounds(&self) -> (Point2<f32>, Point2<f32>) {
        match self {
            Geometry::Circle { center, radius } => {
                (center - Vector2::repeat(*radius), center + Vector2::repeat(*radius))
            }
            Geometry::Segment { a, b } => (a.inf(b), a.sup(b)),
            Geometry::Convex(poly) => {
                let pts = poly.points();
                let mut lo = pts[0];
                let mut hi = pts[0];
                for q in pts {
                    lo = lo.inf(q);
                    hi = hi.sup(q);
                }
                (lo, hi)
            }
        }
    }
}

/// A still object of the compiled world: an arena wall or an obstacle.
#[derive(Clone)]
pub struct Object {
    /// Its shape.
    pub geometry: Geometry,
    /// The table it is sensed through.
    pub table: TableKind,
}

/// What one object looks like from a robot centre: the gap to the body surface and the direction.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// From the body's surface to the object; negative when they overlap.
    pub gap_mm: f32,
    /// From the robot centre to the object's nearest point, world frame.
    pub dx_mm: f32,
    /// The y of the same vector (see `dx_mm`).
    pub dy_mm: f32,
    /// The table the object is sensed through (copied here: sensing reads no object).
    pub table: TableKind,
    /// The object's index in [`World::objects`] (moving circles after them, in [`World::movers`]'
    /// order).
    pub object: u32,
}

impl Contact {
    /// World-frame direction from the robot centre to the nearest point, radians ccw. Computed
    /// only for the objects a sensor can see, not for every one a step looks at.
    #[inline]
    pub fn bearing_rad(&self) -> f32 {
        self.dy_mm.atan2(self.dx_mm)
    }
}

/// An environment compiled for the step's queries: its still objects (the four arena walls first)
/// in a grid broad phase, and its moving circles.
pub struct World {
    /// The arena's width.
    pub width_mm: f32,
    /// The arena's height.
    pub height_mm: f32,
    /// The still objects: the four walls, then the obstacles in the environment's order.
    pub objects: Vec<Object>,
    /// Moving circles: not in the grid; each life keeps how far each has travelled.
    pub movers: Vec<Mover>,
    grid: Grid,
}

/// A moving circle, at `motion.position(start_mm, travelled)`.
#[derive(Debug, Clone)]
pub struct Mover {
    pub start_mm: [f32; 2],
    pub radius_mm: f32,
    pub table: TableKind,
    pub motion: ObstacleMotion,
}

impl Mover {
    pub fn center(&self, travelled_mm: f32) -> Point2<f32> {
        Point2::from(self.motion.position(self.start_mm, travelled_mm))
    }
}

/// A uniform grid: each cell lists the objects that a robot centred anywhere in it could sense or
/// touch, so a step looks only at those.
struct Grid {
    /// 1 / cell width, 1 / cell height.
    inv: (f32, f32),
    cols: usize,
    /// The last column and row, for clamping.
    max_col: f32,
    max_row: f32,
    /// Per cell, its range of `items`.
    spans: Vec<[u32; 2]>,
    items: Vec<u32>,
}

impl World {
    /// `reach_mm`: the largest distance from a robot centre at which an object matters (body radius,
    /// plus sensor range, plus one step's motion).
    pub fn new(spec: &EnvironmentSpec, reach_mm: f32, cell_mm: f32) -> World {
        let (w, h) = (spec.arena.width_mm, spec.arena.height_mm);
        let corners = [Point2::new(0.0, 0.0), Point2::new(w, 0.0), Point2::new(w, h), Point2::new(0.0, h)];
        let mut objects: Vec<Object> = (0..4)
            .map(|i| Object {
                geometry: Geometry::Segment { a: corners[i], b: corners[(i + 1) % 4] },
                table: TableKind::Wall,
            })
            .collect();
        let mut movers = Vec::new();
        for o in &spec.obstacles {
            let object = match o {
                ObstacleSpec::Circle { center_mm, radius_mm, table, motion: Some(motion) } => {
                    movers.push(Mover {
                        start_mm: *center_mm,
                        radius_mm: *radius_mm,
                        table: *table,
                        motion: *motion,
                    });
                    continue;
                }
                ObstacleSpec::Circle { center_mm, radius_mm, table, motion: None } => Object {
                    geometry: Geometry::Circle { center: Point2::from(*center_mm), radius: *radius_mm },
                    table: *table,
                },
                ObstacleSpec::Polygon { points_mm, table } => {
                    let pts: Vec<Point2<f32>> = points_mm.iter().map(|p| Point2::from(*p)).collect();
                    match ConvexPolygon::from_convex_hull(&pts) {
                        Some(poly) => Object { geometry: Geometry::Convex(poly), table: *table },
                        None => continue,
                    }
                }
            };
            objects.push(object);
        }
        let grid = Grid::build(&objects, w, h, reach_mm, cell_mm);
        World { width_mm: w, height_mm: h, objects, movers, grid }
    }

    /// Adds the contact with every moving circle (each `travelled[k]` along its track) from centre
    /// `p` for a body of `radius_mm`; true when the body overlaps one of them.
    pub fn mover_contacts(
        &self,
        p: &Point2<f32>,
        radius_mm: f32,
        travelled: &[f32],
        out: &mut Vec<Contact>,
    ) -> bool {
        let mut overlaps = false;
        for (k, (m, s)) in self.movers.iter().zip(travelled).enumerate() {
            // The nearest point of the circle, as `Geometry::Circle` finds it.
            let d = m.center(*s) - p;
            let dist = d.norm();
            let surface = dist - m.radius_mm;
            let gap_mm = if surface <= 0.0 { -radius_mm } else { surface - radius_mm };
            overlaps |= gap_mm < 0.0;
            let (dx_mm, dy_mm) =
                if surface > 0.0 { (d.x * surface / dist, d.y * surface / dist) } else { (0.0, 0.0) };
            let object = (self.objects.len() + k) as u32;
            out.push(Contact { gap_mm, dx_mm, dy_mm, table: m.table, object });
        }
        overlaps
    }

    /// Objects near a point (a superset of those within `reach_mm`).
    #[inline(always)]
    pub fn candidates(&self, p: &Point2<f32>) -> &[u32] {
        self.grid.cell(p)
    }

    /// The contact with every candidate object from centre `p` for a body of `radius_mm`; true
    /// when the body overlaps one of them.
    #[inline(always)]
    pub fn contacts(&self, p: &Point2<f32>, radius_mm: f32, out: &mut Vec<Contact>) -> bool {
        out.clear();
        let mut overlaps = false;
        for &i in self.candidates(p) {
            let object = &self.objects[i as usize];
            let (q, inside) = object.geometry.nearest_point(p);
            let d = q - p;
            let dist = d.norm();
            let gap_mm = if inside { -radius_mm } else { dist - radius_mm };
            overlaps |= gap_mm < 0.0;
            out.push(Contact { gap_mm, dx_mm: d.x, dy_mm: d.y, table: object.table, object: i });
        }
        overlaps
    }

    /// True when a body of `radius_mm` at `p` overlaps nothing and lies inside the arena.
    pub fn is_free(&self, p: &Point2<f32>, radius_mm: f32, clearance_mm: f32) -> bool {
        if p.x < radius_mm
            || p.y < radius_mm
            || p.x > self.width_mm - radius_mm
            || p.y > self.height_mm - radius_mm
        {
            return false;
        }
        self.objects.iter().all(|o| {
            let (q, inside) = o.geometry.nearest_point(p);
            !inside && (q - p).norm() - radius_mm >= clearance_mm
        }) && self.movers.iter().all(|m| (m.center(0.0) - p).norm() - m.radius_mm - radius_mm >= clearance_mm)
    }
}

impl Grid {
    fn build(objects: &[Object], w: f32, h: f32, reach_mm: f32, cell_mm: f32) -> Grid {
        // The build looks at every object from every cell: at most `MAX_WORK` looks, in larger
        // cells where an arena is huge and crowded (each still lists every object it may sense).
        const MAX_WORK: usize = 1 << 26;
        let side = ((MAX_WORK / objects.len().max(1)) as f64).sqrt().clamp(1.0, 4096.0) as usize;
        let cols = ((w / cell_mm).ceil() as usize).clamp(1, side);
        let rows = ((h / cell_mm).ceil() as usize).clamp(1, side);
        let (cw, ch) = (w / cols as f32, h / rows as f32);
        let mut spans = Vec::with_capacity(cols * rows);
        let mut items = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                let lo = Point2::new(c as f32 * cw, r as f32 * ch);
                let hi = Point2::new(lo.x + cw, lo.y + ch);
                let start = items.len() as u32;
                for (i, o) in objects.iter().enumerate() {
                    let (olo, ohi) = o.geometry.bounds();
                    let dx = (olo.x - hi.x).max(lo.x - ohi.x).max(0.0);
                    let dy = (olo.y - hi.y).max(lo.y - ohi.y).max(0.0);
                    if dx * dx + dy * dy <= reach_mm * reach_mm {
                        items.push(i as u32);
                    }
                }
                spans.push([start, items.len() as u32]);
            }
        }
        Grid {
            inv: (1.0 / cw, 1.0 / ch),
            cols,
            max_col: (cols - 1) as f32,
            max_row: (rows - 1) as f32,
            spans,
            items,
        }
    }

    #[inline(always)]
    fn cell(&self, p: &Point2<f32>) -> &[u32] {
        // The clamps come first, in floats (`max` takes NaN to 0), so that the conversion needs no
        // saturation: the same cell as `(v as i32).clamp(0, max)` for every input, in three
        // instructions a coordinate instead of ten.
        let c = (p.x * self.inv.0).max(0.0).min(self.max_col);
        let r = (p.y * self.inv.1).max(0.0).min(self.max_row);
        // SAFETY: `c` and `r` are finite, in [0, 4095] (at most 4096 columns and rows).
        let (c, r) = unsafe { (c.to_int_unchecked::<u32>() as usize, r.to_int_unchecked::<u32>() as usize) };
        let [start, end] = self.spans[r * self.cols + c];
        &self.items[start as usize..end as usize]
    }
}
