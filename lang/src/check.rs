//! Name resolution and type checking with dimensional analysis (language reference §3–§6).
//!
//! The checker walks the tree once. It reports E200–E210 and W100, and returns what later
//! passes need: the order in which the top-level constants must be evaluated.

use crate::ast::*;
use crate::builtins::{self, Builtin};
use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use crate::types::Type;
use crate::units::{Dim, Unit};
use std::collections::{HashMap, HashSet};

/// What the checker found out, for the passes after it.
#[derive(Debug, Default)]
pub struct Checked {
    /// Indices into the program's items of the top-level constants, dependencies first.
    pub const_order: Vec<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LocalKind {
    Var,
    Const,
    Param,
    LoopVar,
}

impl LocalKind {
    fn describe(self) -> &'static str {
        match self {
            LocalKind::Var => "variable",
            LocalKind::Const => "constant",
            LocalKind::Param => "parameter",
            LocalKind::LoopVar => "loop variable",
        }
    }
}

struct Local {
    name: String,
    kind: LocalKind,
    ty: Type,
    span: Span,
    used: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Global {
    Const(usize),
    Routine(usize),
}

/// What a name refers to.
#[derive(Clone, Copy)]
enum Resolved {
    Local(usize),
    Global(Global),
    Builtin(Builtin),
}

struct Sig {
    kind: RoutineKind,
    params: Vec<(Type, Span)>,
    ret: Type,
    ret_span: Option<Span>,
}

struct Checker<'p> {
    program: &'p Program,
    diags: Vec<Diagnostic>,
    globals: HashMap<String, Global>,
    global_used: HashSet<Global>,
    const_types: Vec<Type>,
    sigs: Vec<Sig>,
    locals: Vec<Local>,
    /// Each open scope: the index in `locals` where it starts.
    scopes: Vec<usize>,
    /// The routine being checked, if any.
    routine: Option<usize>,
    loop_depth: usize,
}

