//! MAP-Elites' archive: a grid over behaviour descriptors keeping the best individual found in
//! each cell, and the field's measures of it (QDax's and pyribs' names).

use serde::{Deserialize, Serialize};

use super::individual::{Evaluated, QdMetrics};
use super::objectives::Objectives;
use crate::sim::LifeOutcome;
use crate::spec::{Descriptor, GaSettings, MAX_ARCHIVE_CELLS};

/// An individual the archive keeps: its life, the generation it was lived in (its stream, for a
/// replay), its descriptors and its cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Elite {
    /// Its cell in the grid (row-major: the last descriptor varies fastest).
    pub cell: usize,
    /// The generation its life was lived in.
    pub generation: usize,
    /// Its behaviour descriptors, each in 0..1, in the archive's order.
    pub descriptors: Vec<f64>,
    /// Its genes and life.
    pub evaluated: Evaluated,
}

/// A grid archive: `cells[i]` equal bins of descriptor `i` over 0..1, at most one elite each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "ArchiveFile", try_from = "ArchiveFile")]
pub struct Archive {
    descriptors: Vec<Descriptor>,
    cells: Vec<usize>,
    qd_score_offset: f64,
    grid: Vec<Option<Elite>>,
}

/// What a checkpoint keeps of an archive: its shape and its elites, not its empty cells.
#[derive(Serialize, Deserialize)]
struct ArchiveFile {
    descriptors: Vec<Descriptor>,
    cells: Vec<usize>,
    qd_score_offset: f64,
    elites: Vec<Elite>,
}

impl From<Archive> for ArchiveFile {
    fn from(a: Archive) -> ArchiveFile {
        let elites = a.grid.into_iter().flatten().collect();
        ArchiveFile { descriptors: a.descriptors, cells: a.cells, qd_score_offset: a.qd_score_offset, elites }
    }
}

impl TryFrom<ArchiveFile> for Archive {
    type Error = String;

    fn try_from(f: ArchiveFile) -> Result<Archive, String> {
        let len = f.cells.iter().try_fold(1usize, |n, c| n.checked_mul(*c));
        if f.cells.is_empty() || f.cells.len() != f.descriptors.len() || f.cells.contains(&0) {
            return Err(format!(
                "a grid of 1 or more cells per descriptor, not {:?} over {:?}",
                f.cells, f.descriptors
            ));
        }
        if len.is_none_or(|n| n > MAX_ARCHIVE_CELLS) {
            return Err(format!("a grid of at most {MAX_ARCHIVE_CELLS} cells, not {:?}", f.cells));
        }
        let mut a = Archive::with_grid(f.descriptors, f.cells, f.qd_score_offset);
        for e in f.elites {
            a.restore(e)?;
        }
        Ok(a)
    }
}

impl Archive {
    /// The empty archive of the settings' grid (`ga.map_elites.descriptors`, `ga.map_elites.archive_cells`).
    pub fn new(ga: &GaSettings) -> Archive {
        Archive::with_grid(
            ga.map_elites.descriptors.clone(),
            ga.map_elites.archive_cells.clone(),
            f64::from(ga.map_elites.qd_score_offset),
        )
    }

    fn with_grid(descriptors: Vec<Descriptor>, cells: Vec<usize>, qd_score_offset: f64) -> Archive {
        let len = cells.iter().product();
        Archive { descriptors, cells, qd_score_offset, grid: vec![None; len] }
    }

    /// The descriptors, in the grid's order.
    pub fn descriptors(&self) -> &[Descriptor] {
        &self.descriptors
    }

    /// Cells along each descriptor.
    pub fn cells(&self) -> &[usize] {
        &self.cells
    }

    /// The QD-score's offset.
    pub fn qd_score_offset(&self) -> f64 {
        self.qd_score_offset
    }

    /// How many cells the grid has.
    pub fn len(&self) -> usize {
        self.grid.len()
    }

    /// Whether no cell holds an elite.
    pub fn is_empty(&self) -> bool {
        self.grid.iter().all(Option::is_none)
    }

    /// The elite of `cell`, if it holds one.
    pub fn get(&self, cell: usize) -> Option<&Elite> {
        self.grid.get(cell).and_then(Option::as_ref)
    }

    /// The elites, in cell order.
    pub fn elites(&self) -> impl Iterator<Item = &Elite> {
        self.grid.iter().flatten()
    }

    /// The elites best first (ties: the lower cell first).
    pub fn best_first(&self) -> Vec<&Elite> {
        let mut v: Vec<&Elite> = self.elites().collect();
        v.sort_by(|a, b| b.evaluated.outcome.fitness.total_cmp(&a.evaluated.outcome.fitness));
        v
    }

