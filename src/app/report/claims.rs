//! A study's claims checked: each claim of its file (`[[claims]]`, a paper's words) beside what the
//! runs measured and a verdict, computed here from the report's numbers and the champions' test
//! lives, never written by hand.

use super::unit::ExperimentReport;
use crate::app::study::{ClaimEntry, Study};

/// How far what was measured bears a claim out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every measure the claim names meets it.
    Holds,
    /// Some do, or all go its way without meeting it.
    Partly,
    /// None does.
    DoesNotHold,
    /// Not measured here (its experiment is not in this report, or cannot show it).
    NotChecked,
}

impl Verdict {
    pub fn words(self) -> &'static str {
        match self {
            Verdict::Holds => "**holds**",
            Verdict::Partly => "**partly**",
            Verdict::DoesNotHold => "**does not hold**",
            Verdict::NotChecked => "not checked",
        }
    }
}

/// A claim checked: the evidence in words and the verdict.
pub struct Checked {
    /// What was measured, a line per experiment.
    pub evidence: Vec<String>,
    pub verdict: Verdict,
}

/// The claims of `study` checked against `reports`, each with its words and where they are.
pub fn check_all<'a>(study: &'a Study, reports: &[ExperimentReport]) -> Vec<(&'a ClaimEntry, Checked)> {
    study.file.claims.iter().map(|c| (c, check(c, reports))).collect()
}

/// The units of the experiments `names` (every unit when empty), or the first name missing.
fn units_of<'r>(
    reports: &'r [ExperimentReport],
    names: &[&str],
) -> Result<Vec<&'r ExperimentReport>, String> {
    if let Some(missing) = names.iter().find(|n| !reports.iter().any(|r| r.experiment == **n)) {
        return Err(format!("{missing} is not in this report"));
    }
    Ok(reports.iter().filter(|r| names.is_empty() || names.contains(&r.experiment.as_str())).collect())
}

fn not_checked(why: String) -> Checked {
    Checked { evidence: vec![why], verdict: Verdict::NotChecked }
}

pub fn check(claim: &ClaimEntry, reports: &[ExperimentReport]) -> Checked {
    let units = match units_of(reports, &claim.experiments()) {
        Ok(u) if !u.is_empty() => u,
        Ok(_) => return not_checked("no experiment in this report".into()),
        Err(why) => return not_checked(why),
    };
    match claim {
        ClaimEntry::FitnessImproves { .. } => improves(&units),
        ClaimEntry::FitnessRisesThroughout { .. } => rises_throughout(&units),
        ClaimEntry::Passage { lives_share, .. } => passage(&units, *lives_share),
        ClaimEntry::Recharges { recharges, lives_share, .. } => recharged(&units, *recharges, *lives_share),
    }
}

/// Of `n` measures, `clear` meet the claim and `rising` go its way: the verdict.
fn verdict_of(n: usize, clear: usize, rising: usize) -> Verdict {
    if n > 0 && clear == n {
        Verdict::Holds
    } else if clear > 0 || (n > 0 && rising == n) {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    }
}

/// Best and average, first report generation against last: a measure meets the claim when its
/// last mean less its sd is above its first mean plus its sd (a rise larger than the spread).
fn improves(units: &[&ExperimentReport]) -> Checked {
    let (mut n, mut clear, mut rising) = (0, 0, 0);
    let mut lines = Vec::new();
    for r in units {
        let (Some(first), Some(last)) = (r.at.first(), r.at.last()) else { continue };
        let mut said = Vec::new();
        for (what, (m0, s0), (m1, s1)) in [
            ("best", (first.1, first.2), (last.1, last.2)),
            ("average", (first.3, first.4), (last.3, last.4)),
        ] {
            n += 1;
            clear += usize::from(m1 - s1 > m0 + s0);
            rising += usize::from(m1 > m0);
            said.push(format!("{what} {m0:.3} ± {s0:.3} → {m1:.3} ± {s1:.3}"));
        }
        lines.push(format!("{}: {} (generation {} → {})", r.name, said.join(", "), first.0, last.0));
    }
    Checked { evidence: lines, verdict: verdict_of(n, clear, rising) }
}