/// Checks a parsed program. Diagnostics come back in source order.
pub fn check(program: &Program) -> (Checked, Vec<Diagnostic>) {
    let mut c = Checker {
        program,
        diags: Vec::new(),
        globals: HashMap::new(),
        global_used: HashSet::new(),
        const_types: Vec::new(),
        sigs: Vec::new(),
        locals: Vec::new(),
        scopes: Vec::new(),
        routine: None,
        loop_depth: 0,
    };
    c.declare_globals();
    let const_order = c.check_constants();
    for (i, item) in program.items.iter().enumerate() {
        if let Item::Routine(r) = item {
            c.check_routine(i, r);
        }
    }
    c.check_main();
    c.warn_unused_globals();
    crate::diag::sort(&mut c.diags);
    (Checked { const_order }, c.diags)
}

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

    // ---- declarations -------------------------------------------------------------------

    fn declare_globals(&mut self) {
        let program = self.program;
        for (i, item) in program.items.iter().enumerate() {
            let name = global_name(item);
            let g = match item {
                Item::Const(_) => Global::Const(i),
                Item::Routine(_) => Global::Routine(i),
            };
            if name.name.is_empty() {
                continue; // a header that did not parse
            }
            if builtins::lookup(&name.name).is_some() {
                self.err(Code::E204, name.span, format!("`{}` is a built-in name", name.name)).help =
                    Some("choose another name".into());
                continue;
            }
            if let Some(prev) = self.globals.get(&name.name) {
                let prev_span = global_name(&program.items[self.global_index(*prev)]).span;
                self.err(Code::E204, name.span, format!("`{}` is already declared", name.name))
                    .labels
                    .push(crate::diag::Label { span: prev_span, message: "first declared here".into() });
                continue;
            }
            self.globals.insert(name.name.clone(), g);
        }
        // Signatures of every routine, before any body is checked.
        for item in &program.items {
            let Item::Routine(r) = item else {
                self.sigs.push(Sig { kind: RoutineKind::Proc, params: Vec::new(), ret: Type::Error, ret_span: None });
                continue;
            };
            let mut params = Vec::new();
            for p in &r.params {
                params.push((self.resolve_type(&p.ty), p.name.span));
            }
            let ret = r.ret.as_ref().map(|t| self.resolve_type(t)).unwrap_or(Type::Error);
            self.sigs.push(Sig { kind: r.kind, params, ret, ret_span: r.ret.as_ref().map(|t| t.span) });
        }
        self.const_types = vec![Type::Error; program.items.len()];
    }

    fn global_index(&self, g: Global) -> usize {
        match g {
            Global::Const(i) | Global::Routine(i) => i,
        }
    }

    fn resolve_type(&mut self, t: &TypeName) -> Type {
        match Type::from_name(&t.name) {
            Some(ty) => ty,
            None => {
                let names: Vec<&str> = Type::NAMES.split(", ").collect();
                let help = match suggest(&t.name, names.iter().copied()) {
                    Some(s) => format!("did you mean {s}? The types are {}", Type::NAMES),
                    None => format!("the types are {}", Type::NAMES),
                };
                self.err(Code::E200, t.span, format!("unknown type `{}`", t.name)).help = Some(help);
                Type::Error
            }
        }
    }

    // ---- top-level constants --------------------------------------------------------------

    /// Orders the top-level constants by their dependencies (through functions too), reports
    /// cycles, and type-checks each initializer in that order.
    fn check_constants(&mut self) -> Vec<usize> {
        let program = self.program;
        let n = program.items.len();
        // What each FUNC reaches: constants and functions named in its body, transitively.
        let mut direct: Vec<Vec<Global>> = vec![Vec::new(); n];
        for (i, item) in program.items.iter().enumerate() {
            let mut names = Vec::new();
            match item {
                Item::Const(c) => collect_names(&c.value, &mut names),
                Item::Routine(r) if r.kind == RoutineKind::Func => collect_names_block(&r.body, &mut names),
                Item::Routine(_) => {}
            }
            let mut refs: Vec<Global> = names.iter().filter_map(|nm| self.globals.get(*nm).copied()).collect();
            refs.sort_by_key(|g| self.global_index(*g));
            refs.dedup();
            direct[i] = refs;
        }
        let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, item) in program.items.iter().enumerate() {
            if !matches!(item, Item::Const(_)) {
                continue;
            }
            // Breadth-first through functions, collecting constants.
            let mut seen = HashSet::new();
            let mut queue: Vec<Global> = direct[i].clone();
            while let Some(g) = queue.pop() {
                if !seen.insert(g) {
                    continue;
                }
                match g {
                    Global::Const(j) => deps[i].push(j),
                    Global::Routine(j) => queue.extend(direct[j].iter().copied()),
                }
            }
            deps[i].sort_unstable();
        }
        // Kahn's algorithm: a constant is ready once everything it depends on is.
        let consts: Vec<usize> = (0..n).filter(|&i| matches!(program.items[i], Item::Const(_))).collect();
        let mut missing: Vec<usize> = (0..n).map(|i| deps[i].len()).collect();
        let mut dependents: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &i in &consts {
            for &d in &deps[i] {
                dependents[d].push(i);
            }
        }
        let mut ready: Vec<usize> = consts.iter().copied().filter(|&i| missing[i] == 0).rev().collect();
        let mut order = Vec::new();
        while let Some(i) = ready.pop() {
            order.push(i);
            for &d in &dependents[i] {
                missing[d] -= 1;
                if missing[d] == 0 {
                    ready.push(d);
                }
            }
        }
        // Whatever is left is in a cycle or depends on one: report each cycle once.
        let mut in_order = vec![false; n];
        for &i in &order {
            in_order[i] = true;
        }
        let mut reported = vec![false; n];
        for &start in &consts {
            if in_order[start] || reported[start] {
                continue;
            }
            // Walk unresolved dependencies until a constant repeats: that is a cycle.
            let mut path = vec![start];
            let mut pos: HashMap<usize, usize> = HashMap::from([(start, 0)]);
            let mut cur = start;
            let cycle = loop {
                let Some(&next) = deps[cur].iter().find(|&&d| !in_order[d] && !reported[d]) else { break None };
                if let Some(&k) = pos.get(&next) {
                    break Some(path[k..].to_vec());
                }
                pos.insert(next, path.len());
                path.push(next);
                cur = next;
            };
            let Some(mut cycle) = cycle else {
                reported[start] = true;
                continue;
            };
            cycle.sort_unstable();
            let first = cycle[0];
            let name_of = |i: usize| global_name(&program.items[i]).clone();
            let names: Vec<String> = cycle.iter().map(|&i| format!("`{}`", name_of(i).name)).collect();
            let d = self.err(
                Code::E200,
                name_of(first).span,
                if cycle.len() == 1 {
                    format!("constant `{}` depends on itself", name_of(first).name)
                } else {
                    format!("constants {} depend on each other in a cycle", names.join(", "))
                },
            );
            for &i in &cycle[1..] {
                d.labels.push(crate::diag::Label { span: name_of(i).span, message: "part of the cycle".into() });
            }
            d.help = Some("a constant's value cannot depend on itself".into());
            for &i in &cycle {
                reported[i] = true;
                // They are used, by each other: "never used" would only add noise.
                self.global_used.extend(direct[i].iter().copied());
            }
        }
        for &i in &order {
            if let Item::Const(c) = &program.items[i] {
                let ty = self.check_const_value(c);
                self.const_types[i] = ty;
            }
        }
        order
    }

    fn check_const_value(&mut self, c: &ConstDecl) -> Type {
        let found = self.expr(&c.value);
        match &c.ty {
            Some(t) => {
                let want = self.resolve_type(t);
                if !found.fits(want) {
                    let help = self.number_help(&c.value, want);
                    let d = self.mismatch(c.value.span, &want.to_string(), found);
                    d.labels.push(crate::diag::Label { span: t.span, message: format!("declared as {want} here") });
                    d.help = help;
                }
                want
            }
            None => found,
        }
    }

    // ---- scopes ---------------------------------------------------------------------------

    fn push_scope(&mut self) {
        self.scopes.push(self.locals.len());
    }

    fn pop_scope(&mut self) {
        let start = self.scopes.pop().unwrap_or(0);
        for l in self.locals.drain(start..) {
            if !l.used && matches!(l.kind, LocalKind::Var | LocalKind::Const) {
                self.diags.push(
                    Diagnostic::new(Code::W100, l.span, format!("{} `{}` is never used", l.kind.describe(), l.name))
                        .with_help("remove it, or use it"),
                );
            }
        }
    }

    fn lookup(&self, name: &str) -> Option<Resolved> {
        if let Some(i) = self.locals.iter().rposition(|l| l.name == name) {
            return Some(Resolved::Local(i));
        }
        if let Some(g) = self.globals.get(name) {
            return Some(Resolved::Global(*g));
        }
        builtins::lookup(name).map(Resolved::Builtin)
    }

    fn decl_span(&self, r: Resolved) -> Option<Span> {
        match r {
            Resolved::Local(i) => Some(self.locals[i].span),
            Resolved::Global(g) => Some(global_name(&self.program.items[self.global_index(g)]).span),
            Resolved::Builtin(_) => None,
        }
    }

    /// Declares a local name, reporting E204 if one of that name is already visible.
    fn declare(&mut self, name: &Ident, kind: LocalKind, ty: Type) {
        if name.name.is_empty() {
            return;
        }
        if let Some(prev) = self.lookup(&name.name) {
            let span = self.decl_span(prev);
            let d = self.err(Code::E204, name.span, format!("`{}` is already declared", name.name));
            match span {
                Some(span) => {
                    d.labels.push(crate::diag::Label { span, message: "already declared here".into() });
                    d.help = Some("names cannot be declared again, not even in an inner scope; choose another".into());
                }
                None => d.help = Some("it is a built-in name; choose another".into()),
            }
        }
        self.locals.push(Local { name: name.name.clone(), kind, ty, span: name.span, used: false });
    }

    fn mark_used(&mut self, r: Resolved) {
        match r {
            Resolved::Local(i) => self.locals[i].used = true,
            Resolved::Global(g) => {
                if self.routine != Some(self.global_index(g)) {
                    self.global_used.insert(g);
                }
            }
            Resolved::Builtin(_) => {}
        }
    }

    fn unknown_name(&mut self, name: &Ident) {
        if let Some(r) = self.routine {
            if let Item::Routine(rt) = &self.program.items[r] {
                if !rt.header_ok {
                    return; // its parameters are unknown: the header's error says enough
                }
            }
        }
        // A local declared later in the routine is a "used before its declaration".
        if let Some(r) = self.routine {
            if let Item::Routine(rt) = &self.program.items[r] {
                if let Some(decl) = find_decl(&rt.body, &name.name) {
                    if decl.start > name.span.start {
                        self.err(Code::E200, name.span, format!("`{}` is used before its declaration", name.name))
                            .labels
                            .push(crate::diag::Label { span: decl, message: "declared here".into() });
                        return;
                    }
                }
            }
        }
        let mut candidates: Vec<&str> = self.locals.iter().map(|l| l.name.as_str()).collect();
        candidates.extend(self.globals.keys().map(|s| s.as_str()));
        candidates.extend(builtins::NAMES.iter().copied());
        let help = suggest(&name.name, candidates.into_iter()).map(|s| format!("did you mean `{s}`?"));
        let d = self.err(Code::E200, name.span, format!("unknown name `{}`", name.name));
        d.help = help;
    }

    // ---- routines -------------------------------------------------------------------------

    fn check_routine(&mut self, index: usize, r: &Routine) {
        self.routine = Some(index);
        self.loop_depth = 0;
        self.push_scope();
        for (p, (ty, _)) in r.params.iter().zip(self.sigs[index].params.clone()) {
            self.declare(&p.name, LocalKind::Param, ty);
        }
        self.block(&r.body);
        self.pop_scope();
        if r.kind == RoutineKind::Func && r.header_ok && !always_returns(&r.body) {
            let at = r.body.last().map(|s| s.span);
            let d = self.err(Code::E205, r.span, format!("FUNC `{}` can reach its END without RETURN", r.name.name));
            if let Some(at) = at {
                d.labels.push(crate::diag::Label { span: at, message: "the last statement does not return".into() });
            }
            d.help = Some("end every path with RETURN value (an IF needs an ELSE)".into());
        }
        self.routine = None;
    }

    fn in_func(&self) -> bool {
        self.routine.is_some_and(|r| self.sigs[r].kind == RoutineKind::Func)
    }

    fn check_main(&mut self) {
        let program = self.program;
        match self.globals.get("main") {
            Some(Global::Routine(i)) => {
                let Item::Routine(r) = &program.items[*i] else { return };
                if r.kind != RoutineKind::Proc || !r.params.is_empty() {
                    self.err(Code::E210, r.span, "`main` must be declared as PROC main() with no parameters").help =
                        Some("execution starts at PROC main()".into());
                }
            }
            Some(Global::Const(i)) => {
                let span = global_name(&program.items[*i]).span;
                self.err(Code::E210, span, "`main` must be a PROC, not a constant");
            }
            None => {
                let end = program
                    .items
                    .last()
                    .map(|it| match it {
                        Item::Const(c) => c.span,
                        Item::Routine(r) => r.span,
                    })
                    .unwrap_or_default();
                self.err(Code::E210, Span::new(end.start, end.start), "the program has no PROC main()").help =
                    Some("execution starts at PROC main() ... END".into());
            }
        }
    }

    fn warn_unused_globals(&mut self) {
        let program = self.program;
        for (name, g) in &self.globals {
            if name == "main" || self.global_used.contains(g) {
                continue;
            }
            let i = self.global_index(*g);
            let what = match &program.items[i] {
                Item::Const(_) => "constant",
                Item::Routine(r) if r.kind == RoutineKind::Proc => "procedure",
                Item::Routine(_) => "function",
            };
            self.diags.push(
                Diagnostic::new(
                    Code::W100,
                    global_name(&program.items[i]).span,
                    format!("{what} `{name}` is never used"),
                )
                .with_help("remove it, or use it"),
            );
        }
    }

    // ---- statements -----------------------------------------------------------------------

    fn block(&mut self, stmts: &[Stmt]) {
        for s in stmts {
            self.stmt(s);
        }
    }

    fn scoped_block(&mut self, stmts: &[Stmt]) {
        self.push_scope();
        self.block(stmts);
        self.pop_scope();
    }

    fn no_effects_in_func(&mut self, span: Span, what: &str) {
        if self.in_func() {
            self.err(Code::E207, span, format!("{what} is not allowed inside a FUNC")).help =
                Some("a FUNC computes a value and cannot move the robot; use a PROC".into());
        }
    }

    fn expect(&mut self, e: &Expr, want: Type, what: &str) {
        let found = self.expr(e);
        if !found.fits(want) {
            let help = self.number_help(e, want);
            let d = self.mismatch(e.span, &want.to_string(), found);
            d.primary_label = Some(format!("{what} must be {want}"));
            d.help = help;
        }
    }

    fn expect_one_of(&mut self, e: &Expr, wants: &[Type], what: &str) -> Type {
        let found = self.expr(e);
        if found.is_error() || wants.contains(&found) {
            return found;
        }
        let names: Vec<String> = wants.iter().map(|t| t.to_string()).collect();
        let expected = names.join(" or ");
        let help = self.number_help(e, wants[0]);
        let d = self.mismatch(e.span, &expected, found);
        d.primary_label = Some(format!("{what} must be {expected}"));
        d.help = help;
        Type::Error
    }

    fn stmt(&mut self, s: &Stmt) {
        match &s.kind {
            StmtKind::Const(c) => {
                let ty = self.check_const_value(c);
                self.declare(&c.name, LocalKind::Const, ty);
            }
            StmtKind::Var { name, ty, value } => {
                let found = self.expr(value);
                let ty = match ty {
                    Some(t) => {
                        let want = self.resolve_type(t);
                        if !found.fits(want) {
                            let help = self.number_help(value, want);
                            let d = self.mismatch(value.span, &want.to_string(), found);
                            d.labels
                                .push(crate::diag::Label { span: t.span, message: format!("declared as {want} here") });
                            d.help = help;
                        }
                        want
                    }
                    None => found,
                };
                self.declare(name, LocalKind::Var, ty);
            }
            StmtKind::Assign { target, value } => {
                let found = self.expr(value);
                match self.lookup(&target.name) {
                    None => self.unknown_name(target),
                    Some(Resolved::Local(i)) if self.locals[i].kind == LocalKind::Var => {
                        let want = self.locals[i].ty;
                        let decl = self.locals[i].span;
                        if !found.fits(want) {
                            let help = self.number_help(value, want);
                            let d = self.mismatch(value.span, &want.to_string(), found);
                            d.labels.push(crate::diag::Label {
                                span: decl,
                                message: format!("`{}` is {want}", target.name),
                            });
                            d.help = help;
                        }
                    }
                    Some(r) => {
                        let what = match r {
                            Resolved::Local(i) => self.locals[i].kind.describe(),
                            Resolved::Global(Global::Const(_)) => "constant",
                            Resolved::Global(Global::Routine(_)) => "routine",
                            Resolved::Builtin(_) => "built-in name",
                        };
                        let decl = self.decl_span(r);
                        let d = self.err(Code::E203, target.span, format!("cannot assign to {what} `{}`", target.name));
                        if let Some(span) = decl {
                            d.labels.push(crate::diag::Label { span, message: format!("declared as a {what} here") });
                        }
                        d.help = Some(match what {
                            "parameter" => "parameters are read-only; copy it into a VAR".into(),
                            "loop variable" => "the loop sets it; use a VAR for your own counter".into(),
                            _ => "only a VAR can be assigned".into(),
                        });
                    }
                }
            }
            StmtKind::Call { name, args } => {
                self.no_effects_in_func(s.span, "calling a procedure");
                match self.lookup(&name.name) {
                    Some(r @ Resolved::Global(Global::Routine(i))) if self.sigs[i].kind == RoutineKind::Proc => {
                        self.mark_used(r);
                        self.check_args(i, name, args, s.span);
                    }
                    None => {
                        self.unknown_name(name);
                        for a in args {
                            self.expr(a);
                        }
                    }
                    Some(_) => {
                        let ty = self.call(name, args, s.span);
                        if !ty.is_error() {
                            self.err(
                                Code::E201,
                                name.span,
                                format!("`{}` is a function: its value ({ty}) is unused", name.name),
                            )
                            .help = Some("a call statement needs a PROC; use the value, e.g. VAR x = ...".into());
                        }
                    }
                }
            }
            StmtKind::If { branches, otherwise } => {
                for (cond, body) in branches {
                    if cond.kind != ExprKind::Error {
                        self.expect(cond, Type::Bool, "a condition");
                    }
                    self.scoped_block(body);
                }
                if let Some(body) = otherwise {
                    self.scoped_block(body);
                }
            }
            StmtKind::While { cond, body } => {
                self.expect(cond, Type::Bool, "a condition");
                self.loop_depth += 1;
                self.scoped_block(body);
                self.loop_depth -= 1;
            }
            StmtKind::For { var, from, to, step, body } => {
                let a = self.expr(from);
                let b = self.expr(to);
                let mut ty = a;
                if a.is_error() {
                    ty = b;
                } else if !b.fits(a) {
                    let d = self.mismatch(to.span, &a.to_string(), b);
                    d.primary_label = Some("the end bound must have the start bound's type".into());
                    d.labels.push(crate::diag::Label { span: from.span, message: format!("the start is {a}") });
                }
                if !matches!(ty, Type::Quantity(_) | Type::Percent | Type::Error) {
                    self.mismatch(from.span, "a number or a quantity", ty);
                    ty = Type::Error;
                }
                match step {
                    Some(st) => {
                        let t = self.expr(st);
                        if !t.fits(ty) {
                            let help = self.number_help(st, ty);
                            let d = self.mismatch(st.span, &ty.to_string(), t);
                            d.primary_label = Some("STEP must have the bounds' type".into());
                            d.help = help;
                        }
                    }
                    None if !ty.fits(Type::NUMBER) => {
                        let unit = ty.unit_hint().unwrap_or("mm");
                        self.err(Code::E201, s.span, format!("a FOR over {ty} needs a STEP")).help =
                            Some(format!("add STEP with a unit, e.g. STEP 1{unit}"));
                    }
                    None => {}
                }
                self.push_scope();
                self.declare(var, LocalKind::LoopVar, ty);
                self.loop_depth += 1;
                self.block(body);
                self.loop_depth -= 1;
                self.pop_scope();
            }
            StmtKind::Loop { body } => {
                self.loop_depth += 1;
                self.scoped_block(body);
                self.loop_depth -= 1;
            }
            StmtKind::Break | StmtKind::Continue => {
                if self.loop_depth == 0 {
                    let kw = if s.kind == StmtKind::Break { "BREAK" } else { "CONTINUE" };
                    self.err(Code::E206, s.span, format!("{kw} outside a loop")).help =
                        Some("BREAK and CONTINUE belong inside WHILE, FOR or LOOP".into());
                }
            }
            StmtKind::Return(value) => {
                let Some(r) = self.routine else { return };
                let (kind, ret, ret_span) = (self.sigs[r].kind, self.sigs[r].ret, self.sigs[r].ret_span);
                match (kind, value) {
                    (RoutineKind::Proc, Some(v)) => {
                        self.expr(v);
                        self.err(Code::E205, s.span, "RETURN with a value in a PROC").help =
                            Some("a PROC returns nothing; make it a FUNC to return a value".into());
                    }
                    (RoutineKind::Func, None) => {
                        let d =
                            self.err(Code::E205, s.span, format!("RETURN without a value in a FUNC returning {ret}"));
                        if let Some(span) = ret_span {
                            d.labels.push(crate::diag::Label { span, message: "the FUNC's type".into() });
                        }
                    }
                    (RoutineKind::Func, Some(v)) => {
                        let found = self.expr(v);
                        if !found.fits(ret) {
                            let help = self.number_help(v, ret);
                            let d = self.mismatch(v.span, &ret.to_string(), found);
                            if let Some(span) = ret_span {
                                d.labels.push(crate::diag::Label { span, message: format!("the FUNC returns {ret}") });
                            }
                            d.help = help;
                        }
                    }
                    (RoutineKind::Proc, None) => {}
                }
            }
            StmtKind::Move(m) => {
                self.no_effects_in_func(s.span, m.kind.keyword());
                let targets = [Type::Pose, Type::Joints];
                if let Some(via) = &m.via {
                    self.expect_one_of(via, &targets, "a via point");
                }
                self.expect_one_of(&m.target, &targets, "a target");
                if let Some(v) = &m.speed {
                    if m.kind == MoveKind::Joint {
                        self.expect_one_of(v, &[Type::Percent, Type::ANGSPEED], "VJ");
                    } else {
                        self.expect(v, Type::SPEED, "V");
                    }
                }
                if let Some(a) = &m.acc {
                    self.expect(a, Type::Percent, "ACC");
                }
                if let Some(Zone::Radius(z)) = &m.zone {
                    self.expect(z, Type::LENGTH, "ZONE");
                }
            }
            StmtKind::Speed(e) => {
                self.no_effects_in_func(s.span, "SPEED");
                self.expect_one_of(e, &[Type::SPEED, Type::Percent, Type::ANGSPEED], "a default speed");
            }
            StmtKind::Accel(e) => {
                self.no_effects_in_func(s.span, "ACCEL");
                self.expect(e, Type::Percent, "a default acceleration");
            }
            StmtKind::Magnet(_) => self.no_effects_in_func(s.span, "MAGNET"),
            StmtKind::Wait(e) => {
                self.no_effects_in_func(s.span, "WAIT");
                self.expect(e, Type::TIME, "a wait");
            }
            StmtKind::Print(values) => {
                for v in values {
                    self.expr(v);
                }
            }
            StmtKind::Assert { cond, message } => {
                self.expect(cond, Type::Bool, "an assertion");
                if let Some(m) = message {
                    self.expect(m, Type::Str, "the message");
                }
            }
            StmtKind::Broken => {}
        }
    }

    /// A help line for a bare number where a quantity was wanted: `write 0mm`.
    fn number_help(&self, e: &Expr, want: Type) -> Option<String> {
        let inner = strip_parens(e);
        let (neg, lit) = match &inner.kind {
            ExprKind::Neg(x) => (true, strip_parens(x)),
            _ => (false, inner),
        };
        if let ExprKind::Number(v, Unit::None) = lit.kind {
            if let Some(unit) = want.unit_hint() {
                let text = if unit == "%" { v * 100.0 } else { v };
                return Some(format!("write {}{}{unit}", if neg { "-" } else { "" }, crate::fmt::number(text)));
            }
        }
        None
    }

    // ---- calls ----------------------------------------------------------------------------

    fn check_args(&mut self, index: usize, name: &Ident, args: &[Expr], span: Span) {
        let params = self.sigs[index].params.clone();
        let types: Vec<Type> = args.iter().map(|a| self.expr(a)).collect();
        if matches!(&self.program.items[index], Item::Routine(r) if !r.header_ok) {
            return; // its parameters are unknown
        }
        if args.len() != params.len() {
            let decl = global_name(&self.program.items[index]).span;
            let d = self.err(
                Code::E202,
                span,
                format!(
                    "`{}` takes {} argument{}, but {} {} given",
                    name.name,
                    params.len(),
                    if params.len() == 1 { "" } else { "s" },
                    args.len(),
                    if args.len() == 1 { "was" } else { "were" }
                ),
            );
            d.labels.push(crate::diag::Label { span: decl, message: "declared here".into() });
            return;
        }
        for ((a, t), (want, pspan)) in args.iter().zip(types).zip(params) {
            if !t.fits(want) {
                let help = self.number_help(a, want);
                let d = self.mismatch(a.span, &want.to_string(), t);
                d.labels.push(crate::diag::Label { span: pspan, message: format!("parameter declared as {want}") });
                d.help = help;
            }
        }
    }

    fn call(&mut self, name: &Ident, args: &[Expr], span: Span) -> Type {
        match self.lookup(&name.name) {
            None => {
                self.unknown_name(name);
                for a in args {
                    self.expr(a);
                }
                Type::Error
            }
            Some(r @ Resolved::Global(Global::Routine(i))) => {
                self.mark_used(r);
                if self.sigs[i].kind == RoutineKind::Proc {
                    for a in args {
                        self.expr(a);
                    }
                    self.err(Code::E201, name.span, format!("`{}` is a PROC and has no value", name.name)).help =
                        Some("call a PROC as a statement of its own".into());
                    return Type::Error;
                }
                self.check_args(i, name, args, span);
                self.sigs[i].ret
            }
            Some(Resolved::Builtin(b)) if b != Builtin::Home => {
                let types: Vec<(Type, Span)> = args.iter().map(|a| (self.expr(a), a.span)).collect();
                match builtins::signature(b, &types) {
                    Ok(t) => t,
                    Err(builtins::CallError::Arity(text)) => {
                        self.err(Code::E202, span, format!("`{}` takes {text}, but {} given", name.name, args.len()));
                        Type::Error
                    }
                    Err(builtins::CallError::Type { arg, expected, help }) => {
                        let (found, aspan) = types[arg];
                        let mut help = help;
                        if help.is_none() {
                            if let Some(t) = Type::from_name(&expected) {
                                help = self.number_help(&args[arg], t);
                            }
                        }
                        let d = self.mismatch(aspan, &expected, found);
                        d.primary_label = Some(format!("argument {} of {}", arg + 1, name.name.to_ascii_uppercase()));
                        d.help = help;
                        Type::Error
                    }
                }
            }
            Some(r) => {
                for a in args {
                    self.expr(a);
                }
                let what = match r {
                    Resolved::Local(i) => self.locals[i].kind.describe(),
                    _ => "constant",
                };
                self.err(Code::E201, name.span, format!("`{}` is a {what}, not a function", name.name));
                Type::Error
            }
        }
    }

    // ---- expressions ----------------------------------------------------------------------

    fn expr(&mut self, e: &Expr) -> Type {
        match &e.kind {
            ExprKind::Number(_, u) => match u.dim() {
                Some(d) => Type::Quantity(d),
                None => Type::Percent,
            },
            ExprKind::Bool(_) => Type::Bool,
            ExprKind::Str(_) => Type::Str,
            ExprKind::Error => Type::Error,
            ExprKind::Paren(x) => self.expr(x),
            ExprKind::Name(n) => match self.lookup(&n.name) {
                None => {
                    self.unknown_name(n);
                    Type::Error
                }
                Some(r) => {
                    self.mark_used(r);
                    match r {
                        Resolved::Local(i) => self.locals[i].ty,
                        Resolved::Global(Global::Const(i)) => self.const_types[i],
                        Resolved::Global(Global::Routine(_)) => {
                            self.err(Code::E201, n.span, format!("`{}` is a routine, not a value", n.name)).help =
                                Some(format!("call it: {}(...)", n.name));
                            Type::Error
                        }
                        Resolved::Builtin(Builtin::Home) => Type::Joints,
                        Resolved::Builtin(_) => {
                            self.err(Code::E201, n.span, format!("`{}` is a built-in function, not a value", n.name))
                                .help = Some(format!("call it: {}(...)", n.name.to_ascii_uppercase()));
                            Type::Error
                        }
                    }
                }
            },
            ExprKind::Call { name, args } => self.call(name, args, e.span),
            ExprKind::Field { base, field } => {
                let t = self.expr(base);
                let (fields, ty): (&[&str], Type) = match t {
                    Type::Pose => (&["x", "y", "z"], Type::LENGTH),
                    Type::Joints => (&["j1", "j2", "j3"], Type::ANGLE),
                    Type::Error => return Type::Error,
                    other => {
                        self.err(Code::E201, field.span, format!("{other} has no fields")).help =
                            Some("fields belong to POSE (x, y, z) and JOINTS (j1, j2, j3)".into());
                        return Type::Error;
                    }
                };
                if fields.contains(&field.name.as_str()) {
                    ty
                } else {
                    self.err(Code::E200, field.span, format!("{t} has no field `{}`", field.name)).help =
                        Some(format!("its fields are {}", fields.join(", ")));
                    Type::Error
                }
            }
            ExprKind::Neg(x) => {
                let t = self.expr(x);
                match t {
                    Type::Quantity(_) | Type::Percent | Type::Error => t,
                    other => {
                        self.mismatch(x.span, "a number or a quantity", other).primary_label =
                            Some("cannot be negated".into());
                        Type::Error
                    }
                }
            }
            ExprKind::Not(x) => {
                let t = self.expr(x);
                if !t.fits(Type::Bool) {
                    self.mismatch(x.span, "BOOL", t).primary_label = Some("NOT needs a BOOL".into());
                }
                Type::Bool
            }
            ExprKind::Binary { op, lhs, rhs } => self.binary(e, *op, lhs, rhs),
        }
    }

    fn binary(&mut self, e: &Expr, op: BinOp, lhs: &Expr, rhs: &Expr) -> Type {
        let a = self.expr(lhs);
        let b = self.expr(rhs);
        if a.is_error() || b.is_error() {
            return match op {
                _ if op.is_comparison() => Type::Bool,
                BinOp::And | BinOp::Or => Type::Bool,
                _ => Type::Error,
            };
        }
        use Type::{Percent, Quantity};
        let result = match op {
            BinOp::And | BinOp::Or => {
                for (x, t) in [(lhs, a), (rhs, b)] {
                    if t != Type::Bool {
                        self.mismatch(x.span, "BOOL", t).primary_label =
                            Some(format!("{} needs BOOL values", op.symbol()));
                    }
                }
                return Type::Bool;
            }
            _ if op.is_comparison() => {
                let ok = a == b
                    && match a {
                        Quantity(_) | Percent => true,
                        Type::Bool | Type::Str => matches!(op, BinOp::Eq | BinOp::Ne),
                        _ => false,
                    };
                if ok {
                    return Type::Bool;
                }
                if a == b {
                    self.err(Code::E201, e.span, format!("{a} values cannot be compared with {}", op.symbol())).help =
                        Some("compare their fields, or use DIST".into());
                    return Type::Bool;
                }
                None
            }
            BinOp::Add | BinOp::Sub => match (a, b) {
                (Quantity(x), Quantity(y)) if x == y => Some(a),
                (Percent, Percent) => Some(Percent),
                _ => None,
            },
            BinOp::Mul => match (a, b) {
                (Quantity(x), Quantity(y)) => match x.mul(y) {
                    Some(d) => Some(Quantity(d)),
                    None => return self.dim_overflow(e),
                },
                (Quantity(d), Percent) | (Percent, Quantity(d)) => {
                    Some(if d == Dim::NUMBER { Percent } else { Quantity(d) })
                }
                _ => None,
            },
            BinOp::Div => match (a, b) {
                (Quantity(x), Quantity(y)) => match x.div(y) {
                    Some(d) => Some(Quantity(d)),
                    None => return self.dim_overflow(e),
                },
                (Percent, Percent) => Some(Type::NUMBER),
                _ => None,
            },
            BinOp::IntDiv => match (a, b) {
                (Quantity(x), Quantity(y)) if x == y => Some(Type::NUMBER),
                _ => None,
            },
            BinOp::Mod => match (a, b) {
                (Quantity(x), Quantity(y)) if x == y => Some(a),
                _ => None,
            },
            _ => None,
        };
        if let Some(t) = result {
            return t;
        }
        // A mismatch: name both types, and suggest a unit for a bare number.
        let (bare, other) = if a == Type::NUMBER { (lhs, b) } else { (rhs, a) };
        let same_unit_needed = matches!(op, BinOp::Add | BinOp::Sub | BinOp::Mod | BinOp::IntDiv) || op.is_comparison();
        let help = if same_unit_needed && (a == Type::NUMBER) != (b == Type::NUMBER) {
            self.number_help(bare, other)
        } else if op == BinOp::Div && a == Percent && b == Type::NUMBER {
            Some("scale a percentage by multiplying: write p * 0.5 for half of p".into())
        } else {
            None
        };
        let msg = match op {
            _ if op.is_comparison() => format!("cannot compare {a} with {b}"),
            BinOp::Add => format!("cannot add {b} to {a}"),
            BinOp::Sub => format!("cannot subtract {b} from {a}"),
            _ => format!("cannot apply {} to {a} and {b}", op.symbol()),
        };
        let d = self.err(Code::E201, e.span, msg);
        d.labels.push(crate::diag::Label { span: lhs.span, message: format!("this is {a}") });
        d.labels.push(crate::diag::Label { span: rhs.span, message: format!("this is {b}") });
        d.help = help.or_else(|| {
            (a == Percent || b == Percent).then(|| {
                "a percentage scales a value by multiplication (50% * 100mm); other mixes are not allowed".into()
            })
        });
        if op.is_comparison() {
            Type::Bool
        } else {
            Type::Error
        }
    }

    fn dim_overflow(&mut self, e: &Expr) -> Type {
        self.err(Code::E201, e.span, "the unit of this value has too large a power");
        Type::Error
    }
}

