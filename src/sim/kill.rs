//! The paper's kill rule: a life that spins, stands still or oscillates between two cells for a
//! window of steps is ended ("these types of individuals are killed").

use serde::{Deserialize, Serialize};

use crate::spec::{KillSettings, OneCellRule};

/// Why a life was ended early.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KillCause {
    /// One cell for the whole window, turning (every step, under the `pure` one-cell rule).
    Spinning,
    /// One cell for the whole window without turning (e.g. pushing a wall).
    Stuck,
    /// Two cells for the whole window, going back and forth between them.
    Oscillating,
    /// Modular mode: the battery ran out.
    BatteryEmpty,
}

impl KillCause {
    /// Every cause, in the order above.
    pub const ALL: [KillCause; 4] =
        [KillCause::Spinning, KillCause::Stuck, KillCause::Oscillating, KillCause::BatteryEmpty];

    /// The cause `name` names.
    pub fn from_name(name: &str) -> Option<KillCause> {
        KillCause::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The cause as files and logs name it: `spinning`, `stuck`, `oscillating`, `battery empty`.
    pub fn name(self) -> &'static str {
        match self {
            KillCause::Spinning => "spinning",
            KillCause::Stuck => "stuck",
            KillCause::Oscillating => "oscillating",
            KillCause::BatteryEmpty => "battery empty",
        }
    }
}

/// A cell's two indices as one comparable word.
#[inline]
fn cell_key(x: i32, y: i32) -> u64 {
    (u64::from(x as u32) << 32) | u64::from(y as u32)
}

/// The kill grid's cell of a coordinate: `floor(v / cell)`. `SSE41`: compiled for a CPU that
/// rounds in one instruction (the caller has SSE4.1 enabled); else without a libm call, by
/// truncation and a correction: the same integer either way.
#[inline(always)]
fn cell_index<const SSE41: bool>(v: f32, cell: f32) -> i32 {
    let q = v / cell;
    if SSE41 {
        return q.floor() as i32;
    }
    let t = q as i32;
    if (t as f32) > q { t - 1 } else { t }
}

/// The kill rule's memory of the last `window_steps` steps, kept so that a step costs the same few
/// instructions whatever the window's length: per-step flags (turned; left the previous step's
/// cell), and the streak of steps spent in the last two cells.
#[derive(Debug, Clone)]
pub(super) struct KillWindow {
    len: usize,
    /// Steps pushed since the window was last emptied, at most `len`: it is full at `len`.
    filled: usize,
    flags: StepFlags,
    /// The last two distinct cells visited, `cur` the latest (both the first cell until a second).
    cur: u64,
    prev: u64,
    /// The length of the run of `cur` at the end.
    cur_run: usize,
    /// How many of the latest steps lie in `cur` or `prev`; 0 before the first step.
    streak: usize,
}

/// The window's per-step flags.
#[derive(Debug, Clone)]
enum StepFlags {
    /// A window of at most 64 steps (the paper's is 10): one bit a step, bit 0 the latest and bit
    /// `len - 1` the oldest, so a push is two shifts and a count is one `popcnt`.
    Bits { turned: u64, switched: u64, mask: u64 },
    /// A longer window: a ring with running counts. `head` is the slot the next step writes (once
    /// full, the oldest step's); `switches` counts the oldest step's switch too.
    Ring { flags: Vec<u8>, head: usize, turns: usize, switches: usize },
}

const TURNED: u8 = 1;
const SWITCHED: u8 = 2;

impl KillWindow {
    pub(super) fn new(window_steps: usize) -> KillWindow {
        let len = window_steps.max(1);
        let flags = if len <= 64 {
            StepFlags::Bits { turned: 0, switched: 0, mask: u64::MAX >> (64 - len) }
        } else {
            StepFlags::Ring { flags: vec![0; len], head: 0, turns: 0, switches: 0 }
        };
        KillWindow { len, filled: 0, flags, cur: 0, prev: 0, cur_run: 0, streak: 0 }
    }

    /// The window rule after a step that ended at `(x_mm, y_mm)`, turning or not: the cells
    /// occupied after each of the last `window_steps` steps. Only a full window spent in at most
    /// two cells can kill.
    #[inline(always)]
    pub(super) fn judge<const SSE41: bool>(
        &mut self,
        k: &KillSettings,
        x_mm: f32,
        y_mm: f32,
        turned: bool,
    ) -> Option<KillCause> {
        let cell =
            cell_key(cell_index::<SSE41>(x_mm, k.cell_size_mm), cell_index::<SSE41>(y_mm, k.cell_size_mm));
        self.push(cell, turned);
        if !self.full() || self.streak < self.len() {
            return None;
        }
        if self.cur_run >= self.len() {
            let turns = self.turns();
            return match k.one_cell {
                OneCellRule::Always if turns > 0 => Some(KillCause::Spinning),
                OneCellRule::Always => Some(KillCause::Stuck),
                OneCellRule::Pure if turns == self.len() => Some(KillCause::Spinning),
                OneCellRule::Pure if turns == 0 => Some(KillCause::Stuck),
                OneCellRule::Pure => None,
            };
        }
        (self.switches_in_window() >= k.oscillation_min_switches).then_some(KillCause::Oscillating)
    }

