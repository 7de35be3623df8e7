//! A log of a run on a real robot (`neurogen replay --log`): a CSV of each step's raw IR counts,
//! and optionally the action the robot took and its pose, read and checked line by line; and the
//! run relived through a genome's net, computing each step's decision from the logged readings as
//! the exported controller does, for the debugger.
//!
//! The format (docs/usage.md, "A robot's log"): a header naming the columns, then a line a step.
//! `step` (an integer, each line one more than the last) and `ir0` to `ir7` (the raw counts,
//! 0 to 1023 on a Khepera; more reads as 1) are required; `action` (`forward`, `backward`,
//! `turn_left`, `turn_right`, or 0 to 3; empty where not logged) and the pose `x_mm`, `y_mm`,
//! `heading_deg` (all three, or none; empty where the tracker lost it) are optional. Lines
//! starting with `#` and empty lines are skipped.

use super::life::{StepRecord, Trajectory, highest};
use super::{LifeOutcome, Pose, Sim};
use crate::brain::{Brain, Controller, Genome, Thought};
use crate::error::{InputError, Origin};
use crate::spec::{Action, NUM_SENSORS};

/// The most steps a log holds (about 200 bytes each in the recording).
pub const MAX_LOG_STEPS: usize = 1_000_000;
/// The highest raw count read (a 16-bit reading); counts past 1023 read as 1.
const MAX_COUNT: f64 = 65_535.0;
/// The IR counts' full scale: a count / 1023 is the simulator's activation.
pub const FULL_SCALE_COUNT: f64 = 1023.0;

const IR: [&str; NUM_SENSORS] = ["ir0", "ir1", "ir2", "ir3", "ir4", "ir5", "ir6", "ir7"];
const POSE: [&str; 3] = ["x_mm", "y_mm", "heading_deg"];

/// A robot's run, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLog {
    /// The steps, in order.
    pub rows: Vec<LogRow>,
    /// The log has an `action` column.
    pub has_actions: bool,
    /// The log has a pose.
    pub has_pose: bool,
}

/// One step of a robot's log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRow {
    /// The line it was read from, from 1.
    pub line: usize,
    /// The log's own step number.
    pub step: u64,
    /// The raw IR counts, sensors 0 to 7.
    pub counts: [f64; NUM_SENSORS],
    /// The action the robot took, where logged.
    pub action: Option<Action>,
    /// Where the robot was when it read the sensors, where tracked.
    pub pose: Option<Pose>,
}

/// Where each column is on a line.
struct Columns {
    step: usize,
    ir: [usize; NUM_SENSORS],
    action: Option<usize>,
    pose: Option<[usize; 3]>,
    count: usize,
}

/// The largest log file read (a million steps of eight counts take about 60 MB).
pub const MAX_LOG_BYTES: u64 = 256 << 20;

impl RobotLog {
    /// The log in the file at `path` (a regular file of at most [`MAX_LOG_BYTES`], UTF-8 text).
    pub fn read(path: &std::path::Path) -> Result<RobotLog, InputError> {
        let origin = Origin::from(path);
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        if size > MAX_LOG_BYTES {
            return Err(InputError::Refused {
                file: origin,
                message: format!(
                    "a log of at most {} MB, not {} MB: split it",
                    MAX_LOG_BYTES >> 20,
                    size >> 20
                ),
            });
        }
        let bytes = crate::error::read_bytes(path)?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let bytes = e.as_bytes();
            let line = 1 + bytes[..e.utf8_error().valid_up_to()].iter().filter(|b| **b == b'\n').count();
            InputError::Line {
                file: origin.clone(),
                line,
                message: "not UTF-8 text: save the log as UTF-8".into(),
            }
        })?;
        RobotLog::parse(&text, &origin)
    }

    /// The log in `text`, read from `origin`: every line checked, the first fault refused naming
    /// its line and column.
    pub fn parse(text: &str, origin: &Origin) -> Result<RobotLog, InputError> {
        let line_error =
            |line: usize, message: String| InputError::Line { file: origin.clone(), line, message };
        // A spreadsheet's UTF-8 byte-order mark is not part of the first column's name.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            return Err(line_error(1, "a header naming the columns (step,ir0,...,ir7[,action][,x_mm,y_mm,heading_deg]), then a line a step".into()));
        };
        let columns = Columns::of_header(header).map_err(|m| line_error(header_line, m))?;
        let mut rows: Vec<LogRow> = Vec::new();
        for (line, text) in lines {
            if rows.len() == MAX_LOG_STEPS {
                return Err(line_error(line, format!("at most {MAX_LOG_STEPS} steps in a log: split it")));
            }
            let row = columns.row(line, text).map_err(|m| line_error(line, m))?;
            if let Some(last) = rows.last()
                && row.step != last.step + 1
            {
                return Err(line_error(
                    line,
                    format!(
                        "column `step`: expected step {} (each line one step after the last), not {}",
                        last.step + 1,
                        row.step
                    ),
                ));
            }
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(line_error(header_line, "at least one step after the header".into()));
        }
        Ok(RobotLog { rows, has_actions: columns.action.is_some(), has_pose: columns.pose.is_some() })
    }

    /// The steps (from 0) where the robot's logged action is not the one `decided` numbers.
    pub fn differences(&self, decided: &[usize]) -> Vec<usize> {
        self.rows
            .iter()
            .zip(decided)
            .enumerate()
            .filter(|(_, (r, d))| r.action.is_some_and(|a| a.index() != **d))
            .map(|(k, _)| k)
            .collect()
    }
}

