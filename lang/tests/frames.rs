//! Work-object frames (docs/language.md, 'Frames'): the FRAME type and its fields, FRAME(),
//! TOBASE() and INFRAME(), WOBJ= on MOVJ/MOVL/MOVC, and the diagnostics of framed moves.

use armc_lang::motion::{MotionProgram, MoveCmd};
use armc_lang::{compile, eval, Code, Compiled, Diagnostic, RobotChoice, Severity, SourceFile};
use armc_robot::kinematics::Point;
use proptest::prelude::*;

fn run(src: &str) -> (Compiled, SourceFile) {
    let file = SourceFile::new("t.arm", src);
    let c = compile(&file, &RobotChoice::default(), &eval::Options::default());
    (c, file)
}

fn diags(src: &str) -> Vec<(Code, usize)> {
    let (c, file) = run(src);
    errors(&c).iter().map(|d| (d.code, d.span.map(|s| file.line_of(s.start)).unwrap_or(0))).collect()
}

/// The errors (not the warnings: an unused CONST in a short test is no matter).
fn errors(c: &Compiled) -> Vec<Diagnostic> {
    c.diagnostics.iter().filter(|d| d.severity == Severity::Error).cloned().collect()
}

fn only(src: &str) -> Diagnostic {
    let (c, _) = run(src);
    let e = errors(&c);
    assert_eq!(e.len(), 1, "{:?}", c.diagnostics);
    e[0].clone()
}

fn program(src: &str) -> MotionProgram {
    let (c, _) = run(src);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    c.motion_program().unwrap().clone()
}

fn moves(p: &MotionProgram) -> Vec<MoveCmd> {
    p.moves().map(|(_, c)| c.clone()).collect()
}

fn prints(p: &MotionProgram) -> Vec<String> {
    p.printed().map(str::to_owned).collect()
}

fn in_main(body: &str) -> String {
    format!("CONST pallet = FRAME(220mm, 0mm, 90mm, 90deg)\nPROC main()\n{body}\nEND\n")
}

#[track_caller]
fn close(a: Point, b: Point, tol: f64) {
    assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol), "{a:?} != {b:?}");
}

// ---- the type, its built-ins and fields ------------------------------------------------------

#[test]
fn frames_are_declared_passed_and_returned() {
    let src = "CONST board = FRAME(200mm, 10mm, 30mm, 30deg)\n\
               FUNC shifted(f: FRAME, dz: LENGTH): FRAME\n  RETURN FRAME(f.x, f.y, f.z + dz, f.yaw)\nEND\n\
               PROC main()\n  VAR g: FRAME = shifted(board, 5mm)\n  PRINT g\n  PRINT g.z, g.yaw\n  \
               g = FRAME(0mm, 0mm, 0mm, -45deg)\n  PRINT g.yaw\nEND\n";
    assert_eq!(prints(&program(src)), ["FRAME(200mm, 10mm, 35mm, 30deg)", "35mm 30deg", "-45deg"]);
}

#[test]
fn tobase_and_inframe_are_inverse() {
    let p = program(&in_main(
        "  VAR b = TOBASE(pallet, POSE(10mm, 0mm, 0mm))\n  PRINT b\n  PRINT INFRAME(pallet, b)\n  \
         PRINT INFRAME(pallet, POSE(220mm, 0mm, 90mm))",
    ));
    assert_eq!(prints(&p), ["POSE(220mm, 10mm, 90mm)", "POSE(10mm, 0mm, 0mm)", "POSE(0mm, 0mm, 0mm)"]);
}

#[test]
fn frame_arguments_have_units() {
    assert_eq!(diags(&in_main("  PRINT FRAME(1mm, 2mm, 3mm, 90)")), [(Code::E201, 3)]);
    assert_eq!(diags(&in_main("  PRINT FRAME(1, 2mm, 3mm, 90deg)")), [(Code::E201, 3)]);
    assert_eq!(diags(&in_main("  PRINT FRAME(1mm, 2mm, 3mm)")), [(Code::E202, 3)]);
    // Both arguments swapped: both reported.
    assert_eq!(diags(&in_main("  PRINT TOBASE(POSE(1mm, 2mm, 3mm), pallet)")), [(Code::E201, 3), (Code::E201, 3)]);
    assert_eq!(diags(&in_main("  PRINT INFRAME(pallet)")), [(Code::E202, 3)]);
}

#[test]
fn frame_fields_have_their_types() {
    assert_eq!(diags(&in_main("  PRINT pallet.x + pallet.yaw")), [(Code::E201, 3)]);
    let d = only(&in_main("  PRINT pallet.roll"));
    assert_eq!(d.code, Code::E200);
    assert_eq!(d.help.as_deref(), Some("its fields are x, y, z, yaw"));
    assert_eq!(diags(&in_main("  VAR f: FRAME = POSE(1mm, 2mm, 3mm)")), [(Code::E201, 3)]);
    let d = only(&in_main("  PRINT pallet = pallet"));
    assert_eq!((d.code, d.message.as_str()), (Code::E201, "FRAME values cannot be compared with ="));
    assert_eq!(d.help.as_deref(), Some("compare their fields"));
}