    fn len(&self) -> usize {
        self.len
    }

    fn full(&self) -> bool {
        self.filled == self.len
    }

    /// Empties the window in place (a light-following step does, every step of homing).
    pub(super) fn clear(&mut self) {
        match &mut self.flags {
            StepFlags::Bits { turned, switched, .. } => (*turned, *switched) = (0, 0),
            StepFlags::Ring { flags, head, turns, switches } => {
                flags.fill(0);
                (*head, *turns, *switches) = (0, 0, 0);
            }
        }
        self.filled = 0;
        (self.cur, self.prev, self.cur_run, self.streak) = (0, 0, 0, 0);
    }

    #[inline(always)]
    fn push(&mut self, cell: u64, turned: bool) {
        let switched = self.streak > 0 && cell != self.cur;
        if self.streak == 0 {
            (self.cur, self.prev, self.cur_run, self.streak) = (cell, cell, 1, 1);
        } else if !switched {
            self.cur_run += 1;
            self.streak += 1;
        } else if cell == self.prev {
            (self.prev, self.cur, self.cur_run) = (self.cur, cell, 1);
            self.streak += 1;
        } else {
            self.streak = self.cur_run + 1;
            (self.prev, self.cur, self.cur_run) = (self.cur, cell, 1);
        }
        let was_full = self.full();
        self.filled = (self.filled + 1).min(self.len);
        match &mut self.flags {
            StepFlags::Bits { turned: t, switched: s, mask } => {
                *t = ((*t << 1) | u64::from(turned)) & *mask;
                *s = ((*s << 1) | u64::from(switched)) & *mask;
            }
            StepFlags::Ring { flags, head, turns, switches } => {
                if was_full {
                    let old = flags[*head];
                    *turns -= usize::from(old & TURNED != 0);
                    *switches -= usize::from(old & SWITCHED != 0);
                }
                flags[*head] = u8::from(turned) | (u8::from(switched) << 1);
                *turns += usize::from(turned);
                *switches += usize::from(switched);
                *head += 1;
                if *head == flags.len() {
                    *head = 0;
                }
            }
        }
    }

    /// Turning steps in the window.
    fn turns(&self) -> usize {
        match &self.flags {
            StepFlags::Bits { turned, .. } => turned.count_ones() as usize,
            StepFlags::Ring { turns, .. } => *turns,
        }
    }

    /// Cell changes between consecutive steps of a full window (the oldest step's own switch, from
    /// a step outside the window, not counted).
    fn switches_in_window(&self) -> usize {
        match &self.flags {
            StepFlags::Bits { switched, mask, .. } => (switched & (mask >> 1)).count_ones() as usize,
            StepFlags::Ring { flags, head, switches, .. } => {
                switches - usize::from(flags[*head] & SWITCHED != 0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};

    use super::*;

    /// The window as a ring, whatever its length (the representation of windows over 64 steps).
    fn ring_window(len: usize) -> KillWindow {
        let mut w = KillWindow::new(len);
        w.flags = StepFlags::Ring { flags: vec![0; len], head: 0, turns: 0, switches: 0 };
        w
    }

    /// Both representations of the step flags count the same turns and switches after every step,
    /// for walks that stay in few cells (so full windows in one or two cells happen), with clears.
    #[test]
    fn bit_and_ring_windows_count_alike() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for len in [1, 2, 3, 10, 63, 64] {
            let (mut bits, mut ring) = (KillWindow::new(len), ring_window(len));
            assert!(matches!(bits.flags, StepFlags::Bits { .. }));
            let mut full_checks = 0;
            for step in 0..20_000 {
                if step % 5_000 == 4_999 {
                    bits.clear();
                    ring.clear();
                }
                let cell = rng.random_range(0..3u64);
                let turned = rng.random_bool(0.5);
                bits.push(cell, turned);
                ring.push(cell, turned);
                assert_eq!(bits.full(), ring.full(), "len {len}, step {step}");
                assert_eq!((bits.streak, bits.cur_run), (ring.streak, ring.cur_run));
                if bits.full() {
                    assert_eq!(bits.turns(), ring.turns(), "len {len}, step {step}");
                    assert_eq!(
                        bits.switches_in_window(),
                        ring.switches_in_window(),
                        "len {len}, step {step}"
                    );
                    full_checks += 1;
                }
            }
            assert!(full_checks > 10_000, "len {len}");
        }
        assert!(matches!(KillWindow::new(65).flags, StepFlags::Ring { .. }));
    }
}
