//! Step 2 of parsing: lines assembled into blocks with an explicit stack (E100, E101).

use super::line::Line;
use crate::ast::*;
use crate::diag::{Code, Diagnostic};
use crate::span::Span;

/// Blocks nest at most this deep (E100 beyond), like parentheses.
pub const MAX_BLOCK_DEPTH: usize = 256;

/// A block being filled: what opened it and the statements so far.
enum Open {
    Routine { kind: RoutineKind, name: Ident, params: Vec<Param>, ret: Option<TypeName>, span: Span, ok: bool },
    If { span: Span, branches: Vec<(Expr, Vec<Stmt>)>, otherwise: Option<Vec<Stmt>>, cond: Expr },
    While { span: Span, cond: Expr },
    For { span: Span, var: Ident, from: Expr, to: Expr, step: Option<Expr> },
    Loop { span: Span },
}

impl Open {
    fn span(&self) -> Span {
        match self {
            Open::Routine { span, .. }
            | Open::If { span, .. }
            | Open::While { span, .. }
            | Open::For { span, .. }
            | Open::Loop { span } => *span,
        }
    }
    fn keyword(&self) -> &'static str {
        match self {
            Open::Routine { kind: RoutineKind::Proc, .. } => "PROC",
            Open::Routine { kind: RoutineKind::Func, .. } => "FUNC",
            Open::If { .. } => "IF",
            Open::While { .. } => "WHILE",
            Open::For { .. } => "FOR",
            Open::Loop { .. } => "LOOP",
        }
    }
}

struct Builder<'d> {
    src: &'d str,
    program: Program,
    /// Open blocks with the statements collected in each (index 0 is the innermost routine).
    stack: Vec<(Open, Vec<Stmt>)>,
    diags: &'d mut Vec<Diagnostic>,
    seen_declaration: bool,
    reported_depth: bool,
    /// The offset of each line's start, made the first time a message names a line.
    line_starts: std::cell::OnceCell<Vec<usize>>,
}

impl Builder<'_> {
    /// The 1-based line of a byte offset, by binary search in the line index (messages name
    /// lines; counting from the start each time made a file of many routines quadratic).
    fn line_of(&self, offset: usize) -> usize {
        let starts = self
            .line_starts
            .get_or_init(|| std::iter::once(0).chain(self.src.match_indices('\n').map(|(i, _)| i + 1)).collect());
        starts.partition_point(|&s| s <= offset)
    }

    fn push_stmt(&mut self, stmt: Stmt) {
        match self.stack.last_mut() {
            Some((_, body)) => body.push(stmt),
            None => match stmt.kind {
                StmtKind::Const(c) => self.program.items.push(Item::Const(*c)),
                StmtKind::Broken(_) => {}
                StmtKind::Var { .. } => self.diags.push(
                    Diagnostic::new(Code::E100, stmt.span, "VAR is only allowed inside a PROC or FUNC")
                        .with_help("use CONST at the top level"),
                ),
                StmtKind::Assign { .. }
                | StmtKind::AssignIndex { .. }
                | StmtKind::Call { .. }
                | StmtKind::If { .. }
                | StmtKind::While { .. }
                | StmtKind::For { .. }
                | StmtKind::Loop { .. }
                | StmtKind::Break
                | StmtKind::Continue
                | StmtKind::Return(_)
                | StmtKind::Move(_)
                | StmtKind::Speed(_)
                | StmtKind::Accel(_)
                | StmtKind::Magnet(_)
                | StmtKind::Wait(_)
                | StmtKind::Print(_)
                | StmtKind::Assert { .. } => self.diags.push(
                    Diagnostic::new(Code::E100, stmt.span, "statements belong inside a PROC or FUNC")
                        .with_help("put it in PROC main() ... END"),
                ),
            },
        }
    }

    /// Closes the innermost block (an `END`, or an unclosed block at a PROC or the file's end).
    fn close(&mut self) {
        let Some((open, mut body)) = self.stack.pop() else { return };
        let stmt = match open {
            Open::Routine { kind, name, params, ret, span, ok } => {
                self.program.items.push(Item::Routine(Routine { kind, name, params, ret, body, span, header_ok: ok }));
                return;
            }
            Open::If { span, mut branches, otherwise, cond } => {
                let otherwise = match otherwise {
                    Some(mut o) => {
                        o.append(&mut body);
                        Some(o)
                    }
                    None => {
                        branches.push((cond, body));
                        None
                    }
                };
                Stmt { kind: StmtKind::If { branches, otherwise }, span }
            }
            Open::While { span, cond } => Stmt { kind: StmtKind::While { cond, body }, span },
            Open::For { span, var, from, to, step } => Stmt {
                kind: StmtKind::For { var, from: Box::new(from), to: Box::new(to), step: step.map(Box::new), body },
                span,
            },
            Open::Loop { span } => Stmt { kind: StmtKind::Loop { body }, span },
        };
        self.push_stmt(stmt);
    }

    /// An END lined up with an outer block (by indentation) while the blocks inside it are indented
    /// deeper: those inner blocks are the ones not closed. Reports them (E101) and closes them, so
    /// that this END closes the block it lines up with.
    fn close_by_indentation(&mut self, end: Span) {
        let Some(at) = indentation(self.src, end) else { return };
        let indent_of = |o: &Open| indentation(self.src, o.span());
        let top = self.stack.len() - 1;
        if indent_of(&self.stack[top].0) == Some(at) {
            return;
        }
        let Some(k) = (0..top).rev().find(|&k| indent_of(&self.stack[k].0) == Some(at)) else { return };
        if !(k + 1..=top).all(|j| indent_of(&self.stack[j].0).is_some_and(|i| i > at)) {
            return;
        }
        let outer = self.stack[k].0.keyword();
        let line = self.line_of(end.start);
        for _ in k + 1..=top {
            let Some((open, _)) = self.stack.last() else { return };
            let kw = open.keyword();
            self.diags.push(
                Diagnostic::new(Code::E101, open.span(), format!("{kw} is not closed: END is missing"))
                    .with_primary(format!("this {kw} has no END"))
                    .with_label(end, format!("this END lines up with the {outer}, so it closes the {outer}"))
                    .with_help(format!("add END for this {kw} before line {line}")),
            );
            self.close();
        }
    }

    fn close_all_unclosed(&mut self, reason: &str) {
        while let Some((open, _)) = self.stack.last() {
            self.diags.push(
                Diagnostic::new(Code::E101, open.span(), format!("{} is not closed: END is missing", open.keyword()))
                    .with_primary(format!("this {} has no END", open.keyword()))
                    .with_help(format!("add END before {reason}")),
            );
            self.close();
        }
    }

    fn open(&mut self, open: Open) {
        if self.stack.len() > MAX_BLOCK_DEPTH && !self.reported_depth {
            self.reported_depth = true;
            self.diags.push(Diagnostic::new(
                Code::E100,
                open.span(),
                format!("blocks nested deeper than {MAX_BLOCK_DEPTH} levels"),
            ));
        }
        self.stack.push((open, Vec::new()));
    }
}

