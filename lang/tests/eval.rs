//! Evaluation and the static motion checks: one test per E3xx / E4xx code on a small program
//! (code and line), plus the evaluation rules of docs/language.md ('Types, units and
//! expressions', 'Control flow', 'How a program runs at compile time').

use armc_lang::motion::{MotionKind, MotionProgram};
use armc_lang::{compile, eval, Code, Compiled, RobotChoice, SourceFile};

fn run_with(src: &str, max_steps: u64) -> (Compiled, SourceFile) {
    let file = SourceFile::new("t.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options { max_steps });
    (c, file)
}

fn diags(src: &str) -> Vec<(Code, usize)> {
    let (c, file) = run_with(src, eval::DEFAULT_MAX_STEPS);
    c.diagnostics.iter().map(|d| (d.code, d.span.map(|s| file.line_of(s.start)).unwrap_or(0))).collect()
}

fn program(src: &str) -> MotionProgram {
    let (c, _) = run_with(src, eval::DEFAULT_MAX_STEPS);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    c.motion_program().unwrap().clone()
}

fn prints(src: &str) -> Vec<String> {
    program(src).printed().map(str::to_owned).collect()
}

fn in_main(body: &str) -> String {
    format!("PROC main()\n{body}\nEND\n")
}

#[track_caller]
fn assert_only(src: &str, expected: &[(Code, usize)]) {
    assert_eq!(diags(src), expected, "\n{src}");
}

#[test]
fn e300_unreachable_targets() {
    assert_only(&in_main("  MOVJ POSE(400mm, 0mm, 100mm)"), &[(Code::E300, 2)]);
    assert_only(&in_main("  MOVL POSE(90mm, 0mm, 92mm)"), &[(Code::E300, 2)]);
    let (c, _) = run_with(&in_main("  MOVJ POSE(400mm, 0mm, 100mm)"), 1000);
    assert!(c.diagnostics[0].message.contains("too far"), "{}", c.diagnostics[0].message);
}

#[test]
fn e301_limits_name_the_limit_and_the_amount() {
    let src = in_main("  MOVJ POSE(200mm, 0mm, 20mm)");
    assert_only(&src, &[(Code::E301, 2)]);
    let (c, _) = run_with(&src, 1000);
    let m = &c.diagnostics[0].message;
    assert!(m.contains("j2") && m.contains("8.75° below its minimum"), "{m}");
    assert_only(&in_main("  MOVJ JOINTS(60deg, 90deg, -90deg)"), &[(Code::E301, 2)]);
    // φ = j2 + j3 = 30° is over its 20° limit though j2 and j3 are each fine.
    assert_only(&in_main("  MOVJ JOINTS(0deg, 100deg, -70deg)"), &[(Code::E301, 2)]);
}

#[test]
fn e302_a_line_that_leaves_the_workspace() {
    // Both ends are reachable; the straight line between them dips under the floor near the base.
    let src = in_main("  MOVJ POSE(180mm, -120mm, 90mm)\n  MOVL POSE(180mm, 120mm, 90mm)");
    assert_only(&src, &[(Code::E302, 3)]);
    let (c, _) = run_with(&src, 1000);
    assert!(c.diagnostics[0].message.contains("of the way"), "{}", c.diagnostics[0].message);
    // The same ends by MOVJ are fine: joint space is convex.
    assert_only(&in_main("  MOVJ POSE(180mm, -120mm, 90mm)\n  MOVJ POSE(180mm, 120mm, 90mm)"), &[]);
}

#[test]
fn e303_values_out_of_range() {
    assert_only(&in_main("  MOVL FK(HOME) V=300mm/s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  MOVL FK(HOME) V=0mm/s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  MOVJ HOME VJ=150%"), &[(Code::E303, 2)]);
    assert_only(&in_main("  MOVJ HOME VJ=500deg/s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  MOVJ HOME ACC=0%"), &[(Code::E303, 2)]);
    assert_only(&in_main("  MOVJ HOME ZONE=-1mm"), &[(Code::E303, 2)]);
    assert_only(&in_main("  WAIT -1s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  SPEED 251mm/s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  ACCEL 101%"), &[(Code::E303, 2)]);
    assert_only(&in_main("  MOVL FK(HOME) V=250mm/s\n  MOVJ HOME VJ=100% ACC=100% ZONE=0mm"), &[]);
}

#[test]
fn e303_physical_bounds_at_the_value_that_supplies_them() {
    for bad in ["  MOVL FK(HOME) V=1e-300mm/s", "  MOVL FK(HOME) V=0.09mm/s", "  SPEED 0.05mm/s"] {
        assert_only(&in_main(bad), &[(Code::E303, 2)]);
    }
    for bad in ["  MOVJ HOME VJ=1e-300%", "  MOVJ HOME VJ=0.09%", "  MOVJ HOME ACC=0.05%", "  ACCEL 0.01%"] {
        assert_only(&in_main(bad), &[(Code::E303, 2)]);
    }
    assert_only(&in_main("  MOVJ HOME VJ=0.01deg/s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  WAIT 1e300s"), &[(Code::E303, 2)]);
    assert_only(&in_main("  WAIT 3601s"), &[(Code::E303, 2)]);
    let (c, _) = run_with(&in_main("  WAIT 1e300s"), eval::DEFAULT_MAX_STEPS);
    assert_eq!(
        c.diagnostics[0].help.as_deref(),
        Some("a wait must be at most 3600s; wait in a loop if you must wait longer")
    );
    // The bounds themselves are allowed.
    for ok in ["  MOVL FK(HOME) V=0.1mm/s", "  MOVJ HOME VJ=0.1% ACC=0.1%", "  WAIT 3600s"] {
        assert_only(&in_main(ok), &[]);
    }
}

#[test]
fn the_default_tcp_speed_is_clamped_to_the_robots_limit() {
    let src = in_main("  MOVL POSE(234mm, 0mm, 200mm)");
    let file = SourceFile::new("t.arm", src.as_str());
    let fe = armc_lang::front_end(&file);
    assert!(fe.diagnostics.is_empty(), "{:?}", fe.diagnostics);
    let mut robot = armc_robot::Robot::default_robot();
    let speed = |robot: &armc_robot::Robot| {
        let ev = eval::evaluate(&fe.program, &fe.checked, robot, &file, &eval::Options::default());
        assert!(ev.diagnostics.is_empty(), "{:?}", ev.diagnostics);
        match &ev.program.motions[0].kind {
            MotionKind::Move(m) => m.tcp_speed,
            other @ (MotionKind::Wait(_) | MotionKind::Magnet(_) | MotionKind::Print(_)) => panic!("{other:?}"),
        }
    };
    assert_eq!(speed(&robot), eval::DEFAULT_TCP_SPEED_MM_S);
    robot.motion.max_tcp_speed_mm_s = 50.0;
    assert_eq!(speed(&robot), 50.0);
}

#[test]
fn e304_degenerate_arcs() {
    assert_only(&in_main("  MOVC FK(HOME), POSE(240mm, 0mm, 150mm)"), &[(Code::E304, 2)]);
    assert_only(&in_main("  MOVC POSE(234mm, 0mm, 200mm), POSE(234mm, 0mm, 150mm)"), &[(Code::E304, 2)]);
    assert_only(
        &in_main("  MOVL POSE(230mm, 0mm, 150mm)\n  MOVC POSE(260mm, 30mm, 150mm), POSE(290mm, 0mm, 150mm)"),
        &[],
    );
}

#[test]
fn e400_assert() {
    assert_only(
        &in_main("  MOVJ HOME\n  ASSERT 1 > 2, \"math is broken\"\n  MOVJ POSE(999mm, 0mm, 0mm)"),
        &[(Code::E400, 3)],
    );
    let (c, _) = run_with(&in_main("  ASSERT FALSE, \"stop here\""), 1000);
    assert_eq!(c.diagnostics[0].message, "assertion failed: stop here");
}

#[test]
fn an_empty_endless_loop_keeps_no_context_per_pass_and_moves_are_capped() {
    for body in ["  WHILE TRUE DO\n  END", "  LOOP\n  END", "  FOR i = 1 TO 1e9 DO\n  END"] {
        let (c, _) = run_with(&in_main(body), 1_000_000);
        assert_eq!(c.diagnostics[0].code, Code::E401, "{body}");
        let contexts = c.evaluation.as_ref().unwrap().program.contexts.len();
        assert!(contexts <= 2, "{body}: {contexts} context nodes kept");
    }
    // A loop that moves keeps one context per pass that moved, and ends at the motion cap.
    let (c, _) = run_with(&in_main("  LOOP\n    WAIT 0s\n  END"), u64::MAX);
    assert_eq!(c.diagnostics.len(), 1);
    assert_eq!(c.diagnostics[0].code, Code::E401);
    assert!(c.diagnostics[0].message.contains("more than 150000 motions"), "{}", c.diagnostics[0].message);
    assert_eq!(c.evaluation.as_ref().unwrap().program.motions.len(), eval::MAX_MOTIONS);
}

#[test]
fn e401_step_budget() {
    assert_only(&in_main("  LOOP\n  END"), &[(Code::E401, 2)]);
    assert_only(&in_main("  WHILE TRUE DO\n    WAIT 0s\n  END"), &[(Code::E401, 3)]);
    let (c, _) = run_with(&in_main("  FOR i = 1 TO 100 DO\n    WAIT 0s\n  END"), 50);
    assert_eq!(c.diagnostics[0].code, Code::E401);
    let (c, _) = run_with(&in_main("  FOR i = 1 TO 100 DO\n    WAIT 0s\n  END"), 1000);
    assert!(!c.has_errors());
}

#[test]
fn e402_division_by_zero_and_domain_errors() {
    assert_only(&in_main("  VAR z = 0mm\n  WAIT 1s * (1mm / z)"), &[(Code::E402, 3)]);
    assert_only(&in_main("  PRINT 7 DIV 0"), &[(Code::E402, 2)]);
    assert_only(&in_main("  PRINT 7mm MOD 0mm"), &[(Code::E402, 2)]);
    assert_only(&in_main("  PRINT SQRT(-4)"), &[(Code::E402, 2)]);
    assert_only(&in_main("  FOR i = 1 TO 3 STEP 0 DO\n  END"), &[(Code::E402, 2)]);
    assert_only(&in_main("  PRINT TAN(90deg)"), &[(Code::E402, 2)]);
    assert_only(&in_main("  PRINT 1e300 * 1e300"), &[(Code::E402, 2)]);
}

#[test]
fn e403_recursion_depth() {
    let src = "PROC down(n: NUMBER)\n  down(n + 1)\nEND\nPROC main()\n  down(1)\nEND\n";
    assert_only(src, &[(Code::E403, 2)]);
    // 255 nested calls below main (depth 256) are fine.
    let ok = "PROC down(n: NUMBER)\n  IF n < 255 THEN\n    down(n + 1)\n  END\nEND\nPROC main()\n  down(1)\nEND\n";
    assert_only(ok, &[]);
}

#[test]
fn ik_failure_stops_evaluation() {
    assert_only(
        &in_main("  CONST j = IK(POSE(999mm, 0mm, 0mm))\n  MOVJ POSE(999mm, 0mm, 0mm)\n  PRINT j"),
        &[(Code::E300, 2)],
    );
}

#[test]
fn one_diagnostic_per_statement_with_context_and_count() {
    let src = "PROC go(p: POSE)\n  MOVJ p\nEND\nPROC main()\n  FOR i = 0 TO 5 DO\n    go(POSE(300mm + i * 20mm, 0mm, 150mm))\n  END\nEND\n";
    let (c, _) = run_with(src, 100_000);
    assert_eq!(c.diagnostics.len(), 1, "{:?}", c.diagnostics);
    let d = &c.diagnostics[0];
    assert_eq!(d.code, Code::E301);
    assert!(d.message.contains("called from main at line 6, in FOR i = 2 at line 5"), "{}", d.message);
    assert!(d.help.as_deref().unwrap().contains("3 other evaluations of this statement also failed"), "{:?}", d.help);
}

#[test]
fn motion_errors_do_not_stop_evaluation() {
    let src = in_main("  MOVJ POSE(400mm, 0mm, 100mm)\n  MOVL FK(HOME) V=300mm/s\n  MOVJ JOINTS(60deg, 90deg, -90deg)");
    assert_only(&src, &[(Code::E300, 2), (Code::E303, 3), (Code::E301, 4)]);
}

#[test]
fn for_loops_follow_the_reference() {
    assert_eq!(prints(&in_main("  VAR n = 0\n  FOR x = 0 TO 0.7 STEP 0.1 DO\n    n = n + 1\n  END\n  PRINT n")), ["8"]);
    assert_eq!(
        prints(&in_main("  FOR d = 30mm TO 0mm STEP -10mm DO\n    PRINT d\n  END")),
        ["30mm", "20mm", "10mm", "0mm"]
    );
    assert_eq!(prints(&in_main("  FOR i = 3 TO 1 DO\n    PRINT i\n  END")), Vec::<String>::new());
}

#[test]
fn arithmetic_follows_the_reference() {
    assert_eq!(
        prints(&in_main("  PRINT -7 MOD 2, -7 DIV 2, 7 / 2, 0.1 + 0.2 = 0.3, 200mm / 2s, 50% * 100mm, 1rad")),
        ["-1 -3 3.5 TRUE 100mm/s 50mm 57.29578deg"]
    );
    assert_eq!(
        prints(&in_main("  PRINT 40% + 10%, 2 * 10%, 60% / 20%, SQRT(9mm * 4mm), ATAN2(1mm, 1mm)")),
        ["50% 20% 3 6mm 45deg"]
    );
    assert_eq!(
        prints(&in_main("  PRINT ROUND(2.5), FLOOR(-0.5), MIN(3mm, 1mm, 2mm), ABS(-2deg), \"x\", TRUE AND NOT FALSE")),
        ["3 -1 1mm 2deg x TRUE"]
    );
}

#[test]
fn positions_defaults_and_curpos() {
    let p = program(&in_main("  PRINT CURPOS()\n  MOVL POSE(240mm, 0mm, 150mm)\n  PRINT CURPOS(), FK(HOME)"));
    let texts: Vec<String> = p
        .motions
        .iter()
        .filter_map(|m| if let MotionKind::Print(t) = &m.kind { Some(t.clone()) } else { None })
        .collect();
    assert_eq!(texts, ["POSE(234mm, 0mm, 227mm)", "POSE(240mm, 0mm, 150mm) POSE(234mm, 0mm, 227mm)"]);
    let (_, mv) = p.moves().next().unwrap();
    assert_eq!(mv.tcp_speed, 100.0);
    assert_eq!(mv.acc, 1.0);
    assert_eq!(mv.zone, None);
    assert!(mv.start.iter().zip([234.0, 0.0, 227.0]).all(|(a, b)| (a - b).abs() < 1e-9), "{:?}", mv.start);
}

#[test]
fn speed_and_accel_carry_across_procedures() {
    let p = program("PROC setup()\n  SPEED 40mm/s\n  SPEED 30%\n  ACCEL 50%\nEND\nPROC main()\n  setup()\n  MOVL POSE(240mm, 0mm, 150mm)\n  MOVJ HOME ZONE=5mm\nEND\n");
    let moves: Vec<_> = p.moves().map(|(_, m)| m.clone()).collect();
    assert_eq!(moves[0].tcp_speed, 40.0);
    assert_eq!(moves[0].acc, 0.5);
    assert_eq!(moves[1].joint_speed, armc_lang::motion::JointSpeed::Fraction(0.3));
    assert_eq!(moves[1].zone, Some(5.0));
}

#[test]
fn constants_evaluate_in_dependency_order() {
    assert_eq!(
        prints("CONST a = b * 2\nCONST b = c + 1mm\nCONST c = 1mm\nPROC main()\n  PRINT a, b\nEND\n"),
        ["4mm 2mm"]
    );
}

#[test]
fn robot_descriptions_are_chosen_and_validated() {
    let dir = std::env::temp_dir().join(format!("armc-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = armc_robot::description::BUILT_IN[0]
        .1
        .replace("j1_deg = [-45.0, 45.0]", "j1_deg = [-80.0, 80.0]")
        .replace("gain = 2.0", "gain = 1.0");
    std::fs::write(dir.join("wide.toml"), &good).unwrap();
    std::fs::write(dir.join("bad.toml"), good.replace("d2_mm = 135.0", "d2_mm = -135.0")).unwrap();
    let src = "ROBOT \"wide.toml\"\nPROC main()\n  MOVJ JOINTS(60deg, 90deg, -90deg)\nEND\n";
    let wide = SourceFile::new("t.arm", src);
    let read: armc_robot::ReadText =
        std::sync::Arc::new(|p: &std::path::Path| std::fs::read_to_string(p).map_err(|e| e.to_string()));
    let choice = RobotChoice { command_line: None, program_dir: Some(dir.clone()), read };
    let c = compile(&wide, &choice, &eval::Options::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    // The default robot refuses the same move; --robot takes precedence over ROBOT.
    let c = compile(
        &wide,
        &RobotChoice { command_line: Some("eezybot-mk2".into()), ..choice.clone() },
        &eval::Options::default(),
    );
    assert_eq!(c.diagnostics[0].code, Code::E301);
    let bad = src.replace("wide.toml", "bad.toml");
    let file = SourceFile::new("t.arm", &bad);
    let c = compile(&file, &choice, &eval::Options::default());
    assert_eq!(c.diagnostics[0].code, Code::E500);
    assert!(c.diagnostics[0].message.contains("geometry.d2_mm"), "{}", c.diagnostics[0].message);
    assert_eq!(file.line_of(c.diagnostics[0].span.unwrap().start), 1);
    let missing = src.replace("wide.toml", "missing.toml");
    let file = SourceFile::new("t.arm", &missing);
    let c = compile(&file, &choice, &eval::Options::default());
    assert_eq!(c.diagnostics[0].code, Code::E001);
    assert!(c.io_error);
    let c = compile(&wide, &RobotChoice { command_line: Some("nosuch".into()), ..choice }, &eval::Options::default());
    assert_eq!(c.diagnostics[0].code, Code::E500);
}

#[test]
fn motions_carry_their_provenance() {
    let p = program("PROC pick()\n  MOVJ HOME\nEND\nPROC main()\n  FOR i = 1 TO 2 DO\n    pick()\n  END\nEND\n");
    let texts: Vec<String> = p.motions.iter().map(|m| p.context_text(m.context)).collect();
    assert_eq!(
        texts,
        ["called from main at line 6, in FOR i = 1 at line 5", "called from main at line 6, in FOR i = 2 at line 5"]
    );
}

/// A call of each built-in with well-typed arguments, and what PRINT shows of its value. The
/// match has no wildcard: a built-in added to the table needs an example here. A statement
/// (APPEND) is shown by the PRINT of what it changed, `before` the PRINT.
fn example(b: armc_lang::builtins::Builtin, home: &str, fk_home: &str) -> (&'static str, String) {
    use armc_lang::builtins::Builtin as B;
    let (call, shown) = match b {
        B::Len => ("LEN([1mm, 2mm, 3mm])", "3"),
        B::Repeat => ("REPEAT(2s, 3)", "[2s, 2s, 2s]"),
        B::Append => ("before: VAR xs = [1]\n  APPEND(xs, 2)\nxs", "[1, 2]"),
        B::Home => ("HOME", home),
        B::Pose => ("POSE(1mm, 2mm, 3.5mm)", "POSE(1mm, 2mm, 3.5mm)"),
        B::Joints => ("JOINTS(10deg, 20deg, 30deg)", "JOINTS(10deg, 20deg, 30deg)"),
        B::Offs => ("OFFS(POSE(1mm, 2mm, 3mm), 10mm, 20mm, 30mm)", "POSE(11mm, 22mm, 33mm)"),
        B::Fk => ("FK(HOME)", fk_home),
        B::Ik => ("ROUND((IK(FK(HOME)).j2 - HOME.j2) / 1deg)", "0"),
        B::Dist => ("DIST(POSE(0mm, 0mm, 0mm), POSE(3mm, 4mm, 0mm))", "5mm"),
        B::CurPos => ("CURPOS()", fk_home),
        B::Abs => ("ABS(-2.5mm)", "2.5mm"),
        B::Min => ("MIN(3s, 1s, 2s)", "1s"),
        B::Max => ("MAX(30%, 70%)", "70%"),
        B::Sqrt => ("SQRT(16mm * 1mm)", "4mm"),
        B::Sin => ("SIN(30deg)", "0.5"),
        B::Cos => ("COS(60deg)", "0.5"),
        B::Tan => ("TAN(45deg)", "1"),
        B::Atan2 => ("ATAN2(1mm, 1mm)", "45deg"),
        B::Round => ("ROUND(2.5)", "3"),
        B::Floor => ("FLOOR(2.7)", "2"),
        B::Frame => ("FRAME(1mm, 2mm, 3mm, 90deg)", "FRAME(1mm, 2mm, 3mm, 90deg)"),
        B::ToBase => ("TOBASE(FRAME(100mm, 0mm, 5mm, 90deg), POSE(10mm, 0mm, 1mm))", "POSE(100mm, 10mm, 6mm)"),
        B::InFrame => ("INFRAME(FRAME(100mm, 0mm, 5mm, 90deg), POSE(100mm, 10mm, 6mm))", "POSE(10mm, 0mm, 1mm)"),
    };
    (call, shown.to_string())
}

#[test]
fn every_built_in_evaluates() {
    use armc_lang::builtins::Builtin;
    use armc_robot::fmt::number;
    let robot = armc_robot::Robot::default_robot();
    let h = robot.home.joints_deg;
    let p = robot.fk(h);
    let home = format!("JOINTS({}deg, {}deg, {}deg)", number(h[0]), number(h[1]), number(h[2]));
    let fk_home = format!("POSE({}mm, {}mm, {}mm)", number(p[0]), number(p[1]), number(p[2]));
    let examples: Vec<(&str, String)> = Builtin::ALL.iter().map(|b| example(*b, &home, &fk_home)).collect();
    for (b, (call, _)) in Builtin::ALL.iter().zip(&examples) {
        assert!(call.to_ascii_lowercase().contains(b.name()), "{b:?}: {call}");
    }
    let body: Vec<String> = examples
        .iter()
        .map(|(call, _)| match call.strip_prefix("before: ").and_then(|c| c.rsplit_once('\n')) {
            Some((before, value)) => format!("  {before}\n  PRINT {value}"),
            None => format!("  PRINT {call}"),
        })
        .collect();
    let shown: Vec<String> = examples.into_iter().map(|(_, s)| s).collect();
    assert_eq!(prints(&in_main(&body.join("\n"))), shown);
}
