//! The arena, drawn static to scale: walls, obstacles, the lamp and the charging area.

use rerun::{LineStrips2D, Points2D, RecordingStream};

use super::style::{Flip, LAMP_COLOR, class};
use crate::spec::{ChargingAreaSpec, EnvironmentSpec, ObstacleSpec};

/// The entity path of `what` under a world's `prefix` (`""`: the recording's only world).
pub fn under(prefix: &str, what: &str) -> String {
    if prefix.is_empty() { what.to_string() } else { format!("{prefix}/{what}") }
}

/// The world of `env` under `prefix`/world.
pub fn log_world(
    rec: &RecordingStream,
    prefix: &str,
    env: &EnvironmentSpec,
) -> rerun::RecordingStreamResult<()> {
    let e = |what: &str| under(prefix, &format!("world/{what}"));
    let f = Flip { height_mm: env.arena.height_mm };
    let (w, h) = (env.arena.width_mm, env.arena.height_mm);
    let border = vec![f.point(0.0, 0.0), f.point(w, 0.0), f.point(w, h), f.point(0.0, h), f.point(0.0, 0.0)];
    rec.log_static(
        e("walls"),
        &LineStrips2D::new([border]).with_radii([3.0]).with_class_ids([class::WALL]).with_show_labels(false),
    )?;
    Obstacles::of(env, f).log(rec, &e)?;
    if let Some(c) = &env.charging_area {
        log_charging_area(rec, &e("charging_area"), c, f, [w, h])?;
    }
    if let Some(l) = &env.lamp {
        let [x, y] = f.point(l.position_mm[0], l.position_mm[1]);
        rec.log_static(
            e("lamp"),
            &Points2D::new([[x, y]])
                .with_radii([LAMP_RADIUS_MM])
                .with_class_ids([class::LAMP])
                .with_show_labels(false),
        )?;
        // Its name beneath it, not over it.
        rec.log_static(
            e("lamp/label"),
            &Points2D::new([[x, y + 2.0 * LAMP_RADIUS_MM]])
                .with_radii([0.1])
                .with_colors([LAMP_COLOR])
                .with_labels(["lamp"]),
        )?;
    }
    Ok(())
}

/// The charging area: a filled circle where it lies in the arena, else what of it does, in
/// strips.
fn log_charging_area(
    rec: &RecordingStream,
    entity: &str,
    c: &ChargingAreaSpec,
    f: Flip,
    size_mm: [f32; 2],
) -> rerun::RecordingStreamResult<()> {
    let [x, y] = c.center_mm;
    let r = c.radius_mm;
    if x - r >= 0.0 && y - r >= 0.0 && x + r <= size_mm[0] && y + r <= size_mm[1] {
        return rec.log_static(
            entity,
            &Points2D::new([f.point(x, y)])
                .with_radii([r])
                .with_class_ids([class::CHARGER])
                .with_show_labels(false)
                .with_draw_order(-10.0),
        );
    }
    let strips = disc_in_arena(c.center_mm, r, size_mm);
    rec.log_static(
        entity,
        &LineStrips2D::new(strips.iter().map(|s| s.map(|p| f.point(p[0], p[1]))))
            // Overlapping strips (the class's colour is opaque), that no seam shows.
            .with_radii([STRIP_RADIUS_MM])
            .with_class_ids([class::CHARGER])
            .with_show_labels(false)
            .with_draw_order(-10.0),
    )
}

/// The height of each strip the charging area is drawn with: lines a few pixels wide at any
/// zoom (thinner ones fade to gaps in the web viewer).
const STRIP_MM: f32 = 2.5;
/// A strip's half width: over half its height, so that neighbours overlap.
const STRIP_RADIUS_MM: f32 = 0.8 * STRIP_MM;

