//! (b) and (c): a life's path in its environment, to scale.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FONT, PATH_PX, both, draw_err, legend};
use crate::spec::{EnvironmentSpec, ObstacleSpec};
use crate::task::Episode;

/// One life as figure (b) or (c) draws it: where it went, and the marks along it.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnLife {
    /// The start, then the centre after each step.
    pub points: Vec<[f32; 2]>,
    /// The end mark's legend: `end`, or why it was killed.
    pub end: String,
    /// Where the modular task's battery was recharged.
    pub recharges: Vec<[f32; 2]>,
    /// A maze task's walls, the arena's sides included.
    pub walls: Vec<[[f32; 2]; 2]>,
    /// A target task's target: its centre and radius.
    pub target_mm: Option<([f32; 2], f32)>,
}

impl DrawnLife {
    /// A relived life in a world of `walls` with its task's target, if it has one.
    pub fn of(episode: &Episode, walls: Vec<[[f32; 2]; 2]>, target_mm: Option<([f32; 2], f32)>) -> DrawnLife {
        DrawnLife {
            points: episode.positions(),
            end: episode.outcome().kill.map_or_else(|| "end".to_string(), |k| format!("end ({})", k.name())),
            recharges: episode.recharges(),
            walls,
            target_mm,
        }
    }
}

/// (b) or (c): the environment to scale and the path of one life, start and end marked.
pub fn path(
    base: &Path,
    title: &str,
    env: &EnvironmentSpec,
    robot_radius_mm: f32,
    life: &DrawnLife,
) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        env: &EnvironmentSpec,
        robot_radius_mm: f32,
        life: &DrawnLife,
    ) -> anyhow::Result<()> {
        let (mut chart, px_per_mm) = arena_chart(root, title, env, &life.walls)?;
        if let Some(([x, y], radius_mm)) = life.target_mm {
            let px = (f64::from(radius_mm) * px_per_mm).round().max(2.0) as i32;
            chart
                .draw_series([Circle::new((f64::from(x), f64::from(y)), px, TARGET.mix(0.35).filled())])
                .map_err(draw_err)?
                .label("target")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, TARGET.filled()));
        }
        draw_life(&mut chart, life, (f64::from(robot_radius_mm) * px_per_mm).round().max(1.0) as i32)?;
        draw_border(&mut chart, env)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
        Ok(())
    }
    both(
        base,
        arena_size(env),
        |root| draw(root, title, env, robot_radius_mm, life),
        |root| draw(root, title, env, robot_radius_mm, life),
    )
}

/// A path figure's size: `PATH_PX` wide, as high as the arena's aspect needs.
fn arena_size(env: &EnvironmentSpec) -> (u32, u32) {
    let aspect = env.arena.height_mm / env.arena.width_mm;
    (PATH_PX, ((PATH_PX as f32 - 60.0) * aspect + 100.0).round().clamp(200.0, 2000.0) as u32)
}

/// A chart of `env`'s arena titled `title`, axes in mm in the model's own coordinates (y up, as
/// plotters' charts are), its charger, obstacles, lamp and `walls` drawn; and the chart's pixels
/// per millimetre.
fn arena_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    env: &EnvironmentSpec,
    walls: &[[[f32; 2]; 2]],
) -> anyhow::Result<(Chart<'a, DB>, f64)> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (w, h) = (f64::from(env.arena.width_mm), f64::from(env.arena.height_mm));
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 18))
        .margin(14)
        .margin_right(26)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..w, 0.0..h)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FONT, 14))
        .draw()
        .map_err(draw_err)?;
    let (x0, _) = chart.backend_coord(&(0.0, 0.0));
    let (x1, _) = chart.backend_coord(&(w, 0.0));
    let px_per_mm = f64::from(x1 - x0) / w;
    let scale = |r: f32| -> i32 { (f64::from(r) * px_per_mm).round().max(1.0) as i32 };
    draw_arena(&mut chart, env, &scale)?;
    let at = |p: [f32; 2]| (f64::from(p[0]), f64::from(p[1]));
    chart
        .draw_series(walls.iter().map(|[a, b]| PathElement::new([at(*a), at(*b)], OBSTACLE.stroke_width(3))))
        .map_err(draw_err)?;
    Ok((chart, px_per_mm))
}