#[test]
fn frame_is_a_type_name() {
    let d = only("PROC main()\n  VAR f: FRAMES = 1\nEND\n");
    assert_eq!(d.code, Code::E200);
    assert!(d.help.as_deref().unwrap_or("").contains("did you mean FRAME?"), "{:?}", d.help);
}

// ---- WOBJ= -------------------------------------------------------------------------------

#[test]
fn a_framed_target_is_moved_to_base() {
    let p = program(&in_main(
        "  MOVJ POSE(10mm, 0mm, 0mm) WOBJ=pallet\n  MOVL OFFS(POSE(10mm, 0mm, 0mm), 0mm, 20mm, 30mm) WOBJ=pallet\n  \
         MOVC POSE(30mm, 0mm, 30mm), POSE(20mm, 20mm, 30mm) WOBJ=pallet V=20mm/s\n  MOVL POSE(230mm, 0mm, 80mm)",
    ));
    let m = moves(&p);
    close(m[0].target, [220.0, 10.0, 90.0], 1e-9);
    // OFFS works in the frame: +20mm along the frame's y is -20mm along base x.
    close(m[1].target, [200.0, 10.0, 120.0], 1e-9);
    close(m[2].via.unwrap(), [220.0, 30.0, 120.0], 1e-9);
    close(m[2].target, [200.0, 20.0, 120.0], 1e-9);
    close(m[2].start, m[1].target, 1e-9);
    close(m[3].target, [230.0, 0.0, 80.0], 1e-9);
}

#[test]
fn curpos_after_a_framed_move_is_in_base() {
    let p = program(&in_main("  MOVJ POSE(10mm, 0mm, 0mm) WOBJ=pallet\n  PRINT CURPOS()"));
    assert_eq!(prints(&p), ["POSE(220mm, 10mm, 90mm)"]);
}

#[test]
fn a_frame_may_be_computed_in_the_option() {
    let p = program(&in_main("  MOVJ POSE(0mm, 0mm, 10mm) WOBJ=FRAME(pallet.x - 20mm, 5mm, pallet.z, 0deg)"));
    close(moves(&p)[0].target, [200.0, 5.0, 100.0], 1e-9);
}

#[test]
fn joints_with_wobj_is_e201_with_help() {
    let d = only(&in_main("  MOVJ JOINTS(10deg, 80deg, -90deg) WOBJ=pallet"));
    assert_eq!(d.code, Code::E201);
    assert_eq!(d.message, "with WOBJ=, a target must be a POSE, found JOINTS");
    assert_eq!(
        d.help.as_deref(),
        Some("a frame moves points, not joint angles: give a POSE in the frame, or drop WOBJ= to move to these angles")
    );
    assert_eq!(d.labels[0].message, "the frame");
    let d = only(&in_main("  MOVC HOME, POSE(10mm, 10mm, 0mm) WOBJ=pallet"));
    assert_eq!(d.message, "with WOBJ=, a via point must be a POSE, found JOINTS");
}

#[test]
fn wobj_of_the_wrong_type_is_e201() {
    let d = only(&in_main("  MOVL POSE(0mm, 0mm, 0mm) WOBJ=POSE(1mm, 2mm, 3mm)"));
    assert_eq!((d.code, d.message.as_str()), (Code::E201, "expected FRAME, found POSE"));
    assert_eq!(d.primary_label.as_deref(), Some("WOBJ must be FRAME"));
}

#[test]
fn wobj_twice_or_without_a_value_is_e100() {
    let d = only(&in_main("  MOVL POSE(0mm, 0mm, 0mm) WOBJ=pallet WOBJ=pallet"));
    assert_eq!((d.code, d.message.as_str()), (Code::E100, "WOBJ is given twice"));
    let d = only(&in_main("  MOVJ POSE(0mm, 0mm, 0mm) WOBJ"));
    assert_eq!(d.code, Code::E100);
    assert_eq!(d.message, "`WOBJ` is not an option of MOVJ: it takes VJ=, ACC=, ZONE=, WOBJ= or FINE");
}

// ---- framed targets out of reach -----------------------------------------------------------

#[test]
fn e300_names_the_frame_and_base() {
    let d = only(&in_main("  MOVJ POSE(0mm, -200mm, 10mm) WOBJ=pallet"));
    assert_eq!(d.code, Code::E300);
    assert!(
        d.message.starts_with(
            "the target POSE(0mm, -200mm, 10mm) in frame `pallet` is POSE(420mm, 0mm, 100mm) in base: it cannot be reached: too far"
        ),
        "{}",
        d.message
    );
    assert_eq!(d.labels[0].message, "the target is POSE(0mm, -200mm, 10mm) in frame `pallet`");
}