fn strip_parens(e: &Expr) -> &Expr {
    match &e.kind {
        ExprKind::Paren(x) => strip_parens(x),
        _ => e,
    }
}

/// Whether every path through a block ends in RETURN (reference §4).
fn always_returns(body: &[Stmt]) -> bool {
    match body.last().map(|s| &s.kind) {
        Some(StmtKind::Return(_)) => true,
        Some(StmtKind::If { branches, otherwise: Some(other) }) => {
            branches.iter().all(|(_, b)| always_returns(b)) && always_returns(other)
        }
        Some(StmtKind::Broken) => true,
        _ => false,
    }
}

/// Every name an expression refers to (lower-cased).
fn collect_names<'a>(e: &'a Expr, out: &mut Vec<&'a str>) {
    match &e.kind {
        ExprKind::Name(n) => out.push(&n.name),
        ExprKind::Call { name, args } => {
            out.push(&name.name);
            for a in args {
                collect_names(a, out);
            }
        }
        ExprKind::Field { base, .. } => collect_names(base, out),
        ExprKind::Neg(x) | ExprKind::Not(x) | ExprKind::Paren(x) => collect_names(x, out),
        ExprKind::Binary { lhs, rhs, .. } => {
            collect_names(lhs, out);
            collect_names(rhs, out);
        }
        ExprKind::Number(..) | ExprKind::Bool(_) | ExprKind::Str(_) | ExprKind::Error => {}
    }
}