/// The arena's walls, over what was drawn inside.
fn draw_border<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, env: &EnvironmentSpec) -> anyhow::Result<()> {
    let (w, h) = (f64::from(env.arena.width_mm), f64::from(env.arena.height_mm));
    chart
        .draw_series([PathElement::new(
            [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
            BLACK.stroke_width(3),
        )])
        .map_err(draw_err)?;
    Ok(())
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

const OBSTACLE: RGBColor = RGBColor(110, 110, 125);
const CHARGER: RGBColor = RGBColor(120, 200, 140);
const LAMP: RGBColor = RGBColor(250, 200, 30);
const PATH: RGBColor = RGBColor(230, 110, 20);
const TARGET: RGBColor = RGBColor(200, 40, 160);

/// The charging area, the obstacles (a moving one where it starts, paler, over its track) and the
/// lamp, to scale (`scale`: mm to pixels).
fn draw_arena<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    env: &EnvironmentSpec,
    scale: &dyn Fn(f32) -> i32,
) -> anyhow::Result<()> {
    let at = |p: [f32; 2]| (f64::from(p[0]), f64::from(p[1]));
    if let Some(c) = &env.charging_area {
        chart
            .draw_series([Circle::new(at(c.center_mm), scale(c.radius_mm), CHARGER.mix(0.45).filled())])
            .map_err(draw_err)?
            .label("charging area")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, CHARGER.filled()));
    }
    for o in &env.obstacles {
        match o {
            ObstacleSpec::Circle { center_mm, radius_mm, motion, .. } => {
                let color = if motion.is_some() { OBSTACLE.mix(0.45) } else { OBSTACLE.into() };
                if let Some(m) = motion {
                    let track: Vec<(f64, f64)> = m.track(*center_mm, 64).into_iter().map(at).collect();
                    chart.draw_series([PathElement::new(track, OBSTACLE.mix(0.5))]).map_err(draw_err)?;
                }
                chart
                    .draw_series([Circle::new(at(*center_mm), scale(*radius_mm), color.filled())])
                    .map_err(draw_err)?;
            }
            ObstacleSpec::Polygon { points_mm, .. } => {
                let pts: Vec<(f64, f64)> = points_mm.iter().copied().map(at).collect();
                chart.draw_series([Polygon::new(pts, OBSTACLE.filled())]).map_err(draw_err)?;
            }
        }
    }
    if let Some(l) = &env.lamp {
        chart
            .draw_series([Circle::new(at(l.position_mm), 9, LAMP.filled())])
            .map_err(draw_err)?
            .label("lamp")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, LAMP.filled()));
    }
    Ok(())
}

/// The life's path, its start and its end (`body`: the robot's radius in pixels), with the cause
/// of a kill and where it recharged.
fn draw_life<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    life: &DrawnLife,
    body: i32,
) -> anyhow::Result<()> {
    let at = |p: &[f32; 2]| (f64::from(p[0]), f64::from(p[1]));
    let path: Vec<(f64, f64)> = life.points.iter().map(at).collect();
    chart
        .draw_series(LineSeries::new(path.clone(), PATH.stroke_width(2)))
        .map_err(draw_err)?
        .label(format!("path, {} steps", path.len().saturating_sub(1)))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], PATH.stroke_width(2)));
    let (Some(first), Some(last)) = (path.first(), path.last()) else { return Ok(()) };
    chart
        .draw_series([Circle::new(*first, body, BLUE.stroke_width(2))])
        .map_err(draw_err)?
        .label("start")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, BLUE.stroke_width(2)));
    chart
        .draw_series([Circle::new(*last, body, BLACK.stroke_width(2))])
        .map_err(draw_err)?
        .label(life.end.clone())
        .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
    // The modular task: where the battery was recharged.
    if !life.recharges.is_empty() {
        let mark = RGBColor(30, 150, 70);
        chart
            .draw_series(life.recharges.iter().map(|p| TriangleMarker::new(at(p), 9, mark.filled())))
            .map_err(draw_err)?
            .label(format!("recharged ({})", life.recharges.len()))
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 7, mark.filled()));
    }
    Ok(())
}

/// One elite's path for [`elites`]: its cell, its fitness, where it went (mm, from its start).
pub struct EliteLine {
    /// Its cell in the archive.
    pub cell: usize,
    /// Its fitness.
    pub fitness: f64,
    /// Its body's centre, step by step.
    pub points: Vec<[f32; 2]>,
}

/// The elites' paths in the arena: each coloured by its fitness on `scale` as the archive's grid
/// is, ending in a dot labelled with its cell and fitness.
pub fn elites(
    base: &Path,
    title: &str,
    env: &EnvironmentSpec,
    walls: &[[[f32; 2]; 2]],
    lines: &[EliteLine],
    scale: [f32; 2],
) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        env: &EnvironmentSpec,
        walls: &[[[f32; 2]; 2]],
        lines: &[EliteLine],
        [lo, hi]: [f32; 2],
    ) -> anyhow::Result<()> {
        let (mut chart, _) = arena_chart(root, title, env, walls)?;
        let (w, h) = (f64::from(env.arena.width_mm), f64::from(env.arena.height_mm));
        let at = |p: &[f32; 2]| (f64::from(p[0]), f64::from(p[1]));
        // The maze's fitnesses are hundredths, near 0: a third decimal tells them apart.
        let decimals = if lo < 0.0 { 3 } else { 2 };
        for line in lines {
            let t = ((line.fitness as f32 - lo) / (hi - lo).max(1e-9)).clamp(0.0, 1.0);
            let [r, g, b] = crate::colormap::viridis(t);
            let colour = RGBColor(r, g, b);
            let path: Vec<(f64, f64)> = line.points.iter().map(at).collect();
            chart.draw_series(LineSeries::new(path.clone(), colour.stroke_width(2))).map_err(draw_err)?;
            if let Some(end) = path.last() {
                chart.draw_series([Circle::new(*end, 4, colour.filled())]).map_err(draw_err)?;
                let label = format!("cell {}: {:.*}", line.cell, decimals, line.fitness);
                // Right of the dot, or left of it in the arena's right third, so it stays inside.
                let right_third = end.0 > 0.66 * w;
                let (x, anchor) = if right_third {
                    (end.0 - 0.012 * w, HPos::Right)
                } else {
                    (end.0 + 0.012 * w, HPos::Left)
                };
                let style = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(anchor, VPos::Bottom));
                chart.draw_series([Text::new(label, (x, end.1 + 0.012 * h), style)]).map_err(draw_err)?;
            }
        }
        draw_border(&mut chart, env)
    }
    both(
        base,
        arena_size(env),
        |r| draw(r, title, env, walls, lines, scale),
        |r| draw(r, title, env, walls, lines, scale),
    )
}
