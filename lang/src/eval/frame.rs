//! Work-object frames (`FRAME(x, y, z, yaw)`, `WOBJ=`, `TOBASE`, `INFRAME`): a translation and a
//! rotation about z. A point p in the frame is Rz(yaw)·p + (x, y, z) in base coordinates.

use super::{Evaluator, Value, R};
use crate::ast::{ExprKind, Move};
use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use armc_robot::fmt::number;
use armc_robot::kinematics::{IkError, Point};

/// A frame's origin in base coordinates (mm) and its rotation about z (degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkFrame {
    pub origin: Point,
    pub yaw_deg: f64,
}

impl WorkFrame {
    pub fn new(x: f64, y: f64, z: f64, yaw_deg: f64) -> WorkFrame {
        WorkFrame { origin: [x, y, z], yaw_deg }
    }

    /// The point `p`, given in this frame, in base coordinates: Rz(yaw)·p + origin.
    pub fn to_base(&self, p: Point) -> Point {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        [c * p[0] - s * p[1] + self.origin[0], s * p[0] + c * p[1] + self.origin[1], p[2] + self.origin[2]]
    }

    /// The point `b`, given in base coordinates, in this frame: the inverse of [`Self::to_base`].
    pub fn in_frame(&self, b: Point) -> Point {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        let d = [b[0] - self.origin[0], b[1] - self.origin[1], b[2] - self.origin[2]];
        [c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]]
    }
}

impl std::fmt::Display for WorkFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let o = self.origin;
        write!(f, "FRAME({}mm, {}mm, {}mm, {}deg)", number(o[0]), number(o[1]), number(o[2]), number(self.yaw_deg))
    }
}

/// How a message names the frame of a framed move: "frame `pallet`" when WOBJ= is a name,
/// else "the frame given by WOBJ".
#[derive(Clone, Debug, PartialEq)]
pub struct FrameUse {
    pub frame: WorkFrame,
    pub name: Option<String>,
}

impl FrameUse {
    pub fn describe(&self) -> String {
        match &self.name {
            Some(n) => format!("frame `{n}`"),
            None => "the frame given by WOBJ".to_string(),
        }
    }
}

/// `POSE(10mm, 0mm, 0mm)`: a point as the language writes it.
pub fn pose_text(p: Point) -> String {
    format!("POSE({}mm, {}mm, {}mm)", number(p[0]), number(p[1]), number(p[2]))
}

impl<'p> Evaluator<'p> {
    /// The frame of a move's `WOBJ=`, with the name messages call it by; `None` without WOBJ.
    pub(super) fn wobj(&mut self, m: &'p Move) -> R<Option<FrameUse>> {
        let Some(e) = &m.wobj else { return Ok(None) };
        let name = if let ExprKind::Name(n) = &e.kind { Some(n.name.clone()) } else { None };
        let Value::Frame(frame) = self.expr(e)? else {
            return Err(self.internal(e.span, "WOBJ= is not a FRAME"));
        };
        Ok(Some(FrameUse { frame, name }))
    }
}

/// E300 or E301 for a point of a framed move: the point in its frame and in base coordinates.
pub(super) fn framed_reach_error(
    e: IkError,
    stmt: Span,
    value: Span,
    what: &str,
    p: Point,
    base: Point,
    f: &FrameUse,
) -> Diagnostic {
    let at = format!("{what} {} in {} is {} in base", pose_text(p), f.describe(), pose_text(base));
    let (code, msg, help) = match e {
        IkError::Limit(b) => (
            Code::E301,
            format!("{at}: it breaks a limit: {}", b.describe()),
            "move the point, or reach it from another height",
        ),
        IkError::TooFar { .. } => (
            Code::E300,
            format!("{at}: it cannot be reached: {}", e.describe()),
            "bring the point closer to the base, or move the frame",
        ),
        IkError::TooClose { .. } => (
            Code::E300,
            format!("{at}: it cannot be reached: {}", e.describe()),
            "move the point away from the base, or move the frame",
        ),
        IkError::NotFinite => {
            (Code::E300, format!("{what} cannot be reached: {}", e.describe()), "check the arithmetic")
        }
    };
    Diagnostic::new(code, stmt, msg)
        .with_label(value, format!("{what} is {} in {}", pose_text(p), f.describe()))
        .with_help(help)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_maps_x_to_y_then_shifts() {
        let f = WorkFrame::new(200.0, 10.0, 40.0, 90.0);
        let b = f.to_base([10.0, 0.0, 0.0]);
        assert!((b[0] - 200.0).abs() < 1e-12 && (b[1] - 20.0).abs() < 1e-12 && (b[2] - 40.0).abs() < 1e-12, "{b:?}");
        let back = f.in_frame(b);
        assert!(back.iter().zip([10.0, 0.0, 0.0]).all(|(a, e)| (a - e).abs() < 1e-12), "{back:?}");
    }

    #[test]
    fn frames_are_named_in_messages() {
        let f = WorkFrame::new(0.0, 0.0, 0.0, 0.0);
        assert_eq!(FrameUse { frame: f, name: Some("pallet".into()) }.describe(), "frame `pallet`");
        assert_eq!(FrameUse { frame: f, name: None }.describe(), "the frame given by WOBJ");
        assert_eq!(WorkFrame::new(1.5, 0.0, -2.0, 30.0).to_string(), "FRAME(1.5mm, 0mm, -2mm, 30deg)");
    }
}
