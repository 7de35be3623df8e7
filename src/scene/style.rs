//! The recordings' colours, the world view's legend and the model-to-view flip.

use rerun::datatypes::Rgba32;
use rerun::{AnnotationContext, Color, RecordingStream};

/// Class ids of the annotation context: the legend of the world view.
pub mod class {
    pub const WALL: u16 = 1;
    pub const OBSTACLE: u16 = 2;
    pub const LAMP: u16 = 3;
    pub const CHARGER: u16 = 4;
    pub const ROBOT: u16 = 5;
}

pub const WALL_COLOR: Color = Color(Rgba32(0xC8C8C8FF));
pub const OBSTACLE_COLOR: Color = Color(Rgba32(0x78788CFF));
pub const LAMP_COLOR: Color = Color(Rgba32(0xFFDC3CFF));
/// Opaque (the cut charging area is drawn in overlapping strips, which must not show darker):
/// the green at 35 % over the views' black.
pub const CHARGER_COLOR: Color = Color(Rgba32(0x1C462AFF));
/// A maze task's target.
pub const TARGET_COLOR: Color = Color(Rgba32(0x3CB371FF));
pub const ROBOT_COLOR: Color = Color(Rgba32(0x50A0FFFF));
pub const TRAIL_COLOR: Color = Color(Rgba32(0xFF963CFF));
pub const BEST_COLOR: Color = Color(Rgba32(0xE6503CFF));
pub const MEAN_COLOR: Color = Color(Rgba32(0x4682E6FF));
pub const WORST_COLOR: Color = Color(Rgba32(0x969696FF));
pub const FROZEN_COLOR: Color = Color(Rgba32(0x505050FF));
pub const KILL_COLOR: Color = Color(Rgba32(0xFF3030FF));
/// Where the battery was recharged.
pub const RECHARGE_COLOR: Color = Color(Rgba32(0x3CDC6EFF));

/// Model (y up) to view (y down) coordinates, in an arena `height_mm` high.
#[derive(Clone, Copy)]
pub struct Flip {
    pub height_mm: f32,
}

impl Flip {
    pub fn point(&self, x: f32, y: f32) -> [f32; 2] {
        [x, self.height_mm - y]
    }
}

/// Logs the legend: the names and colours of the world's classes (wall, obstacle, lamp, charging
/// area, robot).
pub fn log_legend(rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
    rec.log_static(
        "/",
        &AnnotationContext::new([
            (class::WALL, "wall", WALL_COLOR.0),
            (class::OBSTACLE, "obstacle", OBSTACLE_COLOR.0),
            (class::LAMP, "lamp", LAMP_COLOR.0),
            (class::CHARGER, "charging area", CHARGER_COLOR.0),
            (class::ROBOT, "robot", ROBOT_COLOR.0),
        ]),
    )
}

fn lerp(a: u8, b: u8, t: f32) -> u8 {
    (f32::from(a) + (f32::from(b) - f32::from(a)) * t.clamp(0.0, 1.0)).round() as u8
}

/// An activation's colour (a sensor cone, an input unit): dim grey at 0, bright red at 1.
pub fn activation_color(a: f32) -> Color {
    Color::from_rgb(lerp(90, 255, a), lerp(90, 40, a), lerp(100, 40, a))
}

/// A weight's colour: warm for positive, blue for negative, paler the smaller it is against `max`.
pub fn weight_color(w: f32, max: f32) -> Color {
    let t = if max > 0.0 { (w.abs() / max).sqrt() } else { 0.0 };
    if w >= 0.0 {
        Color::from_rgb(lerp(110, 240, t), lerp(110, 90, t), lerp(110, 50, t))
    } else {
        Color::from_rgb(lerp(110, 60, t), lerp(110, 130, t), lerp(110, 240, t))
    }
}

/// The colour of rank `rank` of `of`: the best red, through yellow and green, the worst blue.
pub fn rank_color(rank: usize, of: usize) -> Color {
    let t = if of > 1 { rank as f32 / (of - 1) as f32 } else { 0.0 };
    let (r, g, b) = if t < 0.5 {
        let u = t * 2.0;
        (lerp(230, 220, u), lerp(60, 200, u), lerp(50, 60, u))
    } else {
        let u = t * 2.0 - 1.0;
        (lerp(220, 60, u), lerp(200, 120, u), lerp(60, 230, u))
    };
    Color::from_rgb(r, g, b)
}

/// The name of [`rank_color`]'s colour, where a few ranks make it clear (two: red and blue;
/// three: red, yellow and blue).
pub fn rank_color_name(rank: usize, of: usize) -> Option<&'static str> {
    match of {
        2 => ["red", "blue"].get(rank).copied(),
        3 => ["red", "yellow", "blue"].get(rank).copied(),
        _ => None,
    }
}

/// A colour a shade lighter for each `shade` (0 unchanged, up to 4), so that lines of one colour
/// can be told apart.
pub fn lighter(color: Color, shade: usize) -> Color {
    let t = (shade % 5) as f32 * 0.12;
    let [r, g, b, a] = color.to_array();
    Color::from_unmultiplied_rgba(lerp(r, 255, t), lerp(g, 255, t), lerp(b, 255, t), a)
}

/// A replay's series colour: "before" blue, "after" red, others by a hash of the label.
pub fn series_color(label: &str) -> Color {
    match label {
        "before" => MEAN_COLOR,
        "after" | "replay" => BEST_COLOR,
        _ => {
            let h = label.bytes().fold(7u32, |h, b| h.wrapping_mul(31).wrapping_add(u32::from(b)));
            Color::from_rgb(
                80 + (h % 170) as u8,
                80 + ((h / 170) % 170) as u8,
                80 + ((h / 28900) % 170) as u8,
            )
        }
    }
}

/// Viridis at `t` in 0..1 ([`crate::colormap::viridis`]), as a Rerun colour.
pub fn viridis(t: f32) -> Color {
    let [r, g, b] = crate::colormap::viridis(t);
    Color::from_rgb(r, g, b)
}
