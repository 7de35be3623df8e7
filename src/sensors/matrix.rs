//! Activation matrices ready for lookup: normalised to [0, 1], angles re-indexed counter-clockwise.

use std::path::Path;

use super::sam::{RAW_MAX, SamTable};
use crate::error::InputError;
use crate::spec::{AngleIndex, DistanceLookup, NUM_SENSORS, TableKind};

/// One activation matrix: rows of 8 activations, `[distance][ccw angle bin]`.
#[derive(Debug, Clone)]
pub struct ActivationMatrix {
    /// The number of angle bins in a turn.
    pub nangles: usize,
    /// The number of sampled distances.
    pub ndistances: usize,
    /// The first sampled gap between the body and the object.
    pub init_dist_mm: f32,
    /// The gap between two sampled distances.
    pub interval_mm: f32,
    rows: Vec<[f32; NUM_SENSORS]>,
    bins_per_radian: f32,
    /// Gap beyond which nothing is sensed.
    pub range_mm: f32,
    lookup: DistanceLookup,
}

const ZERO_ROW: [f32; NUM_SENSORS] = [0.0; NUM_SENSORS];

impl ActivationMatrix {
    /// The matrix of a parsed table whose angle index runs in `order`, read by `lookup`; refused
    /// unless it has 8 sensors.
    pub fn from_sam(
        t: &SamTable,
        order: AngleIndex,
        lookup: DistanceLookup,
        origin: &str,
    ) -> Result<Self, InputError> {
        if t.nsensors != NUM_SENSORS {
            return Err(InputError::Line {
                file: origin.into(),
                line: 1,
                message: format!(
                    "header gives {} sensors: expected {NUM_SENSORS}, one per Khepera sensor",
                    t.nsensors
                ),
            });
        }
        let mut rows = Vec::with_capacity(t.ndistances * t.nangles);
        for k in 0..t.ndistances {
            for a in 0..t.nangles {
                let file_a = match order {
                    AngleIndex::Clockwise => t.nangles - 1 - a,
                    AngleIndex::CounterClockwise => a,
                };
                let mut row = ZERO_ROW;
                for (s, v) in row.iter_mut().enumerate() {
                    *v = f32::from(t.get(k, file_a, s)) / f32::from(RAW_MAX);
                }
                rows.push(row);
            }
        }
        let last = t.init_dist_mm + (t.ndistances - 1) as f32 * t.interval_mm;
        let range_mm = match lookup {
            DistanceLookup::Nearest => last + 0.5 * t.interval_mm,
            DistanceLookup::Linear => last + t.interval_mm,
        };
        Ok(Self {
            nangles: t.nangles,
            ndistances: t.ndistances,
            init_dist_mm: t.init_dist_mm,
            interval_mm: t.interval_mm,
            rows,
            bins_per_radian: t.nangles as f32 / std::f32::consts::TAU,
            range_mm,
            lookup,
        })
    }

    /// Reads a `.sam` file into a matrix (its tolerated defects printed as warnings).
    pub fn load(path: &Path, order: AngleIndex, lookup: DistanceLookup) -> Result<Self, InputError> {
        let origin = path.display().to_string();
        let text = crate::error::read_text(path)?;
        let table = SamTable::parse(&text, &origin)?;
        for w in &table.warnings {
            eprintln!("neurogen: warning: {w}");
        }
        Self::from_sam(&table, order, lookup, &origin)
    }

    /// The ccw angle bin of a relative angle in radians (any range).
    #[inline(always)]
    pub fn angle_bin(&self, angle_rad: f32) -> usize {
        let b = floor_i64(angle_rad * self.bins_per_radian);
        let n = self.nangles as i64;
        // Relative angles lie within one turn either way: two comparisons instead of a division.
        let b = if b < 0 {
            b + n
        } else if b >= n {
            b - n
        } else {
            b
        };
        if (0..n).contains(&b) { b as usize } else { b.rem_euclid(n) as usize }
    }

    /// The 8 activations at sampled distance `distance` and ccw angle bin `angle_bin`.
    #[inline]
    pub fn row(&self, distance: usize, angle_bin: usize) -> &[f32; NUM_SENSORS] {
        &self.rows[distance * self.nangles + angle_bin]
    }

    /// Adds this object's row for (gap, angle) into `acc`; false when the object is out of range.
    #[inline]
    pub fn accumulate(&self, gap_mm: f32, angle_rad: f32, acc: &mut [f32; NUM_SENSORS]) -> bool {
        self.accumulate_with(gap_mm, || angle_rad, acc)
    }

