//! The grammar as a whole (issue 20): generated syntax trees of every line form and expression
//! kind, printed as source and parsed back; a precedence oracle; mutants of generated and
//! example lines that never panic; the lexer's comment table against an independent scan.

use armc_lang::ast::*;
use armc_lang::lexer::{self, KEYWORDS};
use armc_lang::units::{Unit, SUFFIXES};
use armc_lang::{front_end, parser, Code, SourceFile, Span};
use proptest::prelude::*;
use proptest::strategy::Union;

// ---------------------------------------------------------------------------------------------
// Generated trees, each with the source text that writes it.

/// An expression with its text and its binding power as written (9: an atom; 8: a postfix
/// expression; 7: unary minus; 6: `*`-level; 5: `+`-level; 4: a comparison; 3: NOT; 2: AND; 1: OR).
#[derive(Clone, Debug)]
struct G {
    e: Expr,
    text: String,
    power: u8,
}

fn g(kind: ExprKind, text: String, power: u8) -> G {
    G { e: Expr::new(kind, Span::default()), text, power }
}

/// `x` as an operand that needs at least binding power `min`: in parentheses (in the tree too)
/// when it binds more loosely.
fn at_least(x: G, min: u8) -> G {
    if x.power >= min {
        x
    } else {
        let text = format!("({})", x.text);
        g(ExprKind::Paren(Box::new(x.e)), text, 9)
    }
}

fn is_reserved(w: &str) -> bool {
    KEYWORDS.iter().any(|(k, _)| k.eq_ignore_ascii_case(w)) || SUFFIXES.iter().any(|(s, _)| s.eq_ignore_ascii_case(w))
}

/// A name as written (any case) and as stored (lower-cased).
fn name() -> impl Strategy<Value = (String, Ident)> {
    "[a-zA-Z_][a-zA-Z0-9_]{0,7}"
        .prop_filter("not a keyword or a unit", |w| !is_reserved(w))
        .prop_map(|w| (w.clone(), Ident::new(w.to_ascii_lowercase(), Span::default())))
}

/// A number with any unit suffix; its value is what the lexer makes of the literal.
fn number() -> impl Strategy<Value = G> {
    let suffix = prop_oneof![Just(""), proptest::sample::select(SUFFIXES.iter().map(|(s, _)| *s).collect::<Vec<_>>())];
    (0u32..100_000, 0u32..4, suffix).prop_map(|(digits, decimals, suffix)| {
        let text = match decimals {
            0 => format!("{digits}{suffix}"),
            d => format!("{}.{:0>width$}{suffix}", digits / 10u32.pow(d), digits % 10u32.pow(d), width = d as usize),
        };
        let lexed = lexer::lex(&text);
        let Some((lexer::Tok::Number(v, u), _)) = lexed.tokens.first() else { panic!("{text} lexes as a number") };
        g(ExprKind::Number(*v, *u), text, 9)
    })
}

/// A string literal with escapes (`\"`, `\\`, `\n`) and text that looks like a comment.
fn string_literal() -> impl Strategy<Value = (String, String)> {
    proptest::collection::vec(
        prop_oneof![Just("a"), Just(" "), Just("//"), Just("\""), Just("\\"), Just("\n"), Just("é"), Just("x1")],
        0..6,
    )
    .prop_map(|parts| {
        let decoded: String = parts.concat();
        let mut text = String::from("\"");
        for c in decoded.chars() {
            match c {
                '"' => text.push_str("\\\""),
                '\\' => text.push_str("\\\\"),
                '\n' => text.push_str("\\n"),
                c => text.push(c),
            }
        }
        text.push('"');
        (text, decoded)
    })
}

fn atom() -> impl Strategy<Value = G> {
    prop_oneof![
        4 => number(),
        1 => any::<bool>().prop_map(|b| g(ExprKind::Bool(b), if b { "TRUE" } else { "false" }.into(), 9)),
        1 => string_literal().prop_map(|(text, s)| g(ExprKind::Str(s), text, 9)),
        4 => name().prop_map(|(w, id)| g(ExprKind::Name(id), w, 9)),
    ]
}

const BINARY: [(BinOp, &str, u8); 14] = [
    (BinOp::Or, "OR", 1),
    (BinOp::And, "and", 2),
    (BinOp::Eq, "=", 4),
    (BinOp::Ne, "<>", 4),
    (BinOp::Lt, "<", 4),
    (BinOp::Le, "<=", 4),
    (BinOp::Gt, ">", 4),
    (BinOp::Ge, ">=", 4),
    (BinOp::Add, "+", 5),
    (BinOp::Sub, "-", 5),
    (BinOp::Mul, "*", 6),
    (BinOp::Div, "/", 6),
    (BinOp::IntDiv, "DIV", 6),
    (BinOp::Mod, "mod", 6),
];

