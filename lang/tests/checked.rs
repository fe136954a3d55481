//! What the checker hands over: hover- and go-to-definition-like queries on a small program
//! return the right declaration span, kind and type, and every expression has its type.

use armc_lang::ast::{ExprKind, Item, RoutineKind, StmtKind};
use armc_lang::builtins::Builtin;
use armc_lang::check::{NameKind, Place};
use armc_lang::types::Type;
use armc_lang::{front_end, SourceFile, Span};

const SRC: &str = "\
PROGRAM hover
CONST lift = 40mm
FUNC up(p: POSE): POSE
  RETURN OFFS(p, 0mm, 0mm, lift)
END
PROC main()
  VAR target = up(POSE(200mm, 0mm, 100mm))
  FOR i = 1 TO 3 DO
    target = OFFS(target, 1mm, 0mm, 0mm)
    MOVJ target
  END
  MOVJ HOME
END
";

/// The span of the name that starts the `n`th (0-based) occurrence of `pattern` in [`SRC`].
fn at(pattern: &str, n: usize) -> Span {
    let start = SRC.match_indices(pattern).nth(n).unwrap_or_else(|| panic!("{pattern} #{n}")).0;
    let len = pattern.find(|c: char| !c.is_ascii_alphanumeric()).unwrap_or(pattern.len());
    Span::new(start, start + len)
}

#[test]
fn hover_and_definition_queries() {
    let front = front_end(&SourceFile::new("t.arm", SRC));
    assert!(front.diagnostics.is_empty(), "{:?}", front.diagnostics);
    let c = &front.checked;
    let hover = |word: &str, n: usize| {
        let span = at(word, n);
        let (found, d) = c.resolution_at(span.end - 1).unwrap_or_else(|| panic!("nothing at {word} #{n}"));
        assert_eq!(found, span, "{word} #{n}");
        d.clone()
    };

    // `lift` used in the FUNC: a top-level constant of type LENGTH, declared on line 2.
    let d = hover("lift", 1);
    assert_eq!(
        (d.kind, d.span, d.ty, d.place),
        (NameKind::Constant, Some(at("lift", 0)), Some(Type::LENGTH), Place::Item(0))
    );
    assert_eq!(c.definition_of(at("lift", 1)), Some(at("lift", 0)));
    // `p` in the body: a parameter of type POSE, the routine's first slot.
    let d = hover("p,", 0);
    assert_eq!(
        (d.kind, d.span, d.ty, d.place),
        (NameKind::Parameter, Some(at("p:", 0)), Some(Type::Pose), Place::Local(0))
    );
    // `up(...)`: a function returning POSE.
    let d = hover("up(POSE", 0);
    assert_eq!((d.kind, d.ty, d.span), (NameKind::Routine(RoutineKind::Func), Some(Type::Pose), Some(at("up", 0))));
    // `target` assigned and moved to: the variable declared on line 7.
    for n in 1..4 {
        let d = hover("target", n);
        assert_eq!((d.kind, d.span, d.ty), (NameKind::Variable, Some(at("target", 0)), Some(Type::Pose)), "#{n}");
    }
    // A declaration's own name resolves to itself.
    assert_eq!(hover("target", 0).span, Some(at("target", 0)));
    // `i`: a loop variable of type NUMBER, after `target` in main's slots.
    let d = hover("i =", 0);
    assert_eq!((d.kind, d.ty, d.place), (NameKind::LoopVariable, Some(Type::NUMBER), Place::Local(1)));
    // Built-ins: no declaration span; HOME has a type, OFFS's result depends on its arguments.
    let d = hover("HOME", 0);
    assert_eq!(
        (d.kind, d.span, d.ty, d.place),
        (NameKind::Builtin, None, Some(Type::Joints), Place::Builtin(Builtin::Home))
    );
    let d = hover("OFFS", 1);
    assert_eq!((d.kind, d.ty, d.place), (NameKind::Builtin, None, Place::Builtin(Builtin::Offs)));
    assert_eq!(c.definition_of(at("OFFS", 1)), None);
    // Between names: nothing.
    assert!(c.resolution_at(at("RETURN", 0).start).is_none());
    assert_eq!(c.definition_of(Span::new(at("lift", 1).start, at("lift", 1).end - 1)), None);
}

#[test]
fn every_expression_has_its_type() {
    let front = front_end(&SourceFile::new("t.arm", SRC));
    let c = &front.checked;
    let Item::Routine(up) = &front.program.items[1] else { panic!() };
    let StmtKind::Return(Some(ret)) = &up.body[0].kind else { panic!() };
    assert_eq!(c.type_of(ret), Type::Pose);
    let ExprKind::Call { name, args } = &ret.kind else { panic!() };
    assert_eq!(c.resolution(name).map(|d| d.place), Some(Place::Builtin(Builtin::Offs)));
    let types: Vec<Type> = args.iter().map(|a| c.type_of(a)).collect();
    assert_eq!(types, [Type::Pose, Type::LENGTH, Type::LENGTH, Type::LENGTH]);
    // Expressions inside loops and conditions too.
    let Item::Routine(main) = &front.program.items[2] else { panic!() };
    let StmtKind::For { from, body, .. } = &main.body[1].kind else { panic!() };
    assert_eq!(c.type_of(from), Type::NUMBER);
    let StmtKind::Assign { value, .. } = &body[0].kind else { panic!() };
    assert_eq!(c.type_of(value), Type::Pose);
}

/// The parser numbers each line as it parses it. On a program without errors that gives exactly
/// the ids a whole-tree numbering gives; on any program, ids are unique and below the counts the
/// checker sizes its tables by (lines the block builder drops leave gaps, nothing worse).
#[test]
fn the_parser_numbers_every_node_once() {
    let dirs = [
        concat!(env!("CARGO_MANIFEST_DIR"), "/../examples"),
        concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/errors"),
    ];
    let (mut seen, mut total) = (0, 0);
    for dir in dirs {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().and_then(|e| e.to_str()) != Some("arm") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let front = front_end(&SourceFile::new(path.display().to_string(), text));
            let parsed = front.program;
            let mut renumbered = parsed.clone();
            renumbered.number();
            if !front.diagnostics.iter().any(|d| d.is_error()) {
                assert_eq!(parsed, renumbered, "{}", path.display());
            }
            let dbg = format!("{parsed:?}");
            for (what, count) in [("ExprId(", parsed.expr_count), ("NameId(", parsed.name_count)] {
                let mut ids: Vec<u32> =
                    dbg.split(what).skip(1).map(|rest| rest[..rest.find(')').unwrap()].parse().unwrap()).collect();
                let n = ids.len();
                total += n;
                ids.sort_unstable();
                ids.dedup();
                assert_eq!(ids.len(), n, "{}: every {what}..) once", path.display());
                assert!(ids.iter().all(|id| *id < count), "{}: {what}..) below {count}", path.display());
            }
            seen += 1;
        }
    }
    assert!(seen > 10 && total > 1000, "{seen} examples, {total} ids");
}
