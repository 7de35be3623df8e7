//! The genome over a run, on the `generation` timeline: the best individual's genes as bars, a few
//! summary numbers as series (diversity, spread, the best's distance from the mean), and heatmaps
//! of gene by generation (the best's genes, the population's mean and spread), redrawn whole like
//! the fitness figure so that they show on any timeline.

use rerun::datatypes::{TensorBuffer, TensorData};
use rerun::{BarChart, RecordingStream, Scalars, SeriesLines, Tensor, TimeColumn};

use crate::ga::GeneStats;

/// The summary series of `genome/.../summary`.
const SUMMARY_SERIES: [&str; 3] =
    ["diversity (rms distance between genomes)", "mean spread of a gene", "best's distance from the mean"];

/// One run's gene statistics, generation by generation.
#[derive(Default)]
pub struct GenomeHistory {
    /// `genome` or `genome/run_N`.
    pub prefix: String,
    /// Each generation's gene statistics, with its number on the `generation` timeline.
    pub generations: Vec<(i64, GeneStats)>,
    /// How many of `generations` are in the recording's series already.
    sent: usize,
    styled: bool,
}

impl GenomeHistory {
    /// An empty history under `prefix`.
    pub fn new(prefix: String) -> GenomeHistory {
        GenomeHistory { prefix, ..Default::default() }
    }

    /// The generations not yet sent, as columns: the best's genes and the summary series.
    pub fn send_new(&mut self, rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
        let new = &self.generations[self.sent..];
        if new.is_empty() {
            return Ok(());
        }
        let e = |what: &str| format!("{}/{what}", self.prefix);
        if !self.styled {
            rec.log_static(e("summary"), &SeriesLines::new().with_names(SUMMARY_SERIES))?;
            self.styled = true;
        }
        let times = || TimeColumn::new_sequence(super::paths::GENERATION, new.iter().map(|(g, _)| *g));
        rec.send_columns(
            e("best"),
            [times()],
            BarChart::update_fields()
                .with_many_values(
                    new.iter()
                        .map(|(_, s)| rerun::components::TensorData::from(TensorData::from(s.best.clone()))),
                )
                .columns_of_unit_batches()?,
        )?;
        let summary = new.iter().flat_map(|(_, s)| {
            let spread = s.sd.iter().map(|v| f64::from(*v)).sum::<f64>() / s.sd.len().max(1) as f64;
            let from_mean =
                s.best.iter().zip(&s.mean).map(|(b, m)| f64::from(b - m).powi(2)).sum::<f64>().sqrt();
            [s.diversity, spread, from_mean]
        });
        rec.send_columns(
            e("summary"),
            [times()],
            Scalars::new(summary).columns(std::iter::repeat_n(SUMMARY_SERIES.len(), new.len()))?,
        )?;
        self.sent = self.generations.len();
        Ok(())
    }

    /// The heatmaps, static: gene (rows) by generation (columns), every generation so far.
    pub fn log_heatmaps(&self, rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
        let Some((_, first)) = self.generations.first() else { return Ok(()) };
        let (genes, generations) = (first.best.len(), self.generations.len());
        let heatmap = |pick: fn(&GeneStats) -> &[f32]| -> Tensor {
            let mut cells = vec![0.0f32; genes * generations];
            for (g, (_, s)) in self.generations.iter().enumerate() {
                for (i, v) in pick(s).iter().enumerate().take(genes) {
                    cells[i * generations + g] = *v;
                }
            }
            let data =
                TensorData::new(vec![genes as u64, generations as u64], TensorBuffer::F32(cells.into()))
                    .with_dim_names(["gene", "generation"]);
            Tensor::new(data)
        };
        rec.log_static(format!("{}/heatmap/best", self.prefix), &heatmap(|s| &s.best))?;
        rec.log_static(format!("{}/heatmap/mean", self.prefix), &heatmap(|s| &s.mean))?;
        rec.log_static(format!("{}/heatmap/spread", self.prefix), &heatmap(|s| &s.sd))
    }
}
