//! What `evolve` leaves in its output folder: resolved settings, per-generation statistics, the best
//! genome. Every file is written whole or not at all (write to a temporary name, then rename).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use crate::brain::{GENOME_LEN, Genome};
use crate::ga::{Champion, GenerationStats};

pub const SETTINGS_FILE: &str = "settings.toml";
pub const STATS_FILE: &str = "stats.csv";
pub const BEST_FILE: &str = "best.json";

/// Writes `bytes` to `path` atomically: a reader sees the old file or the new one, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| {
        let _ = std::fs::remove_file(&tmp);
        format!(
            "cannot move {} into place as {}",
            tmp.display(),
            path.display()
        )
    })
}

pub fn stats_csv(history: &[GenerationStats]) -> String {
    let mut s = String::from(
        "generation,best,mean,worst,best_steps,best_kill,best_collisions,best_start_x_mm,best_start_y_mm,best_start_heading_rad",
    );
    for i in 0..GENOME_LEN {
        let _ = write!(s, ",g{i}");
    }
    s.push('\n');
    for g in history {
        let b = &g.best_individual;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            g.generation,
            g.best,
            g.mean,
            g.worst,
            b.outcome.steps_lived,
            b.outcome.kill.map_or("", |k| k.name()),
            b.outcome.collisions,
            b.start.x_mm,
            b.start.y_mm,
            b.start.heading_rad
        );
        for v in b.genome.0 {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

/// A genome file: what `best.json` holds and `replay --genome` reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenomeFile {
    /// `w[j][i]` at `j * 8 + i`, then `b_0`, `b_1`.
    pub genes: Vec<f32>,
    #[serde(default)]
    pub generation: Option<usize>,
    #[serde(default)]
    pub fitness: Option<f64>,
    #[serde(default)]
    pub experiment: Option<String>,
    /// Mean fitness over the final test lives, when this is a run's final best.
    #[serde(default)]
    pub test_mean_fitness: Option<f64>,
    #[serde(default)]
    pub test_kills: Option<usize>,
}

impl GenomeFile {
    pub fn genome(&self, origin: &str) -> Result<Genome, crate::error::InputError> {
        let field = |expected: String| crate::error::InputError::Field {
            file: origin.into(),
            field: "genes".into(),
            expected,
        };
        let genes: [f32; GENOME_LEN] = self.genes.clone().try_into().map_err(|g: Vec<f32>| {
            field(format!(
                "{GENOME_LEN} numbers (16 weights, 2 biases), not {}",
                g.len()
            ))
        })?;
        if let Some(i) = genes.iter().position(|v| !v.is_finite()) {
            return Err(field(format!("finite numbers: gene {i} is not")));
        }
        Ok(Genome(genes))
    }
}

pub fn best_json(champion: &Champion, generation: usize, experiment: &str) -> String {
    let file = GenomeFile {
        genes: champion.individual.genome.0.to_vec(),
        generation: Some(generation),
        fitness: Some(champion.individual.outcome.fitness),
        experiment: Some(experiment.to_string()),
        test_mean_fitness: Some(champion.test_mean_fitness),
        test_kills: Some(champion.test_kills),
    };
    serde_json::to_string_pretty(&file).unwrap_or_default() + "\n"
}

pub struct RunFolder {
    pub dir: PathBuf,
}

impl RunFolder {
    pub fn create(dir: &Path) -> anyhow::Result<RunFolder> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        Ok(RunFolder {
            dir: dir.to_path_buf(),
        })
    }

    pub fn write(&self, name: &str, text: &str) -> anyhow::Result<()> {
        write_atomic(&self.dir.join(name), text.as_bytes())
    }
}