#[test]
fn e301_names_an_unnamed_frame() {
    let d = only(&in_main("  MOVJ POSE(10mm, 0mm, -40mm) WOBJ=FRAME(200mm, 0mm, 20mm, 0deg)"));
    assert_eq!(d.code, Code::E301);
    assert!(
        d.message.starts_with(
            "the target POSE(10mm, 0mm, -40mm) in the frame given by WOBJ is POSE(210mm, 0mm, -20mm) in base: it breaks a limit: j2"
        ),
        "{}",
        d.message
    );
}

#[test]
fn e300_for_a_framed_via_point() {
    let d = only(&in_main(
        "  MOVJ POSE(0mm, 0mm, 10mm) WOBJ=pallet\n  MOVC POSE(0mm, -200mm, 10mm), POSE(10mm, 10mm, 10mm) WOBJ=pallet",
    ));
    assert_eq!(d.code, Code::E300);
    assert!(
        d.message.starts_with("the via point POSE(0mm, -200mm, 10mm) in frame `pallet` is POSE(420mm"),
        "{}",
        d.message
    );
}

#[test]
fn e302_gives_the_point_in_base_and_in_the_frame() {
    let d = only(
        "CONST shelf = FRAME(150mm, -100mm, 60mm, 0deg)\nPROC main()\n  MOVJ POSE(0mm, 0mm, 40mm) WOBJ=shelf\n  \
         MOVL POSE(0mm, 200mm, 40mm) WOBJ=shelf\nEND\n",
    );
    assert_eq!(d.code, Code::E302);
    assert!(
        d.message.starts_with(
            "the path leaves the workspace at (150.0, -84.5, 100.0) mm in base, (0.0, 15.5, 40.0) mm in frame `shelf`"
        ),
        "{}",
        d.message
    );
}

#[test]
fn an_unframed_target_keeps_its_message() {
    let d = only(&in_main("  MOVJ POSE(440mm, 0mm, 100mm)"));
    assert!(d.message.starts_with("the target (440, 0, 100) mm cannot be reached"), "{}", d.message);
}

#[test]
fn the_frame_example_checks_clean_and_plans() {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/frames.arm")).unwrap();
    let p = program(&src);
    let m = moves(&p);
    assert!(m.len() >= 10, "{}", m.len());
    // The square's far corner, Rz(20deg)·(40, 40) + (215, -40), at the board's height.
    let (s, c) = 20f64.to_radians().sin_cos();
    let corner = [215.0 + 40.0 * c - 40.0 * s, -40.0 + 40.0 * s + 40.0 * c, 100.0];
    assert!(m.iter().any(|c| (0..3).all(|i| (c.target[i] - corner[i]).abs() < 1e-9)), "{corner:?}");
}

// ---- the property -------------------------------------------------------------------------

proptest! {
    /// A framed target is its frame's rotation and translation applied to the point: the
    /// evaluated move's target, TOBASE(f, p) and Rz(yaw)·p + (x, y, z) computed here agree.
    #[test]
    fn a_framed_target_equals_its_base_transform(
        x in -60.0f64..60.0, y in -60.0f64..60.0, z in -30.0f64..30.0, yaw in -360.0f64..360.0,
        r in 0.0f64..30.0, a in -180.0f64..180.0, pz in -20.0f64..20.0,
    ) {
        // The frame's origin around a reachable centre, the point within 30 mm of the origin,
        // so every target is reachable.
        let (ox, oy, oz) = (230.0 + x / 3.0, y / 3.0, 120.0 + z / 3.0);
        let (px, py) = (r * a.to_radians().cos(), r * a.to_radians().sin());
        let src = format!(
            "CONST f = FRAME({ox}mm, {oy}mm, {oz}mm, {yaw}deg)\nPROC main()\n  \
             MOVJ POSE({px}mm, {py}mm, {pz}mm) WOBJ=f\n  MOVJ TOBASE(f, POSE({px}mm, {py}mm, {pz}mm))\nEND\n"
        );
        let (c, _) = run(&src);
        prop_assert!(!c.has_errors(), "{:?}", c.diagnostics);
        let m = moves(c.motion_program().unwrap());
        let (framed, tobase) = (m[0].target, m[1].target);
        let (s, co) = yaw.to_radians().sin_cos();
        let expected = [co * px - s * py + ox, s * px + co * py + oy, pz + oz];
        for i in 0..3 {
            prop_assert!((framed[i] - expected[i]).abs() <= 1e-9, "{framed:?} != {expected:?}");
            prop_assert!((tobase[i] - expected[i]).abs() <= 1e-9, "{tobase:?} != {expected:?}");
        }
    }
}