fn list_of(items: Vec<G>, trailing: bool) -> (Vec<Expr>, String) {
    let text = items.iter().map(|x| x.text.as_str()).collect::<Vec<_>>().join(", ");
    let text = if trailing && !items.is_empty() { format!("{text},") } else { text };
    (items.into_iter().map(|x| x.e).collect(), text)
}

fn expr() -> impl Strategy<Value = G> {
    atom().prop_recursive(5, 48, 4, |inner| {
        let inner2 = inner.clone();
        Union::new_weighted(vec![
            (
                6,
                (inner.clone(), proptest::sample::select(BINARY.to_vec()), inner.clone())
                    .prop_map(|(l, (op, sym, p), r)| {
                        // Left-associative, except comparisons, which do not chain.
                        let l = at_least(l, if p == 4 { p + 1 } else { p });
                        let r = at_least(r, p + 1);
                        let text = format!("{} {sym} {}", l.text, r.text);
                        let kind = ExprKind::Binary { op, lhs: Box::new(l.e), rhs: Box::new(r.e) };
                        g(kind, text, p)
                    })
                    .boxed(),
            ),
            (
                2,
                inner
                    .clone()
                    .prop_map(|x| {
                        let x = at_least(x, 7);
                        let text = format!("-{}", x.text);
                        g(ExprKind::Neg(Box::new(x.e)), text, 7)
                    })
                    .boxed(),
            ),
            (
                1,
                inner
                    .clone()
                    .prop_map(|x| {
                        let x = at_least(x, 3);
                        let text = format!("NOT {}", x.text);
                        g(ExprKind::Not(Box::new(x.e)), text, 3)
                    })
                    .boxed(),
            ),
            (
                1,
                inner
                    .clone()
                    .prop_map(|x| {
                        let text = format!("({})", x.text);
                        g(ExprKind::Paren(Box::new(x.e)), text, 9)
                    })
                    .boxed(),
            ),
            (
                2,
                (name(), proptest::collection::vec(inner.clone(), 0..4))
                    .prop_map(|((w, id), args)| {
                        // A call takes no trailing comma; a list literal may have one.
                        let (args, text) = list_of(args, false);
                        let text = format!("{w}({text})");
                        g(ExprKind::Call { name: id, args: args.into_boxed_slice() }, text, 9)
                    })
                    .boxed(),
            ),
            (
                1,
                (proptest::collection::vec(inner.clone(), 0..4), any::<bool>())
                    .prop_map(|(items, trailing)| {
                        let (items, text) = list_of(items, trailing);
                        g(ExprKind::List(items.into_boxed_slice()), format!("[{text}]"), 9)
                    })
                    .boxed(),
            ),
            (
                1,
                (inner.clone(), name())
                    .prop_map(|(base, (w, field))| {
                        // `5.x` would lex as the number `5.` with a unit `x`.
                        let number = matches!(base.e.kind, ExprKind::Number(..));
                        let base = at_least(base, if number { 10 } else { 8 });
                        let text = format!("{}.{w}", base.text);
                        g(ExprKind::Field { base: Box::new(base.e), field }, text, 8)
                    })
                    .boxed(),
            ),
            (
                1,
                (inner, inner2)
                    .prop_map(|(base, index)| {
                        let base = at_least(base, 8);
                        let text = format!("{}[{}]", base.text, index.text);
                        g(ExprKind::Index { base: Box::new(base.e), index: Box::new(index.e) }, text, 8)
                    })
                    .boxed(),
            ),
        ])
    })
}

/// A type as written (any case, with LIST OF) and as stored (upper-cased).
fn type_name() -> impl Strategy<Value = (String, TypeName)> {
    let base = prop_oneof![
        Just("pose".to_string()),
        Just("LENGTH".to_string()),
        Just("Speed".to_string()),
        Just("ACCEL".to_string()),
        Just("JOINTS".to_string()),
        name().prop_map(|(w, _)| w),
    ];
    (0usize..3, base).prop_map(|(lists, base)| {
        let text = format!("{}{base}", "list of ".repeat(lists));
        let stored = format!("{}{}", "LIST OF ".repeat(lists), base.to_ascii_uppercase());
        (text, TypeName { name: stored, span: Span::default() })
    })
}

/// A statement with its lines (without indentation).
#[derive(Clone, Debug)]
struct GS {
    s: Stmt,
    lines: Vec<String>,
}

fn stmt_of(kind: StmtKind, lines: Vec<String>) -> GS {
    GS { s: Stmt { kind, span: Span::default() }, lines }
}

fn one_line(kind: StmtKind, line: String) -> GS {
    stmt_of(kind, vec![line])
}

fn annotation() -> impl Strategy<Value = Option<(String, TypeName)>> {
    proptest::option::of(type_name())
}

fn decl_text(kw: &str, w: &str, ty: &Option<(String, TypeName)>, value: &G) -> String {
    match ty {
        Some((t, _)) => format!("{kw} {w}: {t} = {}", value.text),
        None => format!("{kw} {w} = {}", value.text),
    }
}

