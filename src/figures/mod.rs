//! Report figures, as SVG and PNG, drawn with plotters like the paper's Figures 8-11: (a) best and
//! average fitness per generation, (b) and (c) the path of the best individual before and after
//! evolution in the environment, to scale; (d) NSGA-II's last generation or MAP-Elites' archive; and the study's
//! comparison of its experiments. Each figure is a module; here what they share: the font, the
//! colours, the legend, and the writing of both files.

mod archive;
mod comparison;
mod fitness;
mod measures;
mod pareto;
mod path;
mod side_by_side;

pub use archive::archive;
pub use comparison::{Compared, comparison, five_numbers};
pub use fitness::{fitness, fitness_axis};
pub use measures::measures;
pub use pareto::pareto;
pub use path::{DrawnLife, EliteLine, elites, path};
pub use side_by_side::{Group, side_by_side};

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) const FONT: &str = "sans-serif";
pub(crate) const FIGURE_PX: (u32, u32) = (900, 640);
pub(crate) const PATH_PX: u32 = 700;
pub(crate) const BEST: RGBColor = RGBColor(220, 60, 45);
pub(crate) const AVERAGE: RGBColor = RGBColor(45, 100, 210);

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The project's own copy of DejaVu Sans: figures render the same on any machine.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// A plotting backend's error as a sentence (the figure's path is added by [`both`]).
pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("{e}")
}

/// The series' labels in a box, in every figure's style.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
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

/// A figure's key: each entry a short line in its style and its label.
pub(crate) type KeyEntry = (String, ShapeStyle);

const KEY_LINE_PX: i32 = 28;
const KEY_GAP_PX: i32 = 36;

/// The rows of a key `width_px` wide: each entry's index and width, side by side while they fit.
/// Widths are estimated (DejaVu Sans averages about 0.56 of its size a character), so that the
/// strip's height is known before it is drawn.
fn key_layout(entries: &[KeyEntry], width_px: u32, font_px: u32) -> Vec<Vec<(usize, i32)>> {
    let available = width_px as i32 - 2 * KEY_GAP_PX;
    let mut rows: Vec<Vec<(usize, i32)>> = vec![Vec::new()];
    let mut used = 0;
    for (i, (label, _)) in entries.iter().enumerate() {
        let w = KEY_LINE_PX + 8 + (label.chars().count() as f64 * 0.56 * f64::from(font_px)).ceil() as i32;
        if used > 0 && used + KEY_GAP_PX + w > available {
            rows.push(Vec::new());
            used = 0;
        }
        used += if used > 0 { KEY_GAP_PX + w } else { w };
        if let Some(row) = rows.last_mut() {
            row.push((i, w));
        }
    }
    rows
}

/// The height of the strip [`draw_key`] fills with `entries` in a figure `width_px` wide.
pub(crate) fn key_height(entries: &[KeyEntry], width_px: u32, font_px: u32) -> u32 {
    12 + key_layout(entries, width_px, font_px).len() as u32 * (font_px + 10)
}

/// A key in a strip of its own under the charts, where it covers no curve: its entries side by
/// side and centred, in as many rows as they need.
pub(crate) fn draw_key<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    entries: &[KeyEntry],
    font_px: u32,
) -> anyhow::Result<()> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let width_px = strip.dim_in_pixel().0;
    let text = TextStyle::from((FONT, font_px).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in key_layout(entries, width_px, font_px).iter().enumerate() {
        let total: i32 = row.iter().map(|(_, w)| w).sum::<i32>() + KEY_GAP_PX * (row.len() as i32 - 1).max(0);
        let mut x = (width_px as i32 - total) / 2;
        let y = 6 + (font_px as i32 + 10) * r as i32 + font_px as i32 / 2 + 2;
        for &(i, w) in row {
            let (label, style) = &entries[i];
            strip.draw(&PathElement::new([(x, y), (x + KEY_LINE_PX, y)], *style)).map_err(draw_err)?;
            strip
                .draw(&Text::new(label.clone(), (x + KEY_LINE_PX + 8, y), text.clone()))
                .map_err(draw_err)?;
            x += w + KEY_GAP_PX;
        }
    }
    Ok(())
}

/// Draws a figure to `<base>.svg` and `<base>.png` (the same drawing code through both
/// backends); returns both paths.
pub(crate) fn both(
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
    let mut temporaries = Vec::new();
    let drawn = (|| {
        let svg_tmp = temporary(&svg)?;
        temporaries.push(svg_tmp.clone());
        let png_tmp = temporary(&png)?;
        temporaries.push(png_tmp.clone());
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
        for tmp in &temporaries {
            let _ = std::fs::remove_file(tmp);
        }
        // The backends' errors are their debug dumps: a full disk is said as such.
        if crate::output::disk_full(&png) || format!("{e:#}").contains("No space left") {
            anyhow::bail!(
                "cannot write the figure {}: the disk is full: free some space and run again",
                png.with_extension("{svg,png}").display()
            );
        }
        return Err(
            e.context(format!("cannot write the figure {}", png.with_extension("{svg,png}").display()))
        );
    }
    Ok([svg, png])
}

/// `dir/.NAME.EXT.PID.N.tmp.EXT` for `dir/NAME.EXT`, created new (no link followed); the
/// backend then writes into it.
fn temporary(path: &Path) -> std::io::Result<PathBuf> {
    let ext = path.extension().map_or("tmp".into(), |s| s.to_string_lossy().into_owned());
    crate::output::create_temporary(path, &format!("tmp.{ext}")).map(|(p, _)| p)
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
        let stats = crate::ga::GenerationStats {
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
            qd: None,
            search: None,
        };
        let e = fitness(&dir.join("f-a-fitness"), "test", &[vec![stats]], [0.0, 1.0]).unwrap_err();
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