/// A raw count as the simulator's activation: count / 1023, at most 1, rounded once to float
/// (for an integer count, what the exported C's float division gives).
pub fn activation_of_count(count: f64) -> f32 {
    (count / FULL_SCALE_COUNT).min(1.0) as f32
}

/// A column's cell as a number, or what it should be.
fn number(cell: &str, column: &str, k: usize) -> Result<f64, String> {
    cell.parse::<f64>().ok().filter(|v| v.is_finite() && (v.abs() as f32).is_finite()).ok_or_else(|| {
        format!("column `{column}` ({}): expected a finite number, not `{}`", k + 1, shown(cell))
    })
}

/// A cell or a name as an error quotes it: control and invisible characters escaped, at most 40
/// characters (a log's text is the user's, not the terminal's).
fn shown(text: &str) -> String {
    let mut s: String = text.chars().take(40).flat_map(char::escape_debug).collect();
    if text.chars().count() > 40 {
        s.push_str("...");
    }
    s
}

impl Columns {
    fn of_header(header: &str) -> Result<Columns, String> {
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let find = |name: &str| names.iter().position(|n| *n == name);
        let known = ["step", "action"].into_iter().chain(IR).chain(POSE).collect::<Vec<_>>();
        for (k, n) in names.iter().enumerate() {
            if !known.contains(n) {
                return Err(format!(
                    "column {} of the header: `{}` is not a column of a robot log (step, ir0 to ir7, action, x_mm, y_mm, heading_deg)",
                    k + 1,
                    shown(n)
                ));
            }
            if names[..k].contains(n) {
                return Err(format!("column {}: `{}` twice in the header", k + 1, shown(n)));
            }
        }
        let required = |name: &str| {
            find(name).ok_or_else(|| {
                format!("the header has no `{name}` column: a robot log has step and ir0 to ir7")
            })
        };
        let mut ir = [0; NUM_SENSORS];
        for (slot, name) in ir.iter_mut().zip(IR) {
            *slot = required(name)?;
        }
        let pose = match POSE.map(find) {
            [Some(x), Some(y), Some(h)] => Some([x, y, h]),
            [None, None, None] => None,
            _ => {
                return Err(
                    "the header has some of x_mm, y_mm, heading_deg: a pose is all three or none".into()
                );
            }
        };
        Ok(Columns { step: required("step")?, ir, action: find("action"), pose, count: names.len() })
    }