fn simple_stmt() -> impl Strategy<Value = GS> {
    let motion = (0usize..3, expr(), expr(), proptest::option::of(expr()), proptest::option::of(expr()))
        .prop_flat_map(|(k, via, target, speed, acc)| {
            (
                Just((k, via, target, speed, acc)),
                prop_oneof![Just(None), Just(Some(None)), expr().prop_map(|z| Some(Some(z)))],
                proptest::option::of(expr()),
            )
        })
        .prop_map(|((k, via, target, speed, acc), zone, wobj)| {
            let (kind, kw, speed_name) =
                [(MoveKind::Joint, "MOVJ", "VJ"), (MoveKind::Linear, "movl", "V"), (MoveKind::Circular, "MovC", "v")]
                    [k];
            let mut text = match kind {
                MoveKind::Circular => format!("{kw} {}, {}", via.text, target.text),
                MoveKind::Joint | MoveKind::Linear => format!("{kw} {}", target.text),
            };
            if let Some(s) = &speed {
                text += &format!(" {speed_name}={}", s.text);
            }
            if let Some(a) = &acc {
                text += &format!(" ACC={}", a.text);
            }
            let zone = match zone {
                None => None,
                Some(None) => {
                    text += " FINE";
                    Some(Zone::Fine(Span::default()))
                }
                Some(Some(z)) => {
                    text += &format!(" zone={}", z.text);
                    Some(Zone::Radius(z.e))
                }
            };
            if let Some(w) = &wobj {
                text += &format!(" WOBJ={}", w.text);
            }
            let mv = Move {
                kind,
                via: (kind == MoveKind::Circular).then_some(via.e),
                target: target.e,
                speed: speed.map(|s| s.e),
                acc: acc.map(|a| a.e),
                zone,
                wobj: wobj.map(|w| w.e),
            };
            one_line(StmtKind::Move(Box::new(mv)), text)
        });
    prop_oneof![
        (name(), annotation(), expr()).prop_map(|((w, id), ty, v)| {
            let line = decl_text("VAR", &w, &ty, &v);
            one_line(StmtKind::Var { name: id, ty: ty.map(|t| t.1), value: Box::new(v.e) }, line)
        }),
        (name(), annotation(), expr()).prop_map(|((w, id), ty, v)| {
            let line = decl_text("const", &w, &ty, &v);
            one_line(
                StmtKind::Const(Box::new(ConstDecl {
                    name: id,
                    ty: ty.map(|t| t.1),
                    value: v.e,
                    span: Span::default(),
                })),
                line,
            )
        }),
        (name(), expr()).prop_map(|((w, id), v)| {
            let line = format!("{w} = {}", v.text);
            one_line(StmtKind::Assign { target: id, value: Box::new(v.e) }, line)
        }),
        (name(), expr(), expr()).prop_map(|((w, id), i, v)| {
            let line = format!("{w}[{}] = {}", i.text, v.text);
            one_line(StmtKind::AssignIndex { target: id, index: Box::new(i.e), value: Box::new(v.e) }, line)
        }),
        (name(), proptest::collection::vec(expr(), 0..4)).prop_map(|((w, id), args)| {
            let (args, text) = list_of(args, false);
            one_line(StmtKind::Call { name: id, args }, format!("{w}({text})"))
        }),
        Just(one_line(StmtKind::Break, "BREAK".into())),
        Just(one_line(StmtKind::Continue, "continue".into())),
        proptest::option::of(expr()).prop_map(|v| match v {
            Some(v) => one_line(StmtKind::Return(Some(Box::new(v.e))), format!("RETURN {}", v.text)),
            None => one_line(StmtKind::Return(None), "RETURN".into()),
        }),
        motion,
        expr().prop_map(|v| one_line(StmtKind::Speed(Box::new(v.e)), format!("SPEED {}", v.text))),
        expr().prop_map(|v| one_line(StmtKind::Accel(Box::new(v.e)), format!("ACCEL {}", v.text))),
        any::<bool>().prop_map(|on| one_line(StmtKind::Magnet(on), if on { "MAGNET ON" } else { "magnet off" }.into())),
        expr().prop_map(|v| one_line(StmtKind::Wait(Box::new(v.e)), format!("WAIT {}", v.text))),
        proptest::collection::vec(expr(), 1..4).prop_map(|vs| {
            let (vs, text) = list_of(vs, false);
            one_line(StmtKind::Print(vs), format!("PRINT {text}"))
        }),
        (expr(), proptest::option::of(expr())).prop_map(|(c, m)| {
            let line = match &m {
                Some(m) => format!("ASSERT {}, {}", c.text, m.text),
                None => format!("ASSERT {}", c.text),
            };
            one_line(StmtKind::Assert { cond: Box::new(c.e), message: m.map(|m| Box::new(m.e)) }, line)
        }),
    ]
}