fn collect_names_block<'a>(body: &'a [Stmt], out: &mut Vec<&'a str>) {
    for s in body {
        for_each_expr(s, &mut |e| collect_names(e, out));
        for b in sub_blocks(s) {
            collect_names_block(b, out);
        }
    }
}

/// Calls `f` on each expression written directly in a statement (not in its sub-blocks).
fn for_each_expr<'a>(s: &'a Stmt, f: &mut dyn FnMut(&'a Expr)) {
    match &s.kind {
        StmtKind::Const(c) => f(&c.value),
        StmtKind::Var { value, .. } | StmtKind::Assign { value, .. } => f(value),
        StmtKind::Call { args, .. } => args.iter().for_each(f),
        StmtKind::If { branches, .. } => branches.iter().for_each(|(c, _)| f(c)),
        StmtKind::While { cond, .. } => f(cond),
        StmtKind::For { from, to, step, .. } => {
            f(from);
            f(to);
            if let Some(s) = step {
                f(s);
            }
        }
        StmtKind::Return(Some(e)) | StmtKind::Speed(e) | StmtKind::Accel(e) | StmtKind::Wait(e) => f(e),
        StmtKind::Print(v) => v.iter().for_each(f),
        StmtKind::Assert { cond, message } => {
            f(cond);
            if let Some(m) = message {
                f(m);
            }
        }
        StmtKind::Move(m) => {
            if let Some(v) = &m.via {
                f(v);
            }
            f(&m.target);
            for e in [&m.speed, &m.acc].into_iter().flatten() {
                f(e);
            }
            if let Some(Zone::Radius(z)) = &m.zone {
                f(z);
            }
        }
        _ => {}
    }
}

