//! The arena, drawn static to scale: walls, obstacles, the lamp and the charging area.

use rerun::{LineStrips2D, Points2D, RecordingStream};

use super::style::{Flip, LAMP_COLOR, class};
use crate::spec::{EnvironmentSpec, ObstacleSpec};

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
        rec.log_static(
            e("charging_area"),
            &Points2D::new([f.point(c.center_mm[0], c.center_mm[1])])
                .with_radii([c.radius_mm])
                .with_class_ids([class::CHARGER])
                .with_show_labels(false)
                .with_draw_order(-10.0),
        )?;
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