fn indented(body: &[GS]) -> Vec<String> {
    body.iter().flat_map(|s| s.lines.iter().map(|l| format!("  {l}"))).collect()
}

fn stmt() -> impl Strategy<Value = GS> {
    simple_stmt().prop_recursive(3, 24, 3, |inner| {
        let body = proptest::collection::vec(inner, 0..3);
        prop_oneof![
            (proptest::collection::vec((expr(), body.clone()), 1..3), proptest::option::of(body.clone())).prop_map(
                |(branches, otherwise)| {
                    let mut lines = Vec::new();
                    for (i, (c, b)) in branches.iter().enumerate() {
                        lines.push(format!("{} {} THEN", if i == 0 { "IF" } else { "ELSEIF" }, c.text));
                        lines.extend(indented(b));
                    }
                    if let Some(o) = &otherwise {
                        lines.push("ELSE".into());
                        lines.extend(indented(o));
                    }
                    lines.push("END".into());
                    let branches =
                        branches.into_iter().map(|(c, b)| (c.e, b.into_iter().map(|s| s.s).collect())).collect();
                    let otherwise = otherwise.map(|o| o.into_iter().map(|s| s.s).collect());
                    stmt_of(StmtKind::If { branches, otherwise }, lines)
                }
            ),
            (expr(), body.clone()).prop_map(|(c, b)| {
                let mut lines = vec![format!("WHILE {} DO", c.text)];
                lines.extend(indented(&b));
                lines.push("END".into());
                stmt_of(StmtKind::While { cond: c.e, body: b.into_iter().map(|s| s.s).collect() }, lines)
            }),
            (name(), expr(), expr(), proptest::option::of(expr()), body.clone()).prop_map(
                |((w, var), from, to, step, b)| {
                    let mut head = format!("FOR {w} = {} TO {}", from.text, to.text);
                    if let Some(s) = &step {
                        head += &format!(" STEP {}", s.text);
                    }
                    let mut lines = vec![format!("{head} DO")];
                    lines.extend(indented(&b));
                    lines.push("end".into());
                    let kind = StmtKind::For {
                        var,
                        from: Box::new(from.e),
                        to: Box::new(to.e),
                        step: step.map(|s| Box::new(s.e)),
                        body: b.into_iter().map(|s| s.s).collect(),
                    };
                    stmt_of(kind, lines)
                }
            ),
            body.prop_map(|b| {
                let mut lines = vec!["LOOP".to_string()];
                lines.extend(indented(&b));
                lines.push("END".into());
                stmt_of(StmtKind::Loop { body: b.into_iter().map(|s| s.s).collect() }, lines)
            }),
        ]
    })
}

fn routine() -> impl Strategy<Value = (Item, Vec<String>)> {
    let params = proptest::collection::vec((name(), type_name()), 0..3);
    (any::<bool>(), name(), params, type_name(), proptest::collection::vec(stmt(), 0..4)).prop_map(
        |(is_func, (w, id), params, (rt, ret), body)| {
            let ps: Vec<String> = params.iter().map(|((pw, _), (t, _))| format!("{pw}: {t}")).collect();
            let head = if is_func {
                format!("FUNC {w}({}): {rt}", ps.join(", "))
            } else {
                format!("proc {w}({})", ps.join(", "))
            };
            let mut lines = vec![head];
            lines.extend(indented(&body));
            lines.push("END".into());
            let routine = Routine {
                kind: if is_func { RoutineKind::Func } else { RoutineKind::Proc },
                name: id,
                params: params.into_iter().map(|((_, name), (_, ty))| Param { name, ty }).collect(),
                ret: is_func.then_some(ret),
                body: body.into_iter().map(|s| s.s).collect(),
                span: Span::default(),
                header_ok: true,
            };
            (Item::Routine(routine), lines)
        },
    )
}

fn program() -> impl Strategy<Value = (Program, String)> {
    let item = prop_oneof![
        3 => routine(),
        1 => (name(), annotation(), expr()).prop_map(|((w, id), ty, v)| {
            let line = decl_text("CONST", &w, &ty, &v);
            (Item::Const(ConstDecl { name: id, ty: ty.map(|t| t.1), value: v.e, span: Span::default() }), vec![line])
        }),
    ];
    (
        proptest::option::of(name()),
        proptest::option::of(string_literal()),
        proptest::option::of(string_literal()),
        proptest::collection::vec(item, 0..4),
    )
        .prop_map(|(pname, robot, scene, items)| {
            let mut lines = vec!["// a generated program".to_string()];
            let mut p = Program::default();
            if let Some((w, id)) = pname {
                lines[0] = format!("PROGRAM {w} // named");
                p.name = Some(id);
            }
            if let Some((text, s)) = robot {
                lines.push(format!("ROBOT {text}"));
                p.robot = Some((s, Span::default()));
            }
            if let Some((text, s)) = scene {
                lines.push(format!("SCENE {text}"));
                p.scene = Some((s, Span::default()));
            }
            for (item, text) in items {
                lines.push(String::new());
                lines.extend(text);
                p.items.push(item);
            }
            (p, lines.join("\n") + "\n")
        })
}

