//! The syntax tree. Every node carries the span of the text it came from. Names are stored
//! lower-cased (the language is case-insensitive); their spans keep what the user wrote.
//! Every expression and every name has an id, numbered in source order by [`Program::number`],
//! which the checker's tables are indexed by (see [`crate::check::Checked`]).

use crate::span::Span;
use crate::units::Unit;

mod walk;

pub use walk::{for_each_expr_in, for_each_stmt, for_each_stmt_mut, Part, PartMut};

/// An expression's number within its program.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);

/// A name's number within its program: each identifier written, declaration or use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NameId(pub u32);

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// Lower-cased.
    pub name: String,
    pub span: Span,
    pub id: NameId,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Program {
    pub name: Option<Ident>,
    /// `ROBOT "..."`: the description named by the program.
    pub robot: Option<(String, Span)>,
    /// `SCENE "..."`: the cell the program runs in (a scene file, relative to the program).
    pub scene: Option<(String, Span)>,
    pub items: Vec<Item>,
    /// How many expression ids and name ids [`Program::number`] handed out.
    pub expr_count: u32,
    pub name_count: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Const(ConstDecl),
    Routine(Routine),
}

#[derive(Clone, Debug, PartialEq)]
pub struct ConstDecl {
    pub name: Ident,
    pub ty: Option<TypeName>,
    pub value: Expr,
    pub span: Span,
}

