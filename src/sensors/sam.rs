//! The Evorobot* sample format (`.sam`): a strict reader and a writer.
//!
//! Header `nsensors nangles ndistances initdist interval`, then for each distance a line `TURN k`
//! and `nangles` lines of `nsensors` integers 0..1023, then `END`.

use std::fmt::Write as _;

use crate::error::InputError;

/// A sampled activation matrix, raw values 0..=1023, indexed `[distance][angle][sensor]` with the
/// file's own (clockwise) angle order.
#[derive(Debug, Clone, PartialEq)]
pub struct SamTable {
    /// The number of sensors a row holds.
    pub nsensors: usize,
    /// The number of angle rows per distance.
    pub nangles: usize,
    /// The number of distances (`TURN` blocks).
    pub ndistances: usize,
    /// The first sampled gap between the body and the object.
    pub init_dist_mm: f32,
    /// The gap between two sampled distances.
    pub interval_mm: f32,
    /// The raw values, `(distance * nangles + angle) * nsensors + sensor`.
    pub raw: Vec<u16>,
    /// Tolerated defects, each naming its line: a `TURN` block labelled with another number than
    /// its position (the real `light.sam` has two `TURN 11`). Blocks are read by position.
    pub warnings: Vec<String>,
}

/// The largest raw activation: 1023 reads as 1.
pub const RAW_MAX: u16 = 1023;
const MAX_DIM: usize = 100_000;
const MAX_CELLS: usize = 50_000_000;

impl SamTable {
    /// The raw value of `sensor` at `distance` and file angle row `angle`.
    pub fn get(&self, distance: usize, angle: usize, sensor: usize) -> u16 {
        self.raw[(distance * self.nangles + angle) * self.nsensors + sensor]
    }

    /// Reads a `.sam` text strictly; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, InputError> {
        let mut lines = Lines { lines: text.lines().enumerate(), origin, count: text.lines().count() };
        let (n, header) = lines
            .next_nonempty(&|| "the header `nsensors nangles ndistances initdist interval`".to_string())?;
        let h = Header::parse(n, header, origin)?;
        let mut raw = Vec::with_capacity(h.cells);
        let mut warnings = Vec::new();
        for k in 0..h.ndistances {
            let (n, turn) = lines.next_nonempty(&|| format!("`TURN {k}`"))?;
            let parts: Vec<&str> = turn.split_whitespace().collect();
            let label = match parts[..] {
                ["TURN", label] => label.parse::<usize>().ok(),
                _ => None,
            };
            match label {
                Some(label) if label == k => {}
                Some(label) => warnings.push(format!(
                    "{origin}, line {n}: block {k} is labelled `TURN {label}`; read as TURN {k} by its position"
                )),
                None => return Err(line_error(origin, n, format!("found `{turn}`: expected `TURN {k}`"))),
            }
            for a in 0..h.nangles {
                let (n, row) = lines.next_nonempty(&|| format!("angle row {a} of TURN {k}"))?;
                read_row(row, n, origin, (k, a), h.nsensors, &mut raw)?;
            }
        }
        let (n, end) = lines.next_nonempty(&|| "`END`".to_string())?;
        if end != "END" {
            let message = format!("found `{end}`: expected `END` after {} TURN blocks", h.ndistances);
            return Err(line_error(origin, n, message));
        }
        if let Ok((n, extra)) = lines.next_nonempty(&String::new) {
            return Err(line_error(
                origin,
                n,
                format!("found `{extra}` after `END`: expected the end of the file"),
            ));
        }
        let Header { nsensors, nangles, ndistances, init_dist_mm, interval_mm, .. } = h;
        Ok(SamTable { nsensors, nangles, ndistances, init_dist_mm, interval_mm, raw, warnings })
    }

    /// The table in the `.sam` format.
    pub fn to_sam_string(&self) -> String {
        let mut s = String::with_capacity(self.raw.len() * 5 + 64);
        let _ = writeln!(
            s,
            "{} {} {} {} {}",
            self.nsensors, self.nangles, self.ndistances, self.init_dist_mm, self.interval_mm
        );
        for k in 0..self.ndistances {
            let _ = writeln!(s, "TURN {k}");
            for a in 0..self.nangles {
                for i in 0..self.nsensors {
                    let _ = write!(s, "{} ", self.get(k, a, i));
                }
                s.push('\n');
            }
        }
        s.push_str("END\n");
        s
    }
}

fn line_error(origin: &str, line: usize, message: String) -> InputError {
    InputError::Line { file: origin.into(), line, message }
}

/// A `.sam` file's lines, numbered from 1 and trimmed, read past the empty ones.
struct Lines<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    origin: &'a str,
    count: usize,
}

impl<'a> Lines<'a> {
    /// The next line with something on it; what was expected is put into words only when it is
    /// missing (a table has thousands of rows, and every process reads the built-in ones).
    fn next_nonempty(&mut self, what: &dyn Fn() -> String) -> Result<(usize, &'a str), InputError> {
        for (i, l) in self.lines.by_ref() {
            let l = l.trim();
            if !l.is_empty() {
                return Ok((i + 1, l));
            }
        }
        Err(line_error(self.origin, self.count, format!("file ends early: expected {}", what())))
    }
}