/// The indentation of the line a span starts, in bytes of blanks, when only blanks come before it.
fn indentation(src: &str, span: Span) -> Option<usize> {
    let before = src.get(..span.start)?;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let lead = &before[line_start..];
    lead.bytes().all(|c| c == b' ' || c == b'\t').then_some(lead.len())
}

pub(super) fn build(src: &str, lines: Vec<(Line, Span)>, diags: &mut Vec<Diagnostic>) -> Program {
    let mut b = Builder {
        src,
        program: Program::default(),
        stack: Vec::new(),
        diags,
        seen_declaration: false,
        reported_depth: false,
        line_starts: std::cell::OnceCell::new(),
    };
    for (index, (line, span)) in lines.into_iter().enumerate() {
        match line {
            Line::Program(name) => {
                if index == 0 {
                    b.program.name = Some(name);
                } else {
                    b.diags.push(
                        Diagnostic::new(Code::E100, span, "PROGRAM must be the first statement of the file")
                            .with_help("move it to the top, after any comments"),
                    );
                }
            }
            Line::Scene(name, nspan) => {
                if b.seen_declaration || b.program.scene.is_some() {
                    b.diags.push(
                        Diagnostic::new(Code::E100, span, "SCENE must come before every declaration, once")
                            .with_help("put it right after PROGRAM (and ROBOT)"),
                    );
                } else {
                    b.program.scene = Some((name, nspan));
                }
            }
            Line::Robot(name, nspan) => {
                if b.seen_declaration || b.program.robot.is_some() {
                    b.diags.push(
                        Diagnostic::new(Code::E100, span, "ROBOT must come before every declaration, once")
                            .with_help("put it right after PROGRAM"),
                    );
                } else {
                    b.program.robot = Some((name, nspan));
                }
            }
            Line::Routine { kind, name, params, ret, ok } => {
                b.seen_declaration = true;
                let what = if kind == RoutineKind::Proc { "PROC" } else { "FUNC" };
                if !b.stack.is_empty() {
                    let line = b.line_of(span.start);
                    b.close_all_unclosed(&format!("this {what} (line {line})"));
                }
                b.open(Open::Routine { kind, name, params, ret, span, ok });
            }
            Line::If(cond) => b.open(Open::If { span, branches: Vec::new(), otherwise: None, cond }),
            Line::ElseIf(cond) => match b.stack.last_mut() {
                Some((Open::If { branches, otherwise: None, cond: c, .. }, body)) => {
                    let prev = std::mem::replace(c, cond);
                    branches.push((prev, std::mem::take(body)));
                }
                Some((Open::If { .. }, _)) => {
                    b.diags.push(Diagnostic::new(Code::E100, span, "ELSEIF after ELSE"));
                }
                _ => b.diags.push(Diagnostic::new(Code::E100, span, "ELSEIF without IF")),
            },
            Line::Else => match b.stack.last_mut() {
                Some((Open::If { branches, otherwise, cond, .. }, body)) if otherwise.is_none() => {
                    let c = std::mem::replace(cond, Expr::new(ExprKind::Error, Span::default()));
                    branches.push((c, std::mem::take(body)));
                    *otherwise = Some(Vec::new());
                }
                Some((Open::If { .. }, _)) => b.diags.push(Diagnostic::new(Code::E100, span, "a second ELSE")),
                _ => b.diags.push(Diagnostic::new(Code::E100, span, "ELSE without IF")),
            },
            Line::While(cond) => b.open(Open::While { span, cond }),
            Line::For(f) => {
                let (var, from, to, step) = *f;
                b.open(Open::For { span, var, from, to, step })
            }
            Line::Loop => b.open(Open::Loop { span }),
            Line::End => {
                if b.stack.is_empty() {
                    b.diags.push(Diagnostic::new(Code::E100, span, "END without a block to close"));
                } else {
                    b.close_by_indentation(span);
                    b.close();
                }
            }
            Line::Motion(_) => {} // turned into a statement by `parse`
            Line::Stmt(kind) => {
                if matches!(kind, StmtKind::Const(_)) || b.stack.is_empty() {
                    b.seen_declaration = true;
                }
                b.push_stmt(Stmt { kind, span });
            }
        }
    }
    b.close_all_unclosed("the end of the file");
    b.program
}
