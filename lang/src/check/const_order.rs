//! The top-level constants: the order their values are computed in (through the functions they
//! call too), their cycles (E200), and their types.

use super::walk::{collect_names, collect_names_block};
use super::{global_name, Checker, Global};
use crate::ast::*;
use crate::diag::Code;
use crate::types::Type;
use std::collections::{HashMap, HashSet};

impl Checker<'_> {
    // ---- top-level constants --------------------------------------------------------------

    /// Orders the top-level constants by their dependencies (through functions too), reports
    /// cycles, and type-checks each initializer in that order.
    pub(super) fn check_constants(&mut self) -> Vec<usize> {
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
                if let Some(d) = self.global_decls[i] {
                    self.out.decl_mut(d).ty = Some(ty);
                }
            }
        }
        order
    }

    pub(super) fn check_const_value(&mut self, c: &ConstDecl) -> Type {
        match &c.ty {
            Some(t) => {
                let want = self.resolve_type(t);
                let found = self.expr_for(&c.value, want);
                if !found.fits(want) {
                    let help = self.number_help(&c.value, want);
                    let d = self.mismatch(c.value.span, &want.to_string(), found);
                    d.labels.push(crate::diag::Label { span: t.span, message: format!("declared as {want} here") });
                    d.help = help;
                }
                want
            }
            None => self.expr(&c.value),
        }
    }
}