/// A disc, as much of it as lies in the arena (`size_mm`: width, height), as horizontal strips
/// (model coordinates, each strip's centre line): a 2D view fills circles but not a circle cut by
/// a wall, and env1's charging area reaches past one (centre 80 mm from it, radius 90 mm). Each
/// line's round caps (of [`STRIP_RADIUS_MM`]) end where its chord does.
fn disc_in_arena(center_mm: [f32; 2], radius_mm: f32, size_mm: [f32; 2]) -> Vec<[[f32; 2]; 2]> {
    let [cx, cy] = center_mm;
    let rows = (2.0 * radius_mm / STRIP_MM).ceil() as usize;
    (0..rows)
        .filter_map(|i| {
            let y = cy - radius_mm + (i as f32 + 0.5) * STRIP_MM;
            let half = (radius_mm * radius_mm - (y - cy) * (y - cy)).max(0.0).sqrt();
            let (x0, x1) = ((cx - half).max(0.0), (cx + half).min(size_mm[0]));
            let (x0, x1) = (x0 + STRIP_RADIUS_MM, x1 - STRIP_RADIUS_MM);
            ((0.0..=size_mm[1]).contains(&y) && x1 >= x0).then_some([[x0, y], [x1, y]])
        })
        .collect()
}

/// The lamp's drawn radius.
const LAMP_RADIUS_MM: f32 = 14.0;

/// An environment's obstacles in viewer coordinates, by how each is drawn.
#[derive(Default)]
struct Obstacles {
    centers: Vec<[f32; 2]>,
    radii: Vec<f32>,
    polygons: Vec<Vec<[f32; 2]>>,
    /// A moving circle's track, faint: the circle itself is drawn where it is, by each replay.
    tracks: Vec<Vec<[f32; 2]>>,
}

impl Obstacles {
    fn of(env: &EnvironmentSpec, f: Flip) -> Self {
        let mut o = Obstacles::default();
        for spec in &env.obstacles {
            match spec {
                ObstacleSpec::Circle { center_mm, motion: Some(m), .. } => {
                    o.tracks.push(m.track(*center_mm, 48).into_iter().map(|p| f.point(p[0], p[1])).collect());
                }
                ObstacleSpec::Circle { center_mm, radius_mm, .. } => {
                    o.centers.push(f.point(center_mm[0], center_mm[1]));
                    o.radii.push(*radius_mm);
                }
                ObstacleSpec::Polygon { points_mm, .. } => {
                    let mut strip: Vec<[f32; 2]> = points_mm.iter().map(|p| f.point(p[0], p[1])).collect();
                    strip.push(strip[0]);
                    o.polygons.push(strip);
                }
            }
        }
        o
    }

    fn log(self, rec: &RecordingStream, e: &dyn Fn(&str) -> String) -> rerun::RecordingStreamResult<()> {
        if !self.centers.is_empty() {
            rec.log_static(
                e("obstacles/circles"),
                &Points2D::new(self.centers)
                    .with_radii(self.radii)
                    .with_class_ids([class::OBSTACLE])
                    .with_show_labels(false),
            )?;
        }
        if !self.polygons.is_empty() {
            rec.log_static(
                e("obstacles/polygons"),
                &LineStrips2D::new(self.polygons)
                    .with_radii([2.0])
                    .with_class_ids([class::OBSTACLE])
                    .with_show_labels(false),
            )?;
        }
        if !self.tracks.is_empty() {
            rec.log_static(
                e("obstacles/tracks"),
                &LineStrips2D::new(self.tracks)
                    .with_radii([1.0])
                    .with_colors([rerun::Color::from_unmultiplied_rgba(120, 120, 140, 90)])
                    .with_draw_order(-8.0),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_disc_past_a_wall_is_cut_at_it() {
        use super::{STRIP_MM, STRIP_RADIUS_MM as CAP};
        // env1's charging area: centre 80 mm from the left wall, radius 90 mm.
        let strips = super::disc_in_arena([80.0, 420.0], 90.0, [500.0, 500.0]);
        // Every strip, with its caps, in the arena; some reach the wall.
        assert!(strips.iter().all(|[a, b]| a[0] - CAP >= 0.0 && b[0] + CAP <= 500.0 && a[1] <= 500.0));
        assert!(strips.iter().any(|[a, _]| a[0] - CAP == 0.0), "the strips reach the wall");
        // The widest strip spans the disc's full width but the part past the wall.
        let widest = strips.iter().map(|[a, b]| b[0] - a[0] + 2.0 * CAP).fold(0.0, f32::max);
        assert!((widest - 170.0).abs() < 0.5, "{widest}");
        // Strips stop at the top wall too: this disc reaches 10 mm past it.
        let rows = (180.0 / STRIP_MM) as usize;
        assert!(strips.len() < rows - (5.0 / STRIP_MM) as usize, "{} of {rows}", strips.len());
    }
}
