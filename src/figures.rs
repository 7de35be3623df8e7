//! Report figures, as SVG and PNG, drawn with plotters like the paper's Figures 8-11: (a) best and
//! average fitness per generation, (b) and (c) the path of the best individual before and after
//! evolution in the environment, to scale.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ga::{GenerationStats, Pareto};
use crate::sim::Trajectory;
use crate::spec::{EnvironmentSpec, ObstacleMotion, ObstacleSpec};

const FONT: &str = "sans-serif";
const FIGURE_PX: (u32, u32) = (900, 640);
const PATH_PX: u32 = 700;
const BEST: RGBColor = RGBColor(220, 60, 45);
const AVERAGE: RGBColor = RGBColor(45, 100, 210);

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The project's own copy of DejaVu Sans: figures render the same on any machine.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// A plotting backend's error as a sentence (the figure's path is added by [`both`]).
fn draw_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("{e}")
}

/// Draws a figure to `<base>.svg` and `<base>.png` (the same drawing code through both
/// backends); returns both paths.
/// The series' labels in a box, in every figure's style.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, font_px))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)
}

fn both(
    base: &Path,
    size: (u32, u32),
    svg_draw: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> anyhow::Result<()>,
    png_draw: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<[PathBuf; 2]> {
    register_font();
    let svg = base.with_extension("svg");
    let png = base.with_extension("png");
    if let Some(dir) = base.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    // Each drawn to a name of this process's own (keeping its extension, which picks the PNG
    // encoder), then renamed: a figure is whole or not there.
    let (svg_tmp, png_tmp) = (temporary(&svg), temporary(&png));
    let drawn = (|| {
        {
            let root = SVGBackend::new(&svg_tmp, size).into_drawing_area();
            svg_draw(&root)?;
            root.present().map_err(draw_err)?;
        }
        {
            let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
            png_draw(&root)?;
            root.present().map_err(draw_err)?;
        }
        for (tmp, path) in [(&svg_tmp, &svg), (&png_tmp, &png)] {
            std::fs::rename(tmp, path)?;
        }
        anyhow::Ok(())
    })();
    if let Err(e) = drawn {
        for tmp in [&svg_tmp, &png_tmp] {
            let _ = std::fs::remove_file(tmp);
        }
        return Err(
            e.context(format!("cannot write the figure {}", png.with_extension("{svg,png}").display()))
        );
    }
    Ok([svg, png])
}

/// `dir/.NAME.PID.tmp.EXT` for `dir/NAME.EXT`.
fn temporary(path: &Path) -> PathBuf {
    let stem = path.file_stem().map_or("figure".into(), |s| s.to_string_lossy().into_owned());
    let ext = path.extension().map_or("tmp".into(), |s| s.to_string_lossy().into_owned());
    path.with_file_name(format!(".{stem}.{}.tmp.{ext}", std::process::id()))
}

/// (a): best and average fitness per generation of every run (thin) and their mean (bold).
pub fn fitness(base: &Path, title: &str, runs: &[Vec<GenerationStats>]) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        runs: &[Vec<GenerationStats>],
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(draw_err)?;
        let generations = runs.iter().map(|r| r.len()).max().unwrap_or(1).saturating_sub(1).max(1);
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 24))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(0usize..generations, 0.0f64..1.0)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("generation")
            .y_desc("fitness")
            .label_style((FONT, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        for run in runs {
            for (color, pick) in [(BEST, 0), (AVERAGE, 1)] {
                let points = run.iter().map(|g| (g.generation, if pick == 0 { g.best } else { g.mean }));
                chart
                    .draw_series(LineSeries::new(points, color.mix(0.3).stroke_width(1)))
                    .map_err(draw_err)?;
            }
        }
        let mean_of = |pick: usize| -> Vec<(usize, f64)> {
            (0..=generations)
                .filter_map(|g| {
                    let values: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| r.get(g))
                        .map(|s| if pick == 0 { s.best } else { s.mean })
                        .collect();
                    (!values.is_empty()).then(|| (g, values.iter().sum::<f64>() / values.len() as f64))
                })
                .collect()
        };
        let label = |what: &str| {
            if runs.len() > 1 { format!("{what} (mean of {} runs)", runs.len()) } else { what.into() }
        };
        chart
            .draw_series(LineSeries::new(mean_of(0), BEST.stroke_width(3)))
            .map_err(draw_err)?
            .label(label("best"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BEST.stroke_width(3)));
        chart
            .draw_series(LineSeries::new(mean_of(1), AVERAGE.stroke_width(3)))
            .map_err(draw_err)?
            .label(label("average"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], AVERAGE.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::LowerRight, 16)?;
        Ok(())
    }
    both(base, FIGURE_PX, |root| draw(root, title, runs), |root| draw(root, title, runs))
}

