//! The motion program: what evaluating a program produces, and what the planner consumes.
//! A flat list of motions with resolved targets, each carrying its source span and the call
//! chain and loop iterations that produced it.

use crate::ast::MoveKind;
use crate::span::Span;
use crate::units::Dim;
use armc_robot::kinematics::Point;
use armc_robot::{Joints, Robot};
use std::sync::Arc as Rc;

/// How fast a MOVJ may go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointSpeed {
    /// A fraction (0–1] of each actuated coordinate's maximum speed.
    Fraction(f64),
    /// A cap in degrees per second, applied to each coordinate (within its own limit).
    Cap(f64),
}

#[derive(Clone, Debug, PartialEq)]
pub struct MoveCmd {
    pub kind: MoveKind,
    /// Where the move starts: the previous move's target (HOME before the first).
    pub start: Point,
    pub start_joints: Joints,
    /// The MOVC via point.
    pub via: Option<Point>,
    pub target: Point,
    pub target_joints: Joints,
    /// MOVL and MOVC: the TCP speed in mm/s.
    pub tcp_speed: f64,
    /// MOVJ: the joint speed.
    pub joint_speed: JointSpeed,
    /// Fraction (0–1] of the maximum acceleration and jerk.
    pub acc: f64,
    /// Fly-by radius in mm; `None` is FINE.
    pub zone: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MotionKind {
    Move(Box<MoveCmd>),
    /// Dwell at rest, in seconds.
    Wait(f64),
    Magnet(bool),
    /// A PRINT reached: the text to show when the robot gets here.
    Print(String),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    pub kind: MotionKind,
    /// The statement that produced it.
    pub span: Span,
    /// That statement's 1-based source line.
    pub line: usize,
    /// Its place in [`MotionProgram::contexts`]: the calls and loop iterations it came from.
    pub context: u32,
}

/// One frame of the call chain or of a loop, as evaluation entered it.
#[derive(Clone, Debug, PartialEq)]
pub enum Frame {
    /// The program's start: `main` called.
    Root,
    /// A routine entered from a call at `line` in `caller`.
    Call { routine: Rc<str>, caller: Rc<str>, line: usize },
    /// An iteration of a loop at `line`: a FOR with its variable's value, or the nth pass of a
    /// WHILE or LOOP.
    Iteration { keyword: &'static str, var: Option<(Rc<str>, LoopValue)>, pass: u64, line: usize },
}

/// The value of a FOR variable in one iteration: a number with its dimension, or a percentage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopValue {
    pub value: f64,
    pub dim: Option<Dim>,
}

impl std::fmt::Display for LoopValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.dim {
            Some(d) if d == Dim::NUMBER => write!(f, "{}", armc_robot::fmt::number(self.value)),
            Some(d) => write!(f, "{}{}", armc_robot::fmt::number(self.value), d.unit_text()),
            None => write!(f, "{}%", armc_robot::fmt::number(self.value * 100.0)),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ContextNode {
    pub parent: u32,
    pub frame: Frame,
}

#[derive(Clone, Debug, PartialEq)]
pub struct MotionProgram {
    pub robot: Robot,
    pub motions: Vec<Motion>,
    /// A tree of frames; node 0 is the root.
    pub contexts: Vec<ContextNode>,
}

impl MotionProgram {
    /// "in FOR i = 3 at line 12, called from main at line 20" — innermost first; empty at the
    /// top level of main.
    pub fn context_text(&self, mut id: u32) -> String {
        let mut parts = Vec::new();
        while let Some(node) = self.contexts.get(id as usize) {
            match &node.frame {
                Frame::Root => break,
                Frame::Call { caller, line, .. } => parts.push(format!("called from {caller} at line {line}")),
                Frame::Iteration { keyword, var: Some((name, value)), line, .. } => {
                    parts.push(format!("in {keyword} {name} = {value} at line {line}"))
                }
                Frame::Iteration { keyword, var: None, pass, line } => {
                    parts.push(format!("in pass {pass} of the {keyword} at line {line}"))
                }
            }
            if id == node.parent {
                break;
            }
            id = node.parent;
        }
        // A recursion repeats one frame many times: say it once, with the count.
        let mut out: Vec<String> = Vec::new();
        let mut i = 0;
        while i < parts.len() {
            let run = parts[i..].iter().take_while(|p| **p == parts[i]).count();
            out.push(if run > 1 { format!("{} ({run} times)", parts[i]) } else { parts[i].clone() });
            i += run;
        }
        out.join(", ")
    }

    pub fn moves(&self) -> impl Iterator<Item = (&Motion, &MoveCmd)> {
        self.motions.iter().filter_map(|m| match &m.kind {
            MotionKind::Move(c) => Some((m, c.as_ref())),
            MotionKind::Wait(_) | MotionKind::Magnet(_) | MotionKind::Print(_) => None,
        })
    }

    /// What the program's PRINT statements print, in order.
    pub fn printed(&self) -> impl Iterator<Item = &str> {
        self.motions.iter().filter_map(|m| match &m.kind {
            MotionKind::Print(t) => Some(t.as_str()),
            MotionKind::Move(_) | MotionKind::Wait(_) | MotionKind::Magnet(_) => None,
        })
    }
}