    fn row(&self, line: usize, text: &str) -> Result<LogRow, String> {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        if cells.len() != self.count {
            return Err(format!("{} fields, the header has {}", cells.len(), self.count));
        }
        let step_cell = cells[self.step];
        let step = step_cell.parse::<u64>().ok().filter(|s| *s < u64::MAX).ok_or_else(|| {
            format!("column `step` ({}): expected a whole number, not `{step_cell}`", self.step + 1)
        })?;
        let mut counts = [0.0; NUM_SENSORS];
        for ((count, name), &k) in counts.iter_mut().zip(IR).zip(&self.ir) {
            let v = number(cells[k], name, k)?;
            if !(0.0..=MAX_COUNT).contains(&v) {
                return Err(format!(
                    "column `{name}` ({}): expected a raw count from 0 to {MAX_COUNT} (0 to 1023 on a Khepera), not {v}",
                    k + 1
                ));
            }
            *count = v;
        }
        let action = match self.action {
            Some(k) if !cells[k].is_empty() => Some(action_of(cells[k]).ok_or_else(|| {
                format!(
                    "column `action` ({}): expected forward, backward, turn_left, turn_right or 0 to 3, not `{}`",
                    k + 1,
                    shown(cells[k])
                )
            })?),
            _ => None,
        };
        let pose = match self.pose {
            Some(at) if at.iter().all(|k| cells[*k].is_empty()) => None,
            Some([x, y, h]) => Some(Pose {
                x_mm: number(cells[x], POSE[0], x)? as f32,
                y_mm: number(cells[y], POSE[1], y)? as f32,
                heading_rad: (number(cells[h], POSE[2], h)? as f32).to_radians(),
            }),
            None => None,
        };
        Ok(LogRow { line, step, counts, action, pose })
    }
}

/// An action as a log names it: its name with `_` or a space, in any case, or its number.
fn action_of(cell: &str) -> Option<Action> {
    let words = cell.replace('_', " ").to_ascii_lowercase();
    Action::ALL.into_iter().find(|a| a.name() == words || a.index().to_string() == cell)
}

impl Sim {
    /// A robot's run relived through `genome`'s net: each step's inputs from the logged counts
    /// (scaled, the frozen sensors 0), the net's decision (the step's `decision`), the pose logged
    /// (or, without one, dead reckoning from the start or the last logged pose by the action
    /// taken, walls ignored), and the paper's score of the action taken (the logged one, else the
    /// decided one). The timeline's step k is the log's k-th step.
    pub fn relive_log(&self, genome: &Genome, log: &RobotLog) -> Trajectory {
        let k = &self.khepera;
        let mut brain = Controller::new(genome, &k.controller, &k.sensors.used);
        let mut mask = [0.0f32; NUM_SENSORS];
        for &i in &k.sensors.used {
            mask[i] = 1.0;
        }
        let arena = &self.environment.arena;
        let centre = Pose { x_mm: arena.width_mm / 2.0, y_mm: arena.height_mm / 2.0, heading_rad: 0.0 };
        let start = log.rows.first().and_then(|r| r.pose).unwrap_or(centre);
        let (mut pose, mut sum) = (start, 0.0f64);
        let mut steps = Vec::with_capacity(log.rows.len());
        for (n, row) in log.rows.iter().enumerate() {
            let pose_before = row.pose.unwrap_or(pose);
            let sensed = row.counts.map(activation_of_count);
            let mut inputs = sensed;
            for (v, m) in inputs.iter_mut().zip(&mask) {
                *v *= m;
            }
            let mut thought = Thought::default();
            let any = inputs.iter().any(|v| v.to_bits() != 0);
            let decision = brain.think(&inputs, any, &mut thought);
            // The robot drove by the action it took: it moved and scored by that.
            let mut taken = decision;
            if let Some(a) = row.action.filter(|a| *a != decision.action) {
                taken.action = a;
                taken.wheels = None;
            }
            let after = match log.rows.get(n + 1).and_then(|r| r.pose) {
                Some(p) => p,
                None => self.dead_reckoned(&pose_before, &taken),
            };
            let nearest_reading = highest(&inputs);
            let speed = match taken.wheels {
                Some(w) => self.wheel_score(w),
                None => self.speed_score(taken.action),
            };
            let increment = speed * (1.0 - nearest_reading);
            sum += f64::from(increment);
            steps.push(StepRecord {
                step: n + 1,
                pose_before,
                pose: after,
                inputs,
                sensed,
                decision,
                blocked: false,
                increment,
                cumulative: sum,
                kill: None,
                light: [0.0; NUM_SENSORS],
                floor: 0.0,
                battery: None,
                movers: Vec::new(),
                thought,
            });
            pose = after;
        }
        let lived = steps.len();
        Trajectory {
            start,
            outcome: LifeOutcome {
                fitness: sum / lived.max(1) as f64,
                steps_lived: lived,
                kill: None,
                collisions: 0,
                charges: 0,
                tally: None,
            },
            steps,
            life_steps: lived,
            weights: Vec::new(),
            robot: k.robot.clone(),
        }
    }