// ---------------------------------------------------------------------------------------------
// Comparing trees with spans and ids ignored.

fn erase_expr(e: &mut Expr) {
    e.span = Span::default();
    e.id = ExprId::default();
    e.for_each_part_mut(erase_part);
}

fn erase_name(n: &mut Ident) {
    n.span = Span::default();
    n.id = NameId::default();
}

fn erase_part(p: PartMut<'_>) {
    match p {
        PartMut::Expr(e) => erase_expr(e),
        PartMut::Name(n) => erase_name(n),
        PartMut::Block(b) => for_each_stmt_mut(b, &mut erase_stmt),
    }
}

fn erase_stmt(s: &mut Stmt) {
    s.span = Span::default();
    if let StmtKind::Const(c) = &mut s.kind {
        c.span = Span::default();
    }
    if let StmtKind::Const(c) = &mut s.kind {
        if let Some(t) = &mut c.ty {
            t.span = Span::default();
        }
    }
    if let StmtKind::Var { ty: Some(t), .. } = &mut s.kind {
        t.span = Span::default();
    }
    if let StmtKind::Move(m) = &mut s.kind {
        if let Some(Zone::Fine(sp)) = &mut m.zone {
            *sp = Span::default();
        }
    }
    // Only this statement's own parts: the walk over the blocks visits the nested statements.
    s.for_each_part_mut(|p| match p {
        PartMut::Expr(e) => erase_expr(e),
        PartMut::Name(n) => erase_name(n),
        PartMut::Block(_) => {}
    });
}

fn erase(p: &mut Program) {
    if let Some(n) = &mut p.name {
        erase_name(n);
    }
    for s in [&mut p.robot, &mut p.scene].into_iter().flatten() {
        s.1 = Span::default();
    }
    for item in &mut p.items {
        match item {
            Item::Const(c) => {
                erase_name(&mut c.name);
                erase_expr(&mut c.value);
                c.span = Span::default();
                if let Some(t) = &mut c.ty {
                    t.span = Span::default();
                }
            }
            Item::Routine(r) => {
                erase_name(&mut r.name);
                r.span = Span::default();
                for prm in &mut r.params {
                    erase_name(&mut prm.name);
                    prm.ty.span = Span::default();
                }
                if let Some(t) = &mut r.ret {
                    t.span = Span::default();
                }
                for_each_stmt_mut(&mut r.body, &mut erase_stmt);
            }
        }
    }
    p.expr_count = 0;
    p.name_count = 0;
}

fn parse_src(src: &str) -> parser::Parsed {
    let lexed = lexer::lex(src);
    parser::parse(src, &lexed)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Every line form and expression kind, nested blocks and every unit suffix: the printed
    /// program parses back to the tree it was printed from.
    #[test]
    fn printed_programs_parse_back_to_their_tree((tree, src) in program()) {
        let parsed = parse_src(&src);
        let syntax: Vec<_> = parsed.diagnostics.iter().filter(|d| d.code.as_str().starts_with("E1")).collect();
        prop_assert!(syntax.is_empty(), "{src}\n{syntax:?}");
        let mut got = parsed.program;
        erase(&mut got);
        let mut want = tree;
        erase(&mut want);
        prop_assert_eq!(got, want, "{}", src);
    }
}

// ---------------------------------------------------------------------------------------------
// Precedence: flat token sequences evaluated by a reference precedence climber written from
// docs/language.md's table, and by walking the tree the parser makes of them.

/// The value of an expression, booleans as 1 and 0: both evaluators use the same arithmetic, so
/// they differ only in the structure they give the tokens.
fn apply(op: &str, a: f64, b: f64) -> f64 {
    let t = |x: bool| if x { 1.0 } else { 0.0 };
    match op {
        "OR" => t(a != 0.0 || b != 0.0),
        "AND" => t(a != 0.0 && b != 0.0),
        "=" => t(a == b),
        "<>" => t(a != b),
        "<" => t(a < b),
        "<=" => t(a <= b),
        ">" => t(a > b),
        ">=" => t(a >= b),
        "+" => a + b,
        "-" => a - b,
        "*" => a * b,
        "/" => a / b,
        "DIV" => (a / b).trunc(),
        "MOD" => a % b,
        other => panic!("no operator {other}"),
    }
}

/// The precedence of a binary operator, loosest first, as docs/language.md gives it: OR; AND;
/// (NOT); comparisons; `+ -`; `* / MOD DIV`.
fn precedence(op: &str) -> Option<u8> {
    Some(match op {
        "OR" => 1,
        "AND" => 2,
        "=" | "<>" | "<" | "<=" | ">" | ">=" => 4,
        "+" | "-" => 5,
        "*" | "/" | "MOD" | "DIV" => 6,
        _ => return None,
    })
}