    /// As `accumulate`, with the angle computed only when the object is in range.
    #[inline(always)]
    pub fn accumulate_with(
        &self,
        gap_mm: f32,
        angle_rad: impl FnOnce() -> f32,
        acc: &mut [f32; NUM_SENSORS],
    ) -> bool {
        if gap_mm >= self.range_mm {
            return false;
        }
        let a = self.angle_bin(angle_rad());
        let x = ((gap_mm - self.init_dist_mm) / self.interval_mm).max(0.0);
        match self.lookup {
            DistanceLookup::Nearest => {
                // x >= 0 (or NaN, which `max` made 0): a 32-bit conversion saturates to the same
                // clamped row as a 64-bit one would, in fewer instructions.
                let k = ((x + 0.5) as u32 as usize).min(self.ndistances - 1);
                let row = self.row(k, a);
                for s in 0..NUM_SENSORS {
                    acc[s] += row[s];
                }
            }
            DistanceLookup::Linear => {
                let k = x as usize;
                let t = x - k as f32;
                let lo = self.row(k.min(self.ndistances - 1), a);
                let hi = if k + 1 < self.ndistances { self.row(k + 1, a) } else { &ZERO_ROW };
                for s in 0..NUM_SENSORS {
                    acc[s] += lo[s] + t * (hi[s] - lo[s]);
                }
            }
        }
        true
    }
}

/// The embedded tables, parsed once per process (a reproduction builds a simulator per run).
fn builtin_table(name: &str, text: &'static str) -> Result<SamTable, InputError> {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static PARSED: OnceLock<Mutex<HashMap<String, SamTable>>> = OnceLock::new();
    let cache = PARSED.get_or_init(|| Mutex::new(HashMap::new()));
    let mut cache = cache.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(t) = cache.get(name) {
        return Ok(t.clone());
    }
    let t = SamTable::parse(text, &format!("<builtin {name}.sam>"))?;
    cache.insert(name.to_string(), t.clone());
    Ok(t)
}

/// `v.floor() as i64`, without a libm call.
#[inline]
fn floor_i64(v: f32) -> i64 {
    let t = v as i64;
    if (t as f32) > v { t - 1 } else { t }
}

/// The four tables the simulator senses through.
#[derive(Debug, Clone)]
pub struct SensorTables {
    /// Walls.
    pub wall: ActivationMatrix,
    /// Large cylinders.
    pub round: ActivationMatrix,
    /// Small cylinders.
    pub small: ActivationMatrix,
    /// The lamp (the ambient light sensors, modular mode).
    pub light: ActivationMatrix,
}

/// The project's own tables (`assets/sensors`), embedded: `(name, .sam text)`.
pub const BUILTIN_TABLES: [(&str, &str); 4] = [
    ("wall", include_str!("../../assets/sensors/wall.sam")),
    ("round", include_str!("../../assets/sensors/round.sam")),
    ("small", include_str!("../../assets/sensors/small.sam")),
    ("light", include_str!("../../assets/sensors/light.sam")),
];

impl SensorTables {
    /// The embedded tables (Evorobot*'s clockwise angle order), read by `lookup`.
    pub fn builtin(lookup: DistanceLookup) -> Result<Self, InputError> {
        let get = |name: &str| -> Result<ActivationMatrix, InputError> {
            let (_, text) = BUILTIN_TABLES.iter().find(|(n, _)| *n == name).ok_or_else(|| {
                InputError::Syntax { file: format!("<builtin {name}.sam>").into(), message: "missing".into() }
            })?;
            let origin = format!("<builtin {name}.sam>");
            // The project's own tables are written in the Evorobot* (clockwise) order too.
            ActivationMatrix::from_sam(&builtin_table(name, text)?, AngleIndex::Clockwise, lookup, &origin)
        };
        Ok(Self { wall: get("wall")?, round: get("round")?, small: get("small")?, light: get("light")? })
    }

    /// `wall.sam`, `round.sam`, `small.sam` and `light.sam` from a folder.
    pub fn from_dir(dir: &Path, order: AngleIndex, lookup: DistanceLookup) -> Result<Self, InputError> {
        let get = |name: &str| ActivationMatrix::load(&dir.join(format!("{name}.sam")), order, lookup);
        Ok(Self { wall: get("wall")?, round: get("round")?, small: get("small")?, light: get("light")? })
    }

    /// The IR table of objects of `kind`.
    pub fn ir(&self, kind: TableKind) -> &ActivationMatrix {
        match kind {
            TableKind::Wall => &self.wall,
            TableKind::Round => &self.round,
            TableKind::Small => &self.small,
        }
    }

    /// The largest gap any IR table senses.
    pub fn ir_range_mm(&self) -> f32 {
        self.wall.range_mm.max(self.round.range_mm).max(self.small.range_mm)
    }
}
