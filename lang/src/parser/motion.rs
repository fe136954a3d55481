//! The options of a move (`V=`, `VJ=`, `ACC=`, `ZONE=`, `FINE`, `WOBJ=`): wrong, repeated and
//! misplaced ones are E100.

use crate::ast::*;
use crate::diag::{Code, Diagnostic};
use crate::span::Span;

/// Builds a move from its written options, reporting wrong, repeated and misplaced ones.
pub(super) fn motion(
    src: &str,
    kind: MoveKind,
    via: Option<Expr>,
    target: Expr,
    opts: Vec<(Ident, Option<Expr>)>,
    diags: &mut Vec<Diagnostic>,
) -> StmtKind {
    let mut mv = Move { kind, via, target, speed: None, acc: None, zone: None, wobj: None };
    let speed_name = if kind == MoveKind::Joint { "vj" } else { "v" };
    let allowed =
        if kind == MoveKind::Joint { "VJ=, ACC=, ZONE=, WOBJ= or FINE" } else { "V=, ACC=, ZONE=, WOBJ= or FINE" };
    for (name, value) in opts {
        let span = Span::new(name.span.start, value.as_ref().map_or(name.span.end, |v| v.span.end));
        let written = &src[name.span.start..name.span.end];
        let slot = match (name.name.as_str(), &value) {
            (n, Some(_)) if n == speed_name => Some("speed"),
            ("acc", Some(_)) => Some("acc"),
            ("wobj", Some(_)) => Some("wobj"),
            ("zone", Some(_)) | ("fine", None) => Some("zone"),
            _ => None,
        };
        let taken = match slot {
            Some("speed") => mv.speed.is_some(),
            Some("acc") => mv.acc.is_some(),
            Some("wobj") => mv.wobj.is_some(),
            Some(_) => mv.zone.is_some(),
            None => false,
        };
        if taken {
            let what = if slot == Some("zone") {
                "the zone (ZONE= or FINE)".to_string()
            } else {
                written.to_ascii_uppercase()
            };
            diags.push(
                Diagnostic::new(Code::E100, span, format!("{what} is given twice")).with_help("give each option once"),
            );
            continue;
        }
        match (slot, value) {
            (Some("speed"), v) => mv.speed = v,
            (Some("acc"), v) => mv.acc = v,
            (Some("wobj"), v) => mv.wobj = v,
            (Some(_), Some(v)) => mv.zone = Some(Zone::Radius(v)),
            (Some(_), None) => mv.zone = Some(Zone::Fine(name.span)),
            (None, Some(_)) if matches!(name.name.as_str(), "v" | "vj") => diags.push(Diagnostic::new(
                Code::E100,
                span,
                format!(
                    "{} takes {}=, not {}=",
                    kind.keyword(),
                    speed_name.to_ascii_uppercase(),
                    written.to_ascii_uppercase()
                ),
            )),
            (None, _) => diags.push(Diagnostic::new(
                Code::E100,
                span,
                format!("`{written}` is not an option of {}: it takes {allowed}", kind.keyword()),
            )),
        }
    }
    StmtKind::Move(Box::new(mv))
}