/// A precedence climber over the tokens: `None` for a syntax error (comparisons do not chain).
struct Reference<'a> {
    toks: &'a [String],
    at: usize,
}

impl<'a> Reference<'a> {
    fn peek(&self) -> Option<&'a str> {
        self.toks.get(self.at).map(String::as_str)
    }

    fn operand(&mut self) -> Option<f64> {
        match self.peek()? {
            "-" => {
                self.at += 1;
                Some(-self.operand()?) // unary minus binds tighter than every binary operator
            }
            "NOT" => {
                self.at += 1;
                let v = self.climb(3)?; // NOT takes everything down to comparisons
                Some(if v == 0.0 { 1.0 } else { 0.0 })
            }
            "(" => {
                self.at += 1;
                let v = self.climb(1)?;
                (self.peek()? == ")").then_some(())?;
                self.at += 1;
                Some(v)
            }
            n => {
                self.at += 1;
                n.parse().ok()
            }
        }
    }

    fn climb(&mut self, min: u8) -> Option<f64> {
        let mut lhs = self.operand()?;
        let mut last_comparison = false;
        while let Some(op) = self.peek().map(str::to_string) {
            let Some(p) = precedence(&op) else { break };
            if p < min {
                break;
            }
            if p == 4 && last_comparison {
                return None; // `a < b < c`
            }
            self.at += 1;
            let rhs = self.climb(p + 1)?;
            lhs = apply(&op, lhs, rhs);
            last_comparison = p == 4;
        }
        Some(lhs)
    }
}

fn eval_tree(e: &Expr) -> f64 {
    match &e.kind {
        ExprKind::Number(v, _) => *v,
        ExprKind::Paren(x) => eval_tree(x),
        ExprKind::Neg(x) => -eval_tree(x),
        ExprKind::Not(x) => {
            if eval_tree(x) == 0.0 {
                1.0
            } else {
                0.0
            }
        }
        ExprKind::Binary { op, lhs, rhs } => apply(op.symbol(), eval_tree(lhs), eval_tree(rhs)),
        other @ (ExprKind::Bool(_)
        | ExprKind::Str(_)
        | ExprKind::Name(_)
        | ExprKind::Call { .. }
        | ExprKind::Field { .. }
        | ExprKind::List(_)
        | ExprKind::Index { .. }
        | ExprKind::Error) => panic!("not arithmetic: {other:?}"),
    }
}