    /// The cell whose bins hold `descriptors` (each clamped to 0..1; 1 falls in the last bin).
    pub fn cell_of(&self, descriptors: &[f64]) -> usize {
        descriptors.iter().zip(&self.cells).fold(0, |cell, (d, n)| {
            let bin = (d.clamp(0.0, 1.0) * *n as f64) as usize;
            cell * n + bin.min(n - 1)
        })
    }

    /// The centre of `cell` in descriptor space (what QDax calls its centroid).
    pub fn centroid(&self, cell: usize) -> Vec<f64> {
        let mut rest = cell;
        let mut c = vec![0.0; self.cells.len()];
        for (i, n) in self.cells.iter().enumerate().rev() {
            c[i] = ((rest % n) as f64 + 0.5) / *n as f64;
            rest /= n;
        }
        c
    }

    /// The grid as a picture shows it, over its first two descriptors (a third or fourth is
    /// folded in: each shown cell holds the best fitness over them): columns, rows, and each shown
    /// cell's best fitness row by row from the lowest bin of the second descriptor.
    pub fn plane(&self) -> (usize, usize, Vec<Option<f64>>) {
        let (cols, rows) = (self.cells[0], self.cells.get(1).copied().unwrap_or(1));
        let mut best: Vec<Option<f64>> = vec![None; cols * rows];
        for e in self.elites() {
            let c = self.centroid(e.cell);
            let col = ((c[0] * cols as f64) as usize).min(cols - 1);
            let row = c.get(1).map_or(0, |y| ((y * rows as f64) as usize).min(rows - 1));
            let f = e.evaluated.outcome.fitness;
            let slot = &mut best[row * cols + col];
            *slot = Some(slot.map_or(f, |g| g.max(f)));
        }
        (cols, rows, best)
    }

    /// Puts `elite` in its cell as it is (what a file read back holds); an error names a cell
    /// past the grid or the wrong number of descriptors.
    pub fn restore(&mut self, elite: Elite) -> Result<(), String> {
        let cell = elite.cell;
        if cell >= self.grid.len() || elite.descriptors.len() != self.descriptors.len() {
            return Err(format!(
                "an elite in cell {cell} with {} descriptors, where the grid has {} cells and {} descriptors",
                elite.descriptors.len(),
                self.grid.len(),
                self.descriptors.len()
            ));
        }
        let values = elite.descriptors.iter().chain([&elite.evaluated.outcome.fitness]);
        if values.into_iter().any(|v| !v.is_finite())
            || elite.evaluated.genome.0.iter().any(|g| !g.is_finite())
        {
            return Err(format!("the elite of cell {cell} with finite descriptors, fitness and genes"));
        }
        if self.cell_of(&elite.descriptors) != cell {
            return Err(format!(
                "the elite of cell {cell} with descriptors {:?}, which lie in cell {}",
                elite.descriptors,
                self.cell_of(&elite.descriptors)
            ));
        }
        if self.grid[cell].is_some() {
            return Err(format!("one elite in cell {cell}, not two"));
        }
        self.grid[cell] = Some(elite);
        Ok(())
    }

    /// Whether this archive is of the settings' grid (`ga`: its descriptors, cells and offset)
    /// with elites of `genome_len` genes; else what differs, in words.
    pub fn check(&self, ga: &GaSettings, genome_len: usize) -> Result<(), String> {
        if self.descriptors != ga.map_elites.descriptors
            || self.cells != ga.map_elites.archive_cells
            || self.qd_score_offset != f64::from(ga.map_elites.qd_score_offset)
        {
            return Err(format!(
                "an archive over the run's grid ({:?}, {:?} cells, QD-score offset {}), not {:?}, {:?} cells, offset {}",
                ga.map_elites.descriptors,
                ga.map_elites.archive_cells,
                ga.map_elites.qd_score_offset,
                self.descriptors,
                self.cells,
                self.qd_score_offset
            ));
        }
        match self.elites().find(|e| e.evaluated.genome.0.len() != genome_len) {
            Some(e) => Err(format!(
                "elites of {genome_len} genes, not cell {}'s {}",
                e.cell,
                e.evaluated.genome.0.len()
            )),
            None => Ok(()),
        }
    }

    /// `evaluated`, lived in `generation`, kept if its cell is empty or holds a less fit elite
    /// (a tie keeps the elite there); true when it was kept.
    pub fn offer(&mut self, evaluated: &Evaluated, generation: usize, life_steps: usize) -> bool {
        let descriptors: Vec<f64> =
            self.descriptors.iter().map(|d| describe(&evaluated.outcome, *d, life_steps)).collect();
        let cell = self.cell_of(&descriptors);
        let fitter = |e: &Elite| evaluated.outcome.fitness > e.evaluated.outcome.fitness;
        if !self.grid[cell].as_ref().is_none_or(fitter) {
            return false;
        }
        self.grid[cell] = Some(Elite { cell, generation, descriptors, evaluated: evaluated.clone() });
        true
    }

