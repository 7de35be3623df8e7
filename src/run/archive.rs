//! MAP-Elites' archive on disk: `archive.csv`, a row per elite (pyribs' data frame: cell,
//! descriptors, fitness, then the life and genes as `population.csv` writes them), and
//! `archive.npz`, the whole grid as QDax's repertoire holds it (`centroids`, `fitness`,
//! `descriptors`, `genomes`), which its and pyribs' plots take.

use std::fmt::Write as _;
use std::path::Path;

use super::files::{Csv, LifeColumns, line_error, write_atomic, write_life};
use super::npz::Npz;
use crate::error::InputError;
use crate::ga::QdMetrics;
use crate::ga::{Archive, Elite};
use crate::spec::{GaSettings, Settings};

/// The archive's rows: [`archive_csv`].
pub const ARCHIVE_FILE: &str = "archive.csv";
/// The archive's grid for numpy: [`archive_npz`].
pub const ARCHIVE_NPZ_FILE: &str = "archive.npz";

/// `archive.csv`: `cell`, the cell's centre and the elite's value of each descriptor, its
/// fitness, the generation and index its life was lived as, then its life and genes.
pub fn archive_csv(archive: &Archive, genome_len: usize, blocked: &str) -> String {
    let names: Vec<&str> = archive.descriptors().iter().map(|d| d.name()).collect();
    let mut s = String::from("cell");
    for n in &names {
        let _ = write!(s, ",centroid_{n}");
    }
    for n in &names {
        let _ = write!(s, ",{n}");
    }
    let _ = write!(s, ",fitness,generation,index,{}", super::files::life_header("", blocked));
    for i in 0..genome_len {
        let _ = write!(s, ",g{i}");
    }
    s.push('\n');
    for e in archive.elites() {
        let _ = write!(s, "{}", e.cell);
        for c in archive.centroid(e.cell) {
            let _ = write!(s, ",{c}");
        }
        for d in &e.descriptors {
            let _ = write!(s, ",{d}");
        }
        let _ = write!(s, ",{},{},{},", e.evaluated.outcome.fitness, e.generation, e.evaluated.index);
        write_life(&mut s, &e.evaluated);
    }
    s
}

/// `archive.npz`: every cell of the grid, in `archive.csv`'s cell order: `centroids` (cells x
/// descriptors), `fitness` (cells; -inf where empty, as QDax marks it), `descriptors` (NaN where
/// empty), `genomes` (cells x genes; NaN where empty), `generation` (-1 where empty), and the
/// grid's `shape`, `descriptor_names` and `qd_score_offset`.
pub fn archive_npz(archive: &Archive, genome_len: usize) -> Vec<u8> {
    let (cells, d) = (archive.len(), archive.descriptors().len());
    let mut centroids = Vec::with_capacity(cells * d);
    let mut fitness = vec![f64::NEG_INFINITY; cells];
    let mut descriptors = vec![f64::NAN; cells * d];
    let mut genomes = vec![f32::NAN; cells * genome_len];
    let mut generation = vec![-1i64; cells];
    for cell in 0..cells {
        centroids.extend(archive.centroid(cell));
    }
    for e in archive.elites() {
        fitness[e.cell] = e.evaluated.outcome.fitness;
        descriptors[e.cell * d..(e.cell + 1) * d].copy_from_slice(&e.descriptors);
        let genes = &e.evaluated.genome.0[..genome_len.min(e.evaluated.genome.0.len())];
        genomes[e.cell * genome_len..e.cell * genome_len + genes.len()].copy_from_slice(genes);
        generation[e.cell] = e.generation as i64;
    }
    let mut z = Npz::default();
    z.f64("centroids", &[cells, d], &centroids);
    z.f64("fitness", &[cells], &fitness);
    z.f64("descriptors", &[cells, d], &descriptors);
    z.f32("genomes", &[cells, genome_len], &genomes);
    z.i64("generation", &[cells], &generation);
    z.i64("shape", &[d], &archive.cells().iter().map(|c| *c as i64).collect::<Vec<_>>());
    z.strings("descriptor_names", &archive.descriptors().iter().map(|d| d.name()).collect::<Vec<_>>());
    z.f64("qd_score_offset", &[], &[archive.qd_score_offset()]);
    z.finish()
}