/// A `.sam` file's header: `nsensors nangles ndistances initdist interval`.
struct Header {
    nsensors: usize,
    nangles: usize,
    ndistances: usize,
    init_dist_mm: f32,
    interval_mm: f32,
    /// The values the table holds.
    cells: usize,
}

impl Header {
    fn parse(n: usize, header: &str, origin: &str) -> Result<Header, InputError> {
        let err = |message: String| line_error(origin, n, message);
        let fields: Vec<&str> = header.split_whitespace().collect();
        if fields.len() != 5 {
            return Err(err(format!(
                "header has {} fields: expected 5, `nsensors nangles ndistances initdist interval`",
                fields.len()
            )));
        }
        let int = |s: &str, name: &str| -> Result<usize, InputError> {
            s.parse::<usize>()
                .ok()
                .filter(|v| (1..=MAX_DIM).contains(v))
                .ok_or_else(|| err(format!("header field {name} is `{s}`: expected an integer 1..{MAX_DIM}")))
        };
        let num = |s: &str, name: &str, positive: bool| -> Result<f32, InputError> {
            s.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite() && *v >= 0.0 && (!positive || *v > 0.0) && *v <= 1.0e6)
                .ok_or_else(|| {
                    let want = if positive {
                        "a finite number of mm above 0"
                    } else {
                        "a finite number of mm, 0 or more"
                    };
                    err(format!("header field {name} is `{s}`: expected {want}"))
                })
        };
        let (nsensors, nangles, ndistances) =
            (int(fields[0], "nsensors")?, int(fields[1], "nangles")?, int(fields[2], "ndistances")?);
        let cells = nsensors
            .checked_mul(nangles)
            .and_then(|c| c.checked_mul(ndistances))
            .filter(|c| *c <= MAX_CELLS)
            .ok_or_else(|| {
                err(format!("a table of {nsensors}x{nangles}x{ndistances} values is too large"))
            })?;
        Ok(Header {
            nsensors,
            nangles,
            ndistances,
            init_dist_mm: num(fields[3], "initdist", false)?,
            interval_mm: num(fields[4], "interval", true)?,
            cells,
        })
    }
}

/// An angle row of block `k` (`at` = (k, angle)), line `n`: `nsensors` values 0..RAW_MAX, onto `raw`.
fn read_row(
    row: &str,
    n: usize,
    origin: &str,
    (k, a): (usize, usize),
    nsensors: usize,
    raw: &mut Vec<u16>,
) -> Result<(), InputError> {
    let before = raw.len();
    for v in row.split_ascii_whitespace() {
        let value = v.parse::<u16>().ok().filter(|v| *v <= RAW_MAX).ok_or_else(|| {
            line_error(
                origin,
                n,
                format!("value `{v}` in TURN {k}, angle row {a}: expected an integer 0..{RAW_MAX}"),
            )
        })?;
        raw.push(value);
    }
    if raw.len() - before != nsensors {
        let message = format!(
            "TURN {k}, angle row {a} has {} values: expected {nsensors} (one per sensor)",
            raw.len() - before
        );
        return Err(line_error(origin, n, message));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> SamTable {
        SamTable {
            nsensors: 2,
            nangles: 3,
            ndistances: 2,
            init_dist_mm: 5.0,
            interval_mm: 2.0,
            raw: vec![0, 1, 2, 3, 4, 5, 1023, 7, 8, 9, 10, 11],
            warnings: Vec::new(),
        }
    }

    #[test]
    fn writer_output_reads_back_identically() {
        let t = tiny();
        assert_eq!(SamTable::parse(&t.to_sam_string(), "t.sam").unwrap(), t);
    }

    #[test]
    fn a_mislabelled_turn_block_is_read_by_position_with_a_warning() {
        let t = tiny();
        let text = t.to_sam_string().replacen("TURN 1", "TURN 0", 1);
        let read = SamTable::parse(&text, "t.sam").unwrap();
        assert_eq!(read.raw, t.raw);
        assert_eq!(read.warnings.len(), 1);
        assert!(
            read.warnings[0].contains("line 6") && read.warnings[0].contains("TURN 0"),
            "{:?}",
            read.warnings
        );
    }

    #[test]
    fn reader_names_the_line_of_each_fault() {
        let good = tiny().to_sam_string();
        let cases = [
            (good.replacen("2 3 2 5 2", "2 3 2 5", 1), "line 1", "expected 5"),
            (good.replacen("TURN 1", "TURN x", 1), "line 6", "expected `TURN 1`"),
            (good.replacen("TURN 1", "TURNS 1", 1), "line 6", "expected `TURN 1`"),
            (good.replacen("1023 7", "1024 7", 1), "line 7", "0..1023"),
            (good.replacen("4 5 \n", "4 \n", 1), "line 5", "expected 2"),
            (good.replacen("END\n", "", 1), "", "expected `END`"),
            (good.replacen("END\n", "END\n1 2\n", 1), "line 11", "after `END`"),
            (good.replacen("0 1 \n", "0 x \n", 1), "line 3", "`x`"),
            (good.replacen("2 3 2 5 2", "2 3 2 5 0", 1), "line 1", "interval"),
        ];
        for (text, line, what) in cases {
            let e = SamTable::parse(&text, "t.sam").unwrap_err().to_string();
            assert!(e.contains("t.sam") && e.contains(line) && e.contains(what), "{e}");
        }
    }
}