/// A flat sequence: operands (numbers, prefixed by `-`, or NOT where only AND, OR or the start
/// precede it; or a parenthesised sequence) joined by any binary operator.
fn sequence() -> impl Strategy<Value = Vec<String>> {
    let ops = ["OR", "AND", "=", "<>", "<", "<=", ">", ">=", "+", "-", "*", "/", "MOD", "DIV"];
    let leaf = (0u8..3, 1u32..20).prop_map(|(minus, n)| {
        let mut v: Vec<String> = (0..minus).map(|_| "-".to_string()).collect();
        v.push(n.to_string());
        v
    });
    let operand = leaf.prop_recursive(3, 30, 5, move |inner| {
        (proptest::collection::vec((proptest::sample::select(ops.to_vec()), any::<bool>(), inner.clone()), 0..5), inner)
            .prop_map(|(rest, first)| {
                let mut v = vec!["(".to_string()];
                v.extend(first);
                for (op, not, operand) in rest {
                    v.push(op.to_string());
                    if not && matches!(op, "AND" | "OR") {
                        v.push("NOT".into());
                    }
                    v.extend(operand);
                }
                v.push(")".into());
                v
            })
    });
    (
        any::<bool>(),
        proptest::collection::vec((proptest::sample::select(ops.to_vec()), any::<bool>(), operand.clone()), 0..6),
        operand,
    )
        .prop_map(|(not, rest, first)| {
            let mut v = Vec::new();
            if not {
                v.push("NOT".to_string());
            }
            v.extend(first);
            for (op, not, operand) in rest {
                v.push(op.to_string());
                if not && matches!(op, "AND" | "OR") {
                    v.push("NOT".into());
                }
                v.extend(operand);
            }
            v
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn precedence_agrees_with_the_reference_evaluator(toks in sequence()) {
        let text = toks.join(" ");
        let src = format!("PROC main()\n  x = {text}\nEND\n");
        let parsed = parse_src(&src);
        let reference = {
            let mut r = Reference { toks: &toks, at: 0 };
            r.climb(1).filter(|_| r.at == toks.len())
        };
        let syntax_error = parsed.diagnostics.iter().any(|d| d.code == Code::E100);
        match reference {
            None => prop_assert!(syntax_error, "{text}: the reference refuses it, the parser took it"),
            Some(want) => {
                prop_assert!(!syntax_error, "{text}: {:?}", parsed.diagnostics);
                let Some(Item::Routine(r)) = parsed.program.items.first() else { panic!("{src}") };
                let StmtKind::Assign { value, .. } = &r.body[0].kind else { panic!("{src}") };
                let got = eval_tree(value);
                prop_assert!(got == want || (got.is_nan() && want.is_nan()), "{text}: tree {got}, reference {want}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Mutants: a token deleted, doubled or swapped never panics; the line parses or gives an E1xx;
// every span is inside the file and on a character boundary.

fn check_mutant(src: &str) -> Result<(), TestCaseError> {
    let front = front_end(&SourceFile::new("m.arm", src));
    for d in &front.diagnostics {
        for span in d.span.iter().chain(d.labels.iter().map(|l| &l.span)) {
            prop_assert!(span.start <= span.end && span.end <= src.len(), "{src:?}: {d:?}");
            prop_assert!(src.is_char_boundary(span.start) && src.is_char_boundary(span.end), "{src:?}: {d:?}");
        }
    }
    let broken = front.program.items.iter().any(|i| match i {
        Item::Routine(r) => {
            let mut any = !r.header_ok;
            for_each_stmt(&r.body, &mut |s| any |= matches!(s.kind, StmtKind::Broken(_)));
            any
        }
        Item::Const(_) => false,
    });
    if broken {
        prop_assert!(front.diagnostics.iter().any(|d| d.code.as_str().starts_with("E1")), "{src:?}");
    }
    Ok(())
}

/// The tokens of each line of a program, as text.
fn token_lines(src: &str) -> Vec<Vec<String>> {
    let lexed = lexer::lex(src);
    let mut lines = vec![Vec::new()];
    for (t, s) in &lexed.tokens {
        if *t == lexer::Tok::Newline {
            lines.push(Vec::new());
        } else if let Some(l) = lines.last_mut() {
            l.push(src[s.start..s.end].to_string());
        }
    }
    lines.retain(|l| !l.is_empty());
    lines
}

/// A token deleted, doubled or swapped with the next, at every place of the line (`every` 1) or
/// at every `every`-th place.
fn mutants(line: &[String], every: usize) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for j in (0..line.len()).step_by(every) {
        let mut deleted = line.to_vec();
        deleted.remove(j);
        let mut doubled = line.to_vec();
        doubled.insert(j, line[j].clone());
        let mut swapped = line.to_vec();
        swapped.swap(j, (j + 1).min(line.len() - 1));
        out.extend([deleted, doubled, swapped]);
    }
    out
}

/// A mutant line in a procedure, and as a file of its own.
fn mutant_sources(line: &[String]) -> [String; 2] {
    let text = line.join(" ");
    [format!("PROC main()\n  {text}\n  MOVJ HOME\nEND\n"), format!("{text}\n")]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn mutants_of_generated_lines_never_panic((_, src) in program()) {
        for line in token_lines(&src).iter().take(10) {
            for m in mutants(line, line.len().div_ceil(8)) {
                for s in mutant_sources(&m) {
                    check_mutant(&s)?;
                }
            }
        }
    }
}

fn corpus() -> Vec<String> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let mut files = Vec::new();
    for dir in ["examples", "examples/errors", "tests/fixtures"] {
        for entry in std::fs::read_dir(format!("{root}/{dir}")).expect("the examples are there").flatten() {
            if entry.path().extension().is_some_and(|e| e == "arm") {
                files.push(std::fs::read_to_string(entry.path()).expect("readable"));
            }
        }
    }
    assert!(files.len() > 20, "the examples are found");
    files
}

#[test]
fn mutants_of_example_lines_never_panic() {
    let mut seen = std::collections::HashSet::new();
    for src in corpus() {
        for line in token_lines(&src) {
            for m in mutants(&line, 1) {
                if seen.insert(m.clone()) {
                    for s in mutant_sources(&m) {
                        check_mutant(&s).unwrap_or_else(|e| panic!("{e}"));
                    }
                }
            }
        }
    }
    assert!(seen.len() > 1000, "{} mutants", seen.len());
}

// ---------------------------------------------------------------------------------------------
// The comment table against an independent scan of each line for `//` outside strings.

/// Where each line's comment starts and ends (its `\r` left out), scanning strings with their
/// escapes; a string still open at the end of its line ends there.
fn scan_comments(src: &str) -> Vec<Span> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in src.split_inclusive('\n') {
        let body = line.strip_suffix('\n').unwrap_or(line);
        let b = body.as_bytes();
        let (mut i, mut in_string) = (0, false);
        while i < b.len() {
            match (in_string, b[i]) {
                (true, b'\\') => i += 1,
                (true, b'"') | (false, b'"') => in_string = !in_string,
                (false, b'/') if b.get(i + 1) == Some(&b'/') => {
                    let text = body[i..].trim_end_matches('\r');
                    out.push(Span::new(offset + i, offset + i + text.len()));
                    break;
                }
                _ => {}
            }
            i += 1;
        }
        offset += line.len();
    }
    out
}

fn comment_line() -> impl Strategy<Value = String> {
    let piece = prop_oneof![
        Just("MOVJ HOME".to_string()),
        Just(" ".to_string()),
        Just("x = 1 / 2".to_string()),
        Just("// note".to_string()),
        Just("/".to_string()),
        Just("é".to_string()),
        Just("\r".to_string()),
        string_literal().prop_map(|(t, _)| t),
        Just("\"open // not closed".to_string()),
        Just("(".to_string()),
    ];
    proptest::collection::vec(piece, 0..6).prop_map(|p| p.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    #[test]
    fn the_comment_table_matches_a_line_scan(lines in proptest::collection::vec(comment_line(), 0..8)) {
        let src = lines.join("\n");
        let lexed = lexer::lex(&src);
        prop_assert_eq!(&lexed.comments, &scan_comments(&src), "{:?}", src);
        for c in &lexed.comments {
            prop_assert!(src[c.start..c.end].starts_with("//"));
        }
    }
}

#[test]
fn comments_keep_their_place_and_strings_keep_their_slashes() {
    let src = "PROGRAM p // named\nPROC main() // the start\n  PRINT \"a // b\", \"c\\\"//\" // said\nEND";
    let lexed = lexer::lex(src);
    let texts: Vec<&str> = lexed.comments.iter().map(|c| &src[c.start..c.end]).collect();
    assert_eq!(texts, ["// named", "// the start", "// said"]);
    assert_eq!(lexed.strings, ["a // b", "c\"//"]);
    // The parser does not see them.
    assert!(parse_src(src).diagnostics.is_empty());
}

#[test]
fn every_unit_suffix_lexes_as_its_unit() {
    for (suffix, unit) in SUFFIXES {
        let text = format!("2{suffix}");
        let lexed = lexer::lex(&text);
        assert!(matches!(lexed.tokens[0].0, lexer::Tok::Number(_, u) if u == unit), "{text}");
        assert_ne!(unit, Unit::None);
    }
}

// ---------------------------------------------------------------------------------------------
// Corners of the expression grammar that generated trees do not reach (a prefix operator where
// its binding power is lower than the operator before it), pinned as s-expressions.

fn sexp(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(v, _) => format!("{v}"),
        ExprKind::Name(n) => n.name.clone(),
        ExprKind::Paren(x) => sexp(x),
        ExprKind::Neg(x) => format!("(- {})", sexp(x)),
        ExprKind::Not(x) => format!("(NOT {})", sexp(x)),
        ExprKind::Binary { op, lhs, rhs } => format!("({} {} {})", op.symbol(), sexp(lhs), sexp(rhs)),
        ExprKind::Field { base, field } => format!("(. {} {})", sexp(base), field.name),
        ExprKind::Index { base, index } => format!("([] {} {})", sexp(base), sexp(index)),
        ExprKind::Call { name, args } => {
            format!("({}{})", name.name, args.iter().map(|a| format!(" {}", sexp(a))).collect::<String>())
        }
        other @ (ExprKind::Bool(_) | ExprKind::Str(_) | ExprKind::List(_) | ExprKind::Error) => format!("{other:?}"),
    }
}

#[test]
fn prefix_operators_after_tighter_operators() {
    for (text, want) in [
        ("a * NOT b + c", "(* a (NOT (+ b c)))"),
        ("a = NOT b = c", "(= a (NOT (= b c)))"),
        ("a + NOT b AND c", "(AND (+ a (NOT b)) c)"),
        ("- NOT a = b", "(- (NOT (= a b)))"),
        ("NOT a = b AND c", "(AND (NOT (= a b)) c)"),
        ("- -a.b[1] * c", "(* (- (- ([] (. a b) 1))) c)"),
        ("a - -b - c", "(- (- a (- b)) c)"),
        ("NOT NOT a OR b", "(OR (NOT (NOT a)) b)"),
        ("a < b + c * d", "(< a (+ b (* c d)))"),
        ("f(a)[2].x", "(. ([] (f a) 2) x)"),
    ] {
        let src = format!("PROC main()\n  x = {text}\nEND\n");
        let parsed = parse_src(&src);
        assert!(parsed.diagnostics.is_empty(), "{text}: {:?}", parsed.diagnostics);
        let Some(Item::Routine(r)) = parsed.program.items.first() else { panic!("{src}") };
        let StmtKind::Assign { value, .. } = &r.body[0].kind else { panic!("{src}") };
        assert_eq!(sexp(value), want, "{text}");
    }
    for text in ["a < b < c", "a = b <> c", "NOT a < b > c"] {
        let parsed = parse_src(&format!("PROC main()\n  x = {text}\nEND\n"));
        assert!(parsed.diagnostics.iter().any(|d| d.code == Code::E100), "{text} chains comparisons");
    }
}