    /// A digest of every elite (cell, generation, descriptors, genes, start and life), 64-bit
    /// FNV-1a over their bits in hex: the run's log keeps it each generation, so that a resumed
    /// run's archive is known to be the one the run had.
    pub fn digest(&self) -> String {
        let mut h = 0xcbf2_9ce4_8422_2325_u64;
        let mut eat = |bytes: &[u8]| {
            for b in bytes {
                h = (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
            }
        };
        for e in self.elites() {
            let (o, s) = (&e.evaluated.outcome, &e.evaluated.start);
            for n in [e.cell, e.generation, e.evaluated.index, o.steps_lived, o.collisions, o.charges] {
                eat(&(n as u64).to_le_bytes());
            }
            for x in e.descriptors.iter().chain([&o.fitness]) {
                eat(&x.to_bits().to_le_bytes());
            }
            for x in [s.x_mm, s.y_mm, s.heading_rad].iter().chain(&e.evaluated.genome.0) {
                eat(&x.to_bits().to_le_bytes());
            }
            eat(&[o.kill.map_or(0, |k| k as u8 + 1)]);
        }
        format!("{h:016x}")
    }

    /// QD-score, coverage, maximum and mean fitness (0 for an empty archive).
    pub fn metrics(&self) -> QdMetrics {
        let fitness: Vec<f64> = self.elites().map(|e| e.evaluated.outcome.fitness).collect();
        let n = fitness.len();
        let sum: f64 = fitness.iter().sum();
        QdMetrics {
            // An empty sum is -0 in Rust; an empty archive scores 0.
            qd_score: if n == 0 { 0.0 } else { sum - self.qd_score_offset * n as f64 },
            coverage: n as f64 / self.grid.len().max(1) as f64,
            max_fitness: if n == 0 { 0.0 } else { fitness.iter().copied().fold(f64::NEG_INFINITY, f64::max) },
            mean_fitness: if n == 0 { 0.0 } else { sum / n as f64 },
            elites: n,
        }
    }
}

/// A life's `descriptor`, in 0..1: the tally's final position or a per-step mean over the life's
/// maximum steps (as NSGA-II's objectives, [`Objectives::of`]); 0 without a tally.
pub fn describe(outcome: &LifeOutcome, descriptor: Descriptor, life_steps: usize) -> f64 {
    let t = outcome.tally.unwrap_or_default();
    let o = Objectives::of(outcome, life_steps);
    match descriptor {
        Descriptor::FinalX => f64::from(t.final_x),
        Descriptor::FinalY => f64::from(t.final_y),
        Descriptor::Speed => o.navigation,
        Descriptor::Clearance => o.clearance,
        Descriptor::Energy => o.energy,
        Descriptor::Coverage => o.coverage,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::Genome;
    use crate::sim::{LifeTally, Pose};
    use crate::spec::Settings;

    fn at(x: f32, y: f32, fitness: f64, index: usize) -> Evaluated {
        let tally = LifeTally { final_x: x, final_y: y, ..LifeTally::default() };
        Evaluated {
            genome: Genome(vec![index as f32]),
            start: Pose { x_mm: 0.0, y_mm: 0.0, heading_rad: 0.0 },
            outcome: LifeOutcome { fitness, tally: Some(tally), ..LifeOutcome::default() },
            index,
        }
    }

    fn grid(cells: [usize; 2], offset: f64) -> Archive {
        Archive::with_grid(vec![Descriptor::FinalX, Descriptor::FinalY], cells.to_vec(), offset)
    }

    #[test]
    fn a_cell_keeps_the_fittest_it_was_offered_and_the_first_of_equals() {
        let mut a = grid([4, 2], 0.0);
        assert!(a.offer(&at(0.1, 0.1, 0.3, 0), 0, 100));
        assert!(!a.offer(&at(0.2, 0.4, 0.2, 1), 0, 100), "less fit, same cell");
        assert!(!a.offer(&at(0.15, 0.3, 0.3, 2), 1, 100), "a tie keeps the elite");
        assert!(a.offer(&at(0.24, 0.0, 0.5, 3), 2, 100), "fitter, same cell");
        assert!(a.offer(&at(1.0, 1.0, 0.1, 4), 2, 100), "the far corner is the last cell");
        let kept: Vec<(usize, usize, usize)> =
            a.elites().map(|e| (e.cell, e.evaluated.index, e.generation)).collect();
        assert_eq!(kept, [(0, 3, 2), (7, 4, 2)]);
        assert_eq!(a.get(7).map(|e| e.descriptors.clone()), Some(vec![1.0, 1.0]));
        assert_eq!(a.best_first()[0].evaluated.index, 3);
    }

    #[test]
    fn cells_are_row_major_and_their_centroids_are_their_centres() {
        let a = grid([4, 2], 0.0);
        assert_eq!(a.len(), 8);
        assert_eq!(a.cell_of(&[0.0, 0.0]), 0);
        assert_eq!(a.cell_of(&[0.0, 0.6]), 1);
        assert_eq!(a.cell_of(&[0.3, 0.2]), 2);
        assert_eq!(a.cell_of(&[0.99, 0.51]), 7);
        assert_eq!(a.cell_of(&[-3.0, 7.0]), 1, "outside 0..1 is the edge's bin");
        for cell in 0..a.len() {
            assert_eq!(a.cell_of(&a.centroid(cell)), cell);
        }
        assert_eq!(a.centroid(5), vec![0.625, 0.75]);
    }

    #[test]
    fn the_metrics_are_the_hand_computed_ones() {
        let mut a = grid([2, 2], 0.25);
        assert_eq!(
            a.metrics(),
            QdMetrics { qd_score: 0.0, coverage: 0.0, max_fitness: 0.0, mean_fitness: 0.0, elites: 0 }
        );
        for (x, y, f) in [(0.1, 0.1, 0.5), (0.9, 0.1, 0.75), (0.9, 0.9, 0.25), (0.8, 0.2, 0.5)] {
            a.offer(&at(x, y, f, 0), 0, 100);
        }
        // Three cells: 0.5, 0.75 (0.5 offered after it is less fit) and 0.25.
        let m = a.metrics();
        assert_eq!(m.elites, 3);
        assert_eq!(m.coverage, 0.75);
        assert_eq!(m.max_fitness, 0.75);
        assert_eq!(m.mean_fitness, 0.5);
        assert_eq!(m.qd_score, (0.5 - 0.25) + (0.75 - 0.25) + (0.25 - 0.25));
    }

    #[test]
    fn an_archive_reads_back_as_it_was_written() {
        let mut a = grid([3, 3], 0.0);
        a.offer(&at(0.5, 0.5, 0.1 + 0.2, 1), 4, 100);
        let text = serde_json::to_string(&a).unwrap();
        assert_eq!(text.matches("\"cell\":").count(), 1, "empty cells are not written: {text}");
        assert_eq!(serde_json::from_str::<Archive>(&text).unwrap(), a);
        let bad = text.replace("\"cell\":4", "\"cell\":9");
        assert!(serde_json::from_str::<Archive>(&bad).is_err(), "a cell past the grid is refused");
    }

    #[test]
    fn a_file_archive_must_be_a_bounded_grid_with_each_elite_once_in_its_cell() {
        let mut a = grid([3, 3], 0.0);
        a.offer(&at(0.5, 0.5, 0.3, 1), 4, 100);
        let text = serde_json::to_string(&a).unwrap();
        let read = |t: &str| serde_json::from_str::<Archive>(t).map_err(|e| e.to_string());
        for (bad, says) in [
            (text.replace("\"cells\":[3,3]", "\"cells\":[0,3]"), "1 or more cells"),
            (text.replace("\"cells\":[3,3]", "\"cells\":[1099511627776,1099511627776]"), "at most 1000000"),
            (text.replace("\"cells\":[3,3]", "\"cells\":[9]"), "per descriptor"),
            (text.replace("\"cell\":4", "\"cell\":5"), "lie in cell 4"),
            (
                text.replace(
                    "\"elites\":[",
                    &format!(
                        "\"elites\":[{},",
                        &text[text.find("{\"cell\"").unwrap()..text.rfind(']').unwrap()]
                    ),
                ),
                "not two",
            ),
        ] {
            let e = read(&bad).expect_err(&bad);
            assert!(e.contains(says), "{e}");
        }
        let mut ga = Settings::defaults().unwrap().ga;
        (ga.map_elites.descriptors, ga.map_elites.archive_cells) =
            (vec![Descriptor::FinalX, Descriptor::FinalY], vec![3, 3]);
        assert!(a.check(&ga, 1).is_ok());
        assert!(a.check(&ga, 18).unwrap_err().contains("18 genes"));
        ga.map_elites.archive_cells = vec![3, 4];
        assert!(a.check(&ga, 1).unwrap_err().contains("the run's grid"));
    }
}
