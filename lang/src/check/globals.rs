//! Top-level names and their signatures, the types written in declarations, `main`, and the
//! warning for top-level names never used.

use super::suggest::suggest;
use super::{global_name, Checker, Decl, Global, NameKind, Place, Sig};
use crate::ast::*;
use crate::builtins;
use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use crate::types::Type;

impl Checker<'_> {
    pub(super) fn declare_globals(&mut self) {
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
        self.global_decls = vec![None; program.items.len()];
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
        // What each top-level name declares; a constant's type is filled in once it is checked.
        for (i, item) in program.items.iter().enumerate() {
            let name = global_name(item);
            let g = self.globals.get(&name.name).copied();
            if g.map(|g| self.global_index(g)) != Some(i) {
                continue;
            }
            let (kind, ty) = match item {
                Item::Const(_) => (NameKind::Constant, None),
                Item::Routine(r) => {
                    (NameKind::Routine(r.kind), (r.kind == RoutineKind::Func).then_some(self.sigs[i].ret))
                }
            };
            let d = self.out.add_decl(Decl {
                name: name.name.clone(),
                kind,
                span: Some(name.span),
                ty,
                place: Place::Item(i),
            });
            self.out.resolve(name, d);
            self.global_decls[i] = Some(d);
        }
    }

    pub(super) fn global_index(&self, g: Global) -> usize {
        match g {
            Global::Const(i) | Global::Routine(i) => i,
        }
    }

    pub(super) fn resolve_type(&mut self, t: &TypeName) -> Type {
        if let Some(elem) = t.name.strip_prefix("LIST OF ") {
            if elem.starts_with("LIST OF ") {
                self.err(Code::E200, t.span, "a list cannot hold lists").help =
                    Some(format!("LIST OF takes one of {}", Type::NAMES));
                return Type::Error;
            }
        }
        match Type::from_name(&t.name) {
            Some(ty) => ty,
            None => {
                let names: Vec<&str> = Type::NAMES.split(", ").collect();
                // In `LIST OF T`, the element type is the one misspelled.
                let (list, elem) = match t.name.strip_prefix("LIST OF ") {
                    Some(e) => ("LIST OF ", e),
                    None => ("", t.name.as_str()),
                };
                let help = match suggest(elem, names.iter().copied()) {
                    Some(s) => format!("did you mean {list}{s}? The types are {}", Type::NAMES),
                    None => format!("the types are {}", Type::NAMES),
                };
                self.err(Code::E200, t.span, format!("unknown type `{}`", t.name)).help = Some(help);
                Type::Error
            }
        }
    }

    pub(super) fn check_main(&mut self) {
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

    pub(super) fn warn_unused_globals(&mut self) {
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
}
