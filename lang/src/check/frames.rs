//! Work-object frames in moves: `WOBJ=` must be a FRAME, and a framed move's target and via
//! point must be POSEs — a frame moves points, not joint angles (E201).

use super::Checker;
use crate::ast::{Expr, Move};
use crate::diag::{Code, Label};
use crate::types::Type;

impl Checker<'_> {
    /// The target and via point of a move, and its `WOBJ=` if it has one.
    pub(super) fn move_points(&mut self, m: &Move) {
        let targets = [Type::Pose, Type::Joints];
        let wobj = m.wobj.as_ref().map(|w| w.span);
        let points = m.via.iter().map(|v| (v, "a via point")).chain([(&m.target, "a target")]);
        let points: Vec<(&Expr, &str)> = points.collect();
        for (e, what) in points {
            let found = self.expect_one_of(e, &targets, what);
            if let (Type::Joints, Some(frame)) = (found, wobj) {
                let d = self.err(Code::E201, e.span, format!("with WOBJ=, {what} must be a POSE, found JOINTS"));
                d.primary_label = Some("joint angles are not in a frame".into());
                d.labels.push(Label { span: frame, message: "the frame".into() });
                d.help = Some(
                    "a frame moves points, not joint angles: give a POSE in the frame, or drop WOBJ= to move to these angles"
                        .into(),
                );
            }
        }
        if let Some(w) = &m.wobj {
            self.expect(w, Type::Frame, "WOBJ");
        }
    }
}