/// `archive.csv` and `archive.npz` of `archive` written into `dir`, each whole.
pub fn write_archive(dir: &Path, archive: &Archive, genome_len: usize, blocked: &str) -> anyhow::Result<()> {
    write_atomic(&dir.join(ARCHIVE_FILE), archive_csv(archive, genome_len, blocked).as_bytes())?;
    write_atomic(&dir.join(ARCHIVE_NPZ_FILE), &archive_npz(archive, genome_len))
}

/// A run's `archive.csv` read back into the grid of its settings (`ga`): each elite's cell,
/// descriptors, fitness, generation, index, life and genes; an error names the file and line.
pub fn read_archive(path: &Path, ga: &GaSettings) -> Result<Archive, InputError> {
    let origin = path.display().to_string();
    let text = crate::error::read_text(path)?;
    let csv = Csv::new(&text, &origin);
    let names: Vec<&str> = ga.map_elites.descriptors.iter().map(|d| d.name()).collect();
    let descriptors = names.iter().map(|n| csv.column(n)).collect::<Result<Vec<usize>, _>>()?;
    let [cell, fitness, generation, index] =
        ["cell", "fitness", "generation", "index"].map(|n| csv.column(n));
    let [cell, fitness, generation, index] = [cell?, fitness?, generation?, index?];
    let life = LifeColumns::find(&csv, "")?;
    let mut archive = Archive::new(ga);
    for row in csv.rows() {
        let (line, f) = row?;
        let bad = |what: &str| line_error(&origin, line, what);
        let whole = |i: usize| f[i].parse::<usize>().map_err(|_| bad("whole numbers"));
        let double = |i: usize| f[i].parse::<f64>().map_err(|_| bad("numbers"));
        let evaluated = life.read((&origin, line), &f, csv.genes_from, (double(fitness)?, whole(index)?))?;
        let elite = Elite {
            cell: f[cell].parse::<usize>().map_err(|_| bad("a cell number in `cell`"))?,
            generation: whole(generation)?,
            descriptors: descriptors.iter().map(|i| double(*i)).collect::<Result<Vec<f64>, _>>()?,
            evaluated,
        };
        archive.restore(elite).map_err(|e| bad(&format!("an elite of the run's grid, not {e}")))?;
    }
    Ok(archive)
}

/// A run's `archive.csv` read back and checked against the run: of its settings' grid, each
/// elite once and in the cell its descriptors put it, and measuring what `last` (stats.csv's last
/// generation) says the run's archive measured, so that an edited or cut file is refused.
pub fn checked_archive(
    dir: &Path,
    settings: &Settings,
    last: Option<&QdMetrics>,
) -> Result<Archive, InputError> {
    let path = dir.join(ARCHIVE_FILE);
    let archive = read_archive(&path, &settings.ga)?;
    let refuse = |what: String| InputError::Refused {
        file: path.as_path().into(),
        message: format!(
            "{what}: it is not the archive this run left (edited, cut, or of another run); run the run again"
        ),
    };
    archive.check(&settings.ga, settings.genome_len()).map_err(|e| refuse(format!("expected {e}")))?;
    let measured = archive.metrics();
    match last {
        Some(m) if *m == measured => Ok(archive),
        Some(m) => Err(refuse(format!(
            "its {} elites measure QD-score {}, max fitness {}, where stats.csv's last generation has {} elites, {}, {}",
            measured.elites, measured.qd_score, measured.max_fitness, m.elites, m.qd_score, m.max_fitness
        ))),
        None => Err(refuse("stats.csv has no MAP-Elites measures to check it by".into())),
    }
}