    /// Where `decision` moves a body at `p` in a step, walls ignored.
    fn dead_reckoned(&self, p: &Pose, decision: &crate::brain::Decision) -> Pose {
        let sin_cos = p.heading_rad.sin_cos();
        match decision.wheels {
            Some([left, right]) => {
                let r = &self.khepera.robot;
                let v = r.v_max_mm_per_s;
                super::robot::Motion::arc(left * v, right * v, r.wheel_base_mm, r.step_secs)
                    .apply_with(p, sin_cos)
            }
            None => self.motions[decision.action.index()].apply_with(p, sin_cos),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<RobotLog, InputError> {
        RobotLog::parse(text, &Origin::from(std::path::Path::new("run.csv")))
    }

    #[test]
    fn a_log_is_read_by_its_header_in_any_order() {
        let log = parse(
            "\u{feff}# a run\r\nir7,ir6,ir5,ir4,ir3,ir2,ir1,ir0,step,action\n0,0,0,0,0,0,0,1023,5,Turn_Left\n0,0,0,0,0,0,0,12.5,6,\n",
        )
        .unwrap();
        assert_eq!(log.rows.len(), 2);
        assert_eq!(log.rows[0].counts[0], 1023.0);
        assert_eq!(log.rows[0].action, Some(Action::TurnLeft));
        assert_eq!((log.rows[1].line, log.rows[1].step, log.rows[1].action), (4, 6, None));
        assert!(log.has_actions && !log.has_pose);
        assert_eq!(activation_of_count(2000.0), 1.0);
        assert_eq!(activation_of_count(511.5), 0.5);
    }

    #[test]
    fn every_fault_names_its_line_and_column() {
        let header = "step,ir0,ir1,ir2,ir3,ir4,ir5,ir6,ir7,action,x_mm,y_mm,heading_deg\n";
        let cases = [
            ("step,ir0\n1,0\n", "line 1", "no `ir1`"),
            ("step,ir0,ir1,ir2,ir3,ir4,ir5,ir6,ir7,speed\n", "line 1", "`speed` is not a column"),
            ("step,ir0,ir1,ir2,ir3,ir4,ir5,ir6,ir7,x_mm\n", "line 1", "all three or none"),
            (
                &format!("{header}1,0,0,0,0,0,0,0,0,forward,1,2,3\n3,0,0,0,0,0,0,0,0,,1,2,3\n"),
                "line 3",
                "expected step 2",
            ),
            (&format!("{header}1,0,0,0,x,0,0,0,0,,,,\n"), "line 2", "column `ir3` (5)"),
            (&format!("{header}1,0,0,0,0,0,0,0,-4,,,,\n"), "line 2", "column `ir7` (9)"),
            (&format!("{header}1,0,0,0,0,0,0,0,0,left,,,\n"), "line 2", "column `action` (10)"),
            (&format!("{header}1,0,0,0,0,0,0,0,0,,1,,\n"), "line 2", "column `y_mm` (12)"),
            (&format!("{header}1,0,0,0,0,0,0,0,0\n"), "line 2", "9 fields, the header has 13"),
            (
                &format!("{header}1,0,0,0,0,0,0,0,0,,1e300,2,3\n"),
                "line 2",
                "column `x_mm` (11): expected a finite number",
            ),
            (&format!("{header}1,0,0,0,0,0,0,0,0,\u{1b}[2J,,,\n"), "line 2", "not `\\u{1b}[2J`"),
            (header, "line 1", "at least one step"),
            ("", "line 1", "a header"),
        ];
        for (text, line, says) in cases {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.contains(line) && e.contains(says) && e.starts_with("run.csv"), "{text:?}: {e}");
        }
    }
}
