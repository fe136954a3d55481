//! The syntax tree. Every node carries the span of the text it came from. Names are stored
//! lower-cased (the language is case-insensitive); their spans keep what the user wrote.

use crate::span::Span;
use crate::units::Unit;

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// Lower-cased.
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub name: Option<Ident>,
    /// `ROBOT "..."`: the description named by the program.
    pub robot: Option<(String, Span)>,
    pub items: Vec<Item>,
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
    Broken,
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
        args: Vec<Expr>,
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