/// The average from each report generation to the next: a step meets the claim when it rises.
fn rises_throughout(units: &[&ExperimentReport]) -> Checked {
    let (mut n, mut clear) = (0, 0);
    let mut lines = Vec::new();
    for r in units {
        let steps = r.at.windows(2).filter(|w| w[1].3 > w[0].3).count();
        n += r.at.len().saturating_sub(1);
        clear += steps;
        let averages: Vec<String> = r.at.iter().map(|a| format!("{:.3}", a.3)).collect();
        lines.push(format!(
            "{}: average {} (generations {}), {steps} of {} steps up",
            r.name,
            averages.join(" → "),
            r.at.iter().map(|a| a.0.to_string()).collect::<Vec<_>>().join(", "),
            r.at.len().saturating_sub(1)
        ));
    }
    let first_to_last =
        units.iter().all(|r| matches!((r.at.first(), r.at.last()), (Some(a), Some(b)) if b.3 > a.3));
    let verdict = if n > 0 && clear == n {
        Verdict::Holds
    } else if first_to_last && clear > 0 {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    };
    Checked { evidence: lines, verdict }
}

/// The share of the champion's test lives that cross the passage.
fn passage(units: &[&ExperimentReport], share: f64) -> Checked {
    let (mut n, mut clear, mut some) = (0, 0, 0);
    let mut lines = Vec::new();
    for r in units {
        match &r.passage {
            None => lines.push(format!("{}: its champion was not tested", r.name)),
            Some(Err(why)) => return not_checked(format!("{}: {why}", r.name)),
            Some(Ok((crossed, lives))) => {
                n += 1;
                clear += usize::from(*crossed as f64 >= share * *lives as f64);
                some += usize::from(*crossed > 0);
                lines.push(format!(
                    "{}: {crossed} of its champion's {lives} test lives ({:.0} %) pass between the two groups of \
                     obstacles (the claim asks {:.0} %)",
                    r.name,
                    100.0 * *crossed as f64 / (*lives).max(1) as f64,
                    100.0 * share
                ));
            }
        }
    }
    let verdict = if n == 0 { Verdict::NotChecked } else { verdict_of(n, clear, usize::from(some == n) * n) };
    Checked { evidence: lines, verdict }
}

/// The share of the champion's test lives that recharge at least `times` times.
fn recharged(units: &[&ExperimentReport], times: usize, share: f64) -> Checked {
    let (mut n, mut clear, mut some) = (0, 0, 0);
    let mut lines = Vec::new();
    for r in units {
        let lives = r.test_charges.len();
        if lives == 0 {
            lines.push(format!("{}: its champion was not tested", r.name));
            continue;
        }
        let enough = r.test_charges.iter().filter(|c| **c >= times).count();
        let total: usize = r.test_charges.iter().sum();
        n += 1;
        clear += usize::from(enough as f64 >= share * lives as f64);
        some += usize::from(total > 0);
        lines.push(format!(
            "{}: its champion recharges {:.2} times per test life; {enough} of {lives} lives ({:.0} %) recharge \
             {times} times or more (the claim asks {:.0} %); {} lives killed, {} blocked moves in all",
            r.name,
            total as f64 / lives as f64,
            100.0 * enough as f64 / lives as f64,
            100.0 * share,
            r.test_kills,
            r.test_collisions
        ));
    }
    let verdict = if n == 0 { Verdict::NotChecked } else { verdict_of(n, clear, usize::from(some == n) * n) };
    Checked { evidence: lines, verdict }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_follow_the_measures() {
        assert_eq!(verdict_of(4, 4, 4), Verdict::Holds);
        assert_eq!(verdict_of(4, 1, 2), Verdict::Partly);
        assert_eq!(verdict_of(4, 0, 4), Verdict::Partly);
        assert_eq!(verdict_of(4, 0, 3), Verdict::DoesNotHold);
        assert_eq!(verdict_of(0, 0, 0), Verdict::DoesNotHold);
    }
}