/// (d), for NSGA-II: a generation in its first two objectives, the first front red, the axes
/// from a little below the front to 1 (the individuals below are left out).
pub fn pareto(base: &Path, title: &str, p: &Pareto) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        p: &Pareto,
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(draw_err)?;
        let name = |i: usize| p.names.get(i).cloned().unwrap_or_default();
        let front = &p.points[..p.front.min(p.points.len())];
        let low = |k: usize| {
            let least = front.iter().filter_map(|q| q.get(k)).fold(1.0f32, |m, v| m.min(*v));
            (f64::from(least) - 0.15).clamp(0.0, 0.9)
        };
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 20))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(low(0)..1.0, low(1)..1.0)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(name(0))
            .y_desc(name(1))
            .label_style((FONT, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        let xy = |q: &Vec<f32>| {
            (f64::from(q.first().copied().unwrap_or(0.0)), f64::from(q.get(1).copied().unwrap_or(0.0)))
        };
        let rest = &p.points[front.len()..];
        let (x0, y0) = (low(0), low(1));
        chart
            .draw_series(
                rest.iter()
                    .filter(|q| xy(q).0 >= x0 && xy(q).1 >= y0)
                    .map(|q| Circle::new(xy(q), 3, RGBColor(150, 150, 150).filled())),
            )
            .map_err(draw_err)?
            .label("the others")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, RGBColor(150, 150, 150).filled()));
        chart
            .draw_series(front.iter().map(|q| Circle::new(xy(q), 5, BEST.filled())))
            .map_err(draw_err)?
            .label(match front.len() {
                1 => "first front (1 individual)".to_string(),
                n => format!("first front ({n} individuals)"),
            })
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BEST.filled()));
        legend(&mut chart, SeriesLabelPosition::LowerLeft, 16)?;
        Ok(())
    }
    both(base, (640, 640), |root| draw(root, title, p), |root| draw(root, title, p))
}