/// The blocks nested directly in a statement.
pub fn sub_blocks(s: &Stmt) -> Vec<&[Stmt]> {
    match &s.kind {
        StmtKind::If { branches, otherwise } => {
            let mut v: Vec<&[Stmt]> = branches.iter().map(|(_, b)| b.as_slice()).collect();
            if let Some(o) = otherwise {
                v.push(o);
            }
            v
        }
        StmtKind::While { body, .. } | StmtKind::For { body, .. } | StmtKind::Loop { body } => vec![body],
        _ => Vec::new(),
    }
}

/// Where a local of this name is declared in a routine body, if anywhere.
fn find_decl(body: &[Stmt], name: &str) -> Option<Span> {
    for s in body {
        let found = match &s.kind {
            StmtKind::Const(c) if c.name.name == name => Some(c.name.span),
            StmtKind::Var { name: n, .. } if n.name == name => Some(n.span),
            StmtKind::For { var, .. } if var.name == name => Some(var.span),
            _ => None,
        };
        if found.is_some() {
            return found;
        }
        for b in sub_blocks(s) {
            if let Some(f) = find_decl(b, name) {
                return Some(f);
            }
        }
    }
    None
}

/// The closest candidate within two edits, for "did you mean" help.
fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    let name = name.to_ascii_lowercase();
    if name.len() < 2 {
        return None;
    }
    candidates
        .filter_map(|c| {
            let d = edit_distance(&name, &c.to_ascii_lowercase());
            (d > 0 && d <= 2 && d < name.len()).then_some((d, c))
        })
        .min()
        .map(|(_, c)| c.to_string())
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
