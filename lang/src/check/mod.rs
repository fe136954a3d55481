//! Name resolution and type checking with dimensional analysis (docs/language.md, 'Types, units
//! and expressions', 'Declarations and scope' and 'Statements').
//!
//! The checker walks the tree once. It reports E200–E210 and W100, and returns [`Checked`]:
//! the type of every expression, what every name refers to, and the order in which the
//! top-level constants must be evaluated.
//!
//! The files: `globals` (top-level names, types written, `main`), `const_order` (the order of
//! the top-level constants and their cycles), `scope` (locals and name lookup), `stmt`,
//! `expr` and `call` (the walk), `lists` (list literals, indexing, element assignment, APPEND),
//! `walk` and `suggest` (helpers on the tree and on names), `checked` (what the checker hands
//! over).

mod call;
mod checked;
mod const_order;
mod expr;
mod frames;
mod globals;
mod hash;
mod lists;
mod scope;
mod stmt;
pub(crate) mod suggest;
mod walk;

pub use checked::{Checked, Decl, DeclId, NameKind, Place};
pub use walk::strip_parens;

use crate::ast::{Ident, Item, Program, RoutineKind};
use crate::builtins::Builtin;
use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use crate::types::Type;
use hash::{FastMap, FastSet};

/// A local name in scope.
struct Local {
    name: String,
    kind: NameKind,
    ty: Type,
    span: Span,
    used: bool,
    decl: DeclId,
    /// The local of the same name this one hides in [`Checker::visible`], if any (only after
    /// an E204), restored when this one goes out of scope.
    hides: Option<usize>,
}

/// A top-level name: the index of its item.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Global {
    Const(usize),
    Routine(usize),
}

/// What a name refers to while checking.
#[derive(Clone, Copy)]
enum Resolved {
    /// An index into [`Checker::locals`]: the local's slot.
    Local(usize),
    Global(Global),
    Builtin(Builtin),
}

/// A routine's signature, known before any body is checked.
struct Sig {
    kind: RoutineKind,
    params: Vec<(Type, Span)>,
    ret: Type,
    ret_span: Option<Span>,
}

struct Checker<'p> {
    program: &'p Program,
    diags: Vec<Diagnostic>,
    /// What is handed over: types, resolutions, declarations.
    out: Checked,
    globals: FastMap<String, Global>,
    global_used: FastSet<Global>,
    /// By item: the declaration of its name, once declared.
    global_decls: Vec<Option<DeclId>>,
    const_types: Vec<Type>,
    sigs: Vec<Sig>,
    /// By position in [`Builtin::ALL`]: the declaration standing for it, once used.
    builtin_decls: Vec<Option<DeclId>>,
    locals: Vec<Local>,
    /// By name: the innermost visible local (an index into `locals`), so a lookup is one hash.
    visible: FastMap<String, usize>,
    /// Each open scope: the index in `locals` where it starts.
    scopes: Vec<usize>,
    /// The routine being checked, if any.
    routine: Option<usize>,
    loop_depth: usize,
}

/// Checks a parsed program (numbered, see [`Program::number`]). Diagnostics come back in
/// source order.
pub fn check(program: &Program) -> (Checked, Vec<Diagnostic>) {
    let mut c = Checker {
        program,
        diags: Vec::new(),
        out: Checked::with_sizes(program.expr_count, program.name_count),
        globals: FastMap::default(),
        global_used: FastSet::default(),
        global_decls: Vec::new(),
        const_types: Vec::new(),
        sigs: Vec::new(),
        builtin_decls: vec![None; Builtin::ALL.len()],
        locals: Vec::new(),
        visible: FastMap::default(),
        scopes: Vec::new(),
        routine: None,
        loop_depth: 0,
    };
    c.declare_globals();
    c.out.const_order = c.check_constants();
    for (i, item) in program.items.iter().enumerate() {
        if let Item::Routine(r) = item {
            c.check_routine(i, r);
        }
    }
    c.check_main();
    c.warn_unused_globals();
    crate::diag::sort(&mut c.diags);
    (c.out, c.diags)
}

/// The name an item declares.
fn global_name(item: &Item) -> &Ident {
    match item {
        Item::Const(c) => &c.name,
        Item::Routine(r) => &r.name,
    }
}

impl<'p> Checker<'p> {
    fn err(&mut self, code: Code, span: Span, msg: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::new(code, span, msg));
        let last = self.diags.len() - 1;
        &mut self.diags[last]
    }

    fn mismatch(&mut self, span: Span, expected: &str, found: Type) -> &mut Diagnostic {
        self.err(Code::E201, span, format!("expected {expected}, found {found}"))
    }
}