/// A type as written: `LENGTH`, `POSE`, … (resolved by the checker).
#[derive(Clone, Debug, PartialEq)]
pub struct TypeName {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoutineKind {
    Proc,
    Func,
}

/// A `PROC` or a `FUNC`.
#[derive(Clone, Debug, PartialEq)]
pub struct Routine {
    pub kind: RoutineKind,
    pub name: Ident,
    pub params: Vec<Param>,
    pub ret: Option<TypeName>,
    pub body: Vec<Stmt>,
    /// The header line, `PROC name(...)`.
    pub span: Span,
    /// False when the header did not parse: its parameters are unknown, so names in the
    /// body that cannot be resolved are not reported again.
    pub header_ok: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub ty: TypeName,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    /// The statement's first line (for a block, its header).
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    // Large parts are boxed: statements are moved around a lot while parsing.
    Const(Box<ConstDecl>),
    Var {
        name: Ident,
        ty: Option<TypeName>,
        value: Box<Expr>,
    },
    Assign {
        target: Ident,
        value: Box<Expr>,
    },
    /// `a[i] = v`: one element of a VAR list.
    AssignIndex {
        target: Ident,
        index: Box<Expr>,
        value: Box<Expr>,
    },
    Call {
        name: Ident,
        args: Vec<Expr>,
    },
    If {
        branches: Vec<(Expr, Vec<Stmt>)>,
        otherwise: Option<Vec<Stmt>>,
    },
    While {
        cond: Expr,
        body: Vec<Stmt>,
    },
    For {
        var: Ident,
        from: Box<Expr>,
        to: Box<Expr>,
        step: Option<Box<Expr>>,
        body: Vec<Stmt>,
    },
    Loop {
        body: Vec<Stmt>,
    },
    Break,
    Continue,
    Return(Option<Box<Expr>>),
    Move(Box<Move>),
    Speed(Box<Expr>),
    Accel(Box<Expr>),
    Magnet(bool),
    Wait(Box<Expr>),
    Print(Vec<Expr>),
    Assert {
        cond: Box<Expr>,
        message: Option<Box<Expr>>,
    },
    /// A line that did not parse (already reported); kept so that checking goes on around it.
    /// It keeps the names written on it (not fields): the checker counts them as uses where they
    /// resolve (no W100 for a name used only on a broken line) and reports none it cannot.
    Broken(Box<[Ident]>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveKind {
    Joint,
    Linear,
    Circular,
}

impl MoveKind {
    pub fn keyword(self) -> &'static str {
        match self {
            MoveKind::Joint => "MOVJ",
            MoveKind::Linear => "MOVL",
            MoveKind::Circular => "MOVC",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Move {
    pub kind: MoveKind,
    /// The via point of a MOVC.
    pub via: Option<Expr>,
    pub target: Expr,
    /// `V=` (MOVL, MOVC) or `VJ=` (MOVJ).
    pub speed: Option<Expr>,
    pub acc: Option<Expr>,
    pub zone: Option<Zone>,
    /// `WOBJ=f`: the target and via point are in frame f.
    pub wobj: Option<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Zone {
    Fine(Span),
    Radius(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
    pub id: ExprId,
}

impl Expr {
    /// An expression not yet numbered (see [`Program::number`]).
    pub fn new(kind: ExprKind, span: Span) -> Expr {
        Expr { kind, span, id: ExprId::default() }
    }
}

impl Ident {
    /// A name not yet numbered (see [`Program::number`]).
    pub fn new(name: String, span: Span) -> Ident {
        Ident { name, span, id: NameId::default() }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A literal, already in internal units (mm, deg, s; a percentage as a fraction).
    Number(f64, Unit),
    Bool(bool),
    Str(String),
    Name(Ident),
    Call {
        name: Ident,
        /// Boxed as a slice: expressions are moved around a lot while parsing.
        args: Box<[Expr]>,
    },
    Field {
        base: Box<Expr>,
        field: Ident,
    },
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    Paren(Box<Expr>),
    /// A list literal `[a, b, c]` (maybe empty).
    List(Box<[Expr]>),
    /// `a[i]`: the element at 1-based index `i`.
    Index {
        base: Box<Expr>,
        index: Box<Expr>,
    },
    /// A token that was already reported as a lexical error.
    Error,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
    Div,
    IntDiv,
    Mod,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Or => "OR",
            BinOp::And => "AND",
            BinOp::Eq => "=",
            BinOp::Ne => "<>",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::IntDiv => "DIV",
            BinOp::Mod => "MOD",
        }
    }

    pub fn is_comparison(self) -> bool {
        matches!(self, BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge)
    }
}

/// Hands out ids in source order (see [`Program::number`]).
#[derive(Default)]
pub struct Numbering {
    pub exprs: u32,
    pub names: u32,
}

impl Program {
    /// Gives every expression and every name of the program its id, in source order (the order
    /// of [`Stmt::for_each_part`]). The parser calls it; a tree built or changed by hand needs it
    /// again before checking.
    pub fn number(&mut self) {
        let mut n = Numbering::default();
        if let Some(name) = &mut self.name {
            n.name(name);
        }
        for item in &mut self.items {
            match item {
                Item::Const(c) => {
                    n.name(&mut c.name);
                    n.expr(&mut c.value);
                }
                Item::Routine(r) => {
                    n.name(&mut r.name);
                    for p in &mut r.params {
                        n.name(&mut p.name);
                    }
                    r.body.iter_mut().for_each(|s| n.stmt(s));
                }
            }
        }
        self.expr_count = n.exprs;
        self.name_count = n.names;
    }
}

impl Numbering {
    pub fn name(&mut self, i: &mut Ident) {
        i.id = NameId(self.names);
        self.names += 1;
    }

    pub fn stmt(&mut self, s: &mut Stmt) {
        s.for_each_part_mut(|p| self.part(p));
    }

    pub fn expr(&mut self, e: &mut Expr) {
        e.id = ExprId(self.exprs);
        self.exprs += 1;
        e.for_each_part_mut(|p| self.part(p));
    }

    fn part(&mut self, p: PartMut<'_>) {
        match p {
            PartMut::Expr(e) => self.expr(e),
            PartMut::Name(n) => self.name(n),
            PartMut::Block(b) => b.iter_mut().for_each(|s| self.stmt(s)),
        }
    }
}
