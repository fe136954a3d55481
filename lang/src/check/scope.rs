//! Local scopes, declarations (E204) and name lookup (E200, W100 for locals).

use super::suggest::suggest;
use super::walk::find_decl;
use super::{global_name, Checker, Decl, DeclId, Local, NameKind, Place, Resolved};
use crate::ast::*;
use crate::builtins;
use crate::builtins::Builtin;
use crate::diag::{Code, Diagnostic};
use crate::span::Span;
use crate::types::Type;

impl Checker<'_> {
    // ---- scopes ---------------------------------------------------------------------------

    pub(super) fn push_scope(&mut self) {
        self.scopes.push(self.locals.len());
    }

    pub(super) fn pop_scope(&mut self) {
        let start = self.scopes.pop().unwrap_or(0);
        // Innermost first, so that a hidden local comes back before its own scope ends.
        for l in self.locals[start..].iter().rev() {
            match l.hides {
                Some(prev) => self.visible.insert(l.name.clone(), prev),
                None => self.visible.remove(&l.name),
            };
        }
        for l in self.locals.drain(start..) {
            if !l.used && matches!(l.kind, NameKind::Variable | NameKind::Constant) {
                self.diags.push(
                    Diagnostic::new(Code::W100, l.span, format!("{} `{}` is never used", l.kind.describe(), l.name))
                        .with_help("remove it, or use it"),
                );
            }
        }
    }

    pub(super) fn lookup(&self, name: &str) -> Option<Resolved> {
        if let Some(&i) = self.visible.get(name) {
            return Some(Resolved::Local(i));
        }
        if let Some(g) = self.globals.get(name) {
            return Some(Resolved::Global(*g));
        }
        builtins::lookup(name).map(Resolved::Builtin)
    }

    pub(super) fn decl_span(&self, r: Resolved) -> Option<Span> {
        match r {
            Resolved::Local(i) => Some(self.locals[i].span),
            Resolved::Global(g) => Some(global_name(&self.program.items[self.global_index(g)]).span),
            Resolved::Builtin(_) => None,
        }
    }

    /// Declares a local name, reporting E204 if one of that name is already visible.
    pub(super) fn declare(&mut self, name: &Ident, kind: NameKind, ty: Type) {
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
        let slot = self.locals.len() as u32;
        let decl = self.out.add_decl(Decl {
            name: name.name.clone(),
            kind,
            span: Some(name.span),
            ty: Some(ty),
            place: Place::Local(slot),
        });
        self.out.resolve(name, decl);
        let hides = self.visible.insert(name.name.clone(), self.locals.len());
        self.locals.push(Local { name: name.name.clone(), kind, ty, span: name.span, used: false, decl, hides });
    }

    /// Records what a name written in the program refers to.
    pub(super) fn record_use(&mut self, name: &Ident, r: Resolved) {
        let decl = match r {
            Resolved::Local(i) => Some(self.locals[i].decl),
            Resolved::Global(g) => self.global_decls[self.global_index(g)],
            Resolved::Builtin(b) => Some(self.builtin_decl(b)),
        };
        if let Some(d) = decl {
            self.out.resolve(name, d);
        }
    }

    /// The declaration standing for a built-in, made on its first use.
    fn builtin_decl(&mut self, b: Builtin) -> DeclId {
        let k = Builtin::ALL.iter().position(|x| *x == b).unwrap_or(0);
        if let Some(d) = self.builtin_decls[k] {
            return d;
        }
        let d = self.out.add_decl(Decl {
            name: b.name().to_string(),
            kind: NameKind::Builtin,
            span: None,
            ty: (b == Builtin::Home).then_some(Type::Joints),
            place: Place::Builtin(b),
        });
        self.builtin_decls[k] = Some(d);
        d
    }

    pub(super) fn mark_used(&mut self, r: Resolved) {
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

    pub(super) fn unknown_name(&mut self, name: &Ident) {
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
}
