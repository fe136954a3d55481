//! What the checker hands over: each expression's type, each name's resolution, and the order
//! of the top-level constants. Tables are indexed by the AST's ids, so a query is one lookup.

use crate::ast::{Expr, ExprId, Ident, NameId, RoutineKind};
use crate::builtins::Builtin;
use crate::span::Span;
use crate::types::Type;
use std::sync::OnceLock;

/// What kind of thing a name stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NameKind {
    Variable,
    Constant,
    Parameter,
    LoopVariable,
    Routine(RoutineKind),
    Builtin,
}

impl NameKind {
    /// How messages name it: "variable", "loop variable", "function", …
    pub fn describe(self) -> &'static str {
        match self {
            NameKind::Variable => "variable",
            NameKind::Constant => "constant",
            NameKind::Parameter => "parameter",
            NameKind::LoopVariable => "loop variable",
            NameKind::Routine(RoutineKind::Proc) => "procedure",
            NameKind::Routine(RoutineKind::Func) => "function",
            NameKind::Builtin => "built-in name",
        }
    }
}

/// Where a declared thing lives when the program runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// A local of the running routine: its slot, counting from the routine's first parameter
    /// (the locals visible when it was declared come before it).
    Local(u32),
    /// A top-level constant or a routine: its index in the program's items.
    Item(usize),
    Builtin(Builtin),
}

/// A declaration's number in [`Checked`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DeclId(pub u32);

/// One declaration and what the checker knows about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    /// The name, lower-cased.
    pub name: String,
    pub kind: NameKind,
    /// Where its name is written; `None` for a built-in.
    pub span: Option<Span>,
    /// The type of its value, or a FUNC's result type; `None` for a PROC and for the built-in
    /// functions (their result depends on the arguments).
    pub ty: Option<Type>,
    pub place: Place,
}

const UNRESOLVED: u32 = u32::MAX;

/// What the checker found out, for the passes after it and for editor queries (hover,
/// go-to-definition).
#[derive(Debug, Default)]
pub struct Checked {
    /// Indices into the program's items of the top-level constants, dependencies first.
    pub const_order: Vec<usize>,
    /// By [`ExprId`]: the type of each expression (`Type::Error` where it has an error).
    pub(super) types: Vec<Type>,
    /// By [`NameId`]: where each name is written (start, end) and the declaration it resolves
    /// to; 12 bytes a name, as there are about ten names a line.
    pub(super) names: Vec<[u32; 3]>,
    pub(super) decls: Vec<Decl>,
    /// The resolved names' ids in order of position, built by the first query by position.
    by_position: OnceLock<Vec<u32>>,
}

impl Checked {
    pub(super) fn with_sizes(exprs: u32, names: u32) -> Checked {
        Checked {
            types: vec![Type::Error; exprs as usize],
            names: vec![[0, 0, UNRESOLVED]; names as usize],
            ..Checked::default()
        }
    }

    pub(super) fn set_type(&mut self, e: ExprId, t: Type) {
        let i = e.0 as usize;
        if i >= self.types.len() {
            self.types.resize(i + 1, Type::Error);
        }
        self.types[i] = t;
    }

    pub(super) fn add_decl(&mut self, d: Decl) -> DeclId {
        self.decls.push(d);
        DeclId((self.decls.len() - 1) as u32)
    }

    pub(super) fn decl_mut(&mut self, d: DeclId) -> &mut Decl {
        &mut self.decls[d.0 as usize]
    }

    pub(super) fn resolve(&mut self, name: &Ident, d: DeclId) {
        let i = name.id.0 as usize;
        if i >= self.names.len() {
            self.names.resize(i + 1, [0, 0, UNRESOLVED]);
        }
        let at = |offset: usize| u32::try_from(offset).unwrap_or(u32::MAX);
        self.names[i] = [at(name.span.start), at(name.span.end), d.0];
    }

    /// The type of an expression of the checked program (`Type::Error` if it has an error).
    pub fn type_of(&self, e: &Expr) -> Type {
        self.types.get(e.id.0 as usize).copied().unwrap_or(Type::Error)
    }

    /// The declaration a name refers to (for a declaration's own name: itself); `None` for an
    /// unknown name or a field.
    pub fn resolution(&self, name: &Ident) -> Option<&Decl> {
        self.decl_id(name.id).map(|d| &self.decls[d.0 as usize])
    }

    /// The declaration a name id refers to.
    pub fn decl_id(&self, name: NameId) -> Option<DeclId> {
        match self.names.get(name.0 as usize) {
            Some(&[_, _, d]) if d != UNRESOLVED => Some(DeclId(d)),
            _ => None,
        }
    }

    /// Where a declared name lives at run time, for the evaluator.
    pub fn place_of(&self, name: NameId) -> Option<Place> {
        self.decl_id(name).map(|d| self.decls[d.0 as usize].place)
    }

    pub fn decl(&self, id: DeclId) -> &Decl {
        &self.decls[id.0 as usize]
    }

    /// Every declaration the checker saw, and every built-in the program uses.
    pub fn decls(&self) -> impl Iterator<Item = (DeclId, &Decl)> {
        self.decls.iter().enumerate().map(|(i, d)| (DeclId(i as u32), d))
    }

    /// The name written at a byte offset and its declaration (hover): the span of the name as
    /// written there, and what it refers to.
    pub fn resolution_at(&self, offset: usize) -> Option<(Span, &Decl)> {
        let index = self.by_position.get_or_init(|| {
            let mut v: Vec<u32> =
                (0..self.names.len() as u32).filter(|&i| self.names[i as usize][2] != UNRESOLVED).collect();
            v.sort_by_key(|&i| self.names[i as usize][0]);
            v
        });
        // The last name starting at or before the offset is the only one that can contain it.
        let k = index.partition_point(|&i| self.names[i as usize][0] as usize <= offset);
        let &i = index.get(k.checked_sub(1)?)?;
        let [start, end, d] = self.names[i as usize];
        let span = Span::new(start as usize, end as usize);
        (offset < span.end).then(|| (span, &self.decls[d as usize]))
    }

    /// Where the name written at `use_span` is declared (go-to-definition); `None` for a
    /// built-in or where no name is written.
    pub fn definition_of(&self, use_span: Span) -> Option<Span> {
        let (span, d) = self.resolution_at(use_span.start)?;
        if span != use_span {
            return None;
        }
        d.span
    }
}
