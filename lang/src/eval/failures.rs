//! Motion errors as they are found: one diagnostic per place, with a count of the later
//! evaluations that failed there too; and the wording of an unreachable point (E300, E301).

use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use armc_robot::fmt::number;
use armc_robot::kinematics::{IkError, Point};
use std::collections::HashMap;

/// Motion errors by where they are (a statement, or the value in it that is wrong).
#[derive(Default)]
pub(super) struct Failures {
    /// The first diagnostic of each place, and how many later evaluations failed there too.
    by_place: HashMap<(usize, usize), (Diagnostic, u64)>,
    order: Vec<(usize, usize)>,
}

impl Failures {
    /// Whether a failure at this place is already recorded (then it is counted).
    pub(super) fn count_again(&mut self, d: &Diagnostic) -> bool {
        match self.by_place.get_mut(&place(d)) {
            Some(entry) => {
                entry.1 += 1;
                true
            }
            None => false,
        }
    }

    /// Records the first failure at a place.
    pub(super) fn first(&mut self, d: Diagnostic) {
        let key = place(&d);
        self.order.push(key);
        self.by_place.insert(key, (d, 0));
    }

    /// The diagnostics in the order found, each noting how many other evaluations failed.
    pub(super) fn into_diagnostics(mut self) -> Vec<Diagnostic> {
        let mut out = Vec::with_capacity(self.order.len());
        for key in &self.order {
            let Some((mut d, others)) = self.by_place.remove(key) else { continue };
            if others > 0 {
                let note = format!(
                    "{others} other evaluation{} of this statement also failed",
                    if others == 1 { "" } else { "s" }
                );
                d.help = Some(match d.help {
                    Some(h) => format!("{h}; {note}"),
                    None => note,
                });
            }
            out.push(d);
        }
        out
    }
}

fn place(d: &Diagnostic) -> (usize, usize) {
    d.span.map(|s| (s.start, s.end)).unwrap_or((0, 0))
}

/// E300 or E301 for a point that cannot be reached, at the statement, labelled at the value.
pub(super) fn reach_error(e: IkError, stmt: Span, value: Span, what: &str, p: Point) -> Diagnostic {
    let at = format!("({}, {}, {}) mm", number(p[0]), number(p[1]), number(p[2]));
    let (code, msg, help) = match e {
        IkError::Limit(b) => (
            Code::E301,
            format!("{what} {at} breaks a limit: {}", b.describe()),
            "move the point, or reach it from another height",
        ),
        IkError::TooFar { .. } => (
            Code::E300,
            format!("{what} {at} cannot be reached: {}", e.describe()),
            "bring the point closer to the base",
        ),
        IkError::TooClose { .. } => (
            Code::E300,
            format!("{what} {at} cannot be reached: {}", e.describe()),
            "move the point away from the base",
        ),
        IkError::NotFinite => {
            (Code::E300, format!("{what} cannot be reached: {}", e.describe()), "check the arithmetic")
        }
    };
    Diagnostic::new(code, stmt, msg).with_label(value, format!("{what} is {at}")).with_help(help)
}