/// (b) or (c): the environment to scale and the path of one life, start and end marked.
pub fn path(
    base: &Path,
    title: &str,
    env: &EnvironmentSpec,
    robot_radius_mm: f32,
    replay: &Trajectory,
) -> anyhow::Result<[PathBuf; 2]> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        env: &EnvironmentSpec,
        robot_radius_mm: f32,
        replay: &Trajectory,
    ) -> anyhow::Result<()> {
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
        // Coordinates are the model's own (y up): plotters' charts are y-up too.
        // A radius in mm as pixels of this chart.
        let (x0, _) = chart.backend_coord(&(0.0, 0.0));
        let (x1, _) = chart.backend_coord(&(w, 0.0));
        let px_per_mm = f64::from(x1 - x0) / w;
        let scale = |r: f32| -> i32 { (f64::from(r) * px_per_mm).round().max(1.0) as i32 };
        if let Some(c) = &env.charging_area {
            let r = scale(c.radius_mm);
            chart
                .draw_series([Circle::new(
                    (f64::from(c.center_mm[0]), f64::from(c.center_mm[1])),
                    r,
                    RGBColor(120, 200, 140).mix(0.45).filled(),
                )])
                .map_err(draw_err)?
                .label("charging area")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, RGBColor(120, 200, 140).filled()));
        }
        for o in &env.obstacles {
            match o {
                ObstacleSpec::Circle { center_mm, radius_mm, motion, .. } => {
                    // A moving circle is drawn where it starts, paler, over its track.
                    let color = if motion.is_some() {
                        RGBColor(110, 110, 125).mix(0.45)
                    } else {
                        RGBColor(110, 110, 125).into()
                    };
                    if let Some(m) = motion {
                        let track: Vec<(f64, f64)> = (0..=64)
                            .map(|k| {
                                let length = match m {
                                    ObstacleMotion::Segment { to_mm, .. } => {
                                        2.0 * ((to_mm[0] - center_mm[0]).powi(2)
                                            + (to_mm[1] - center_mm[1]).powi(2))
                                        .sqrt()
                                    }
                                    ObstacleMotion::Orbit { around_mm, .. } => {
                                        std::f32::consts::TAU
                                            * ((around_mm[0] - center_mm[0]).powi(2)
                                                + (around_mm[1] - center_mm[1]).powi(2))
                                            .sqrt()
                                    }
                                };
                                let p = m.position(*center_mm, length * k as f32 / 64.0);
                                (f64::from(p[0]), f64::from(p[1]))
                            })
                            .collect();
                        chart
                            .draw_series([PathElement::new(track, RGBColor(110, 110, 125).mix(0.5))])
                            .map_err(draw_err)?;
                    }
                    let r = scale(*radius_mm);
                    chart
                        .draw_series([Circle::new(
                            (f64::from(center_mm[0]), f64::from(center_mm[1])),
                            r,
                            color.filled(),
                        )])
                        .map_err(draw_err)?;
                }
                ObstacleSpec::Polygon { points_mm, .. } => {
                    let pts: Vec<(f64, f64)> =
                        points_mm.iter().map(|p| (f64::from(p[0]), f64::from(p[1]))).collect();
                    chart
                        .draw_series([Polygon::new(pts, RGBColor(110, 110, 125).filled())])
                        .map_err(draw_err)?;
                }
            }
        }
        if let Some(l) = &env.lamp {
            chart
                .draw_series([Circle::new(
                    (f64::from(l.position_mm[0]), f64::from(l.position_mm[1])),
                    9,
                    RGBColor(250, 200, 30).filled(),
                )])
                .map_err(draw_err)?
                .label("lamp")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, RGBColor(250, 200, 30).filled()));
        }
        let path: Vec<(f64, f64)> = std::iter::once(replay.start)
            .chain(replay.steps.iter().map(|s| s.pose))
            .map(|p| (f64::from(p.x_mm), f64::from(p.y_mm)))
            .collect();
        chart
            .draw_series(LineSeries::new(path.clone(), RGBColor(230, 110, 20).stroke_width(2)))
            .map_err(draw_err)?
            .label(format!("path, {} steps", replay.steps.len()))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], RGBColor(230, 110, 20).stroke_width(2)));
        let body = scale(robot_radius_mm);
        if let (Some(first), Some(last)) = (path.first(), path.last()) {
            chart
                .draw_series([Circle::new(*first, body, BLUE.stroke_width(2))])
                .map_err(draw_err)?
                .label("start")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, BLUE.stroke_width(2)));
            chart
                .draw_series([Circle::new(*last, body, BLACK.stroke_width(2))])
                .map_err(draw_err)?
                .label(match replay.outcome.kill {
                    Some(k) => format!("end ({})", k.name()),
                    None => "end".to_string(),
                })
                .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
        }
        // The arena's walls.
        chart
            .draw_series([PathElement::new(
                [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
                BLACK.stroke_width(3),
            )])
            .map_err(draw_err)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
        Ok(())
    }
    let aspect = env.arena.height_mm / env.arena.width_mm;
    let size = (PATH_PX, ((PATH_PX as f32 - 60.0) * aspect + 100.0).round().clamp(200.0, 2000.0) as u32);
    both(
        base,
        size,
        |root| draw(root, title, env, robot_radius_mm, replay),
        |root| draw(root, title, env, robot_radius_mm, replay),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure that cannot be written is an error that names it in a sentence, and leaves no
    /// temporary file behind.
    #[test]
    fn a_figure_that_cannot_be_written_says_so_in_a_sentence() {
        let dir = std::env::temp_dir().join(format!("neurogen-figures-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("f-a-fitness.png")).unwrap();
        let stats = GenerationStats {
            generation: 0,
            best: 0.5,
            mean: 0.25,
            worst: 0.0,
            best_individual: crate::ga::Evaluated {
                genome: crate::brain::Genome(vec![0.0; 18]),
                start: crate::sim::Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 },
                outcome: crate::sim::LifeOutcome::default(),
                index: 0,
            },
        };
        let e = fitness(&dir.join("f-a-fitness"), "test", &[vec![stats]]).unwrap_err();
        let text = format!("{e:#}");
        assert!(text.contains("cannot write the figure") && text.contains("f-a-fitness"), "{text}");
        assert!(!text.contains("Error(") && !text.contains("{ "), "no debug dump: {text}");
        let left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp"))
            .collect();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(left.is_empty(), "{left:?}");
    }
}
