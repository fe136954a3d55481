//! Inputs bounded and exact: every bounded number of the command line, a robot description and
//! a scene is refused with a message naming its field; arrays have exactly the numbers their
//! field needs; an empty scene is no cell; overlapping parts are E501; and a number fed as 1e308
//! anywhere comes back in messages as a person writes it, never as a run of 300 digits.

use crate::common::{self, *};

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("bounds", name)
}

fn has_long_digits(s: &str) -> bool {
    let mut run = 0;
    for c in s.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run > 12 {
            return true;
        }
    }
    false
}

#[test]
fn every_bounded_flag_is_refused_naming_it() {
    let cases: &[(&[&str], &str)] = &[
        (&["run", "--port", "/dev/null", "--baud", "0", "examples/units_demo.arm"], "--baud"),
        (&["run", "--port", "/dev/null", "--baud", "4294967295", "examples/units_demo.arm"], "--baud"),
        (&["experiment", "step", "--sim", "--joint", "-1", "--volts", "3"], "--joint"),
        (&["experiment", "step", "--sim", "--joint", "4", "--volts", "3"], "--joint"),
        (&["experiment", "step", "--sim", "--joint", "1", "--volts", "3", "--duration", "1e-308"], "--duration"),
        (&["experiment", "step", "--sim", "--joint", "1", "--volts", "1e-308"], "--volts"),
        (&["experiment", "velocity-step", "--sim", "--joint", "1", "--speed", "1e-308"], "--speed"),
        (&["experiment", "step", "--sim", "--joint", "1", "--volts", "nan"], "--volts"),
        (&["emulate", "--start-joints", "nan", "90", "-90"], "--start-joints"),
    ];
    for (args, flag) in cases {
        let o = armc(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?} does not name {flag}: {err}");
        assert!(!has_long_digits(&err), "{args:?}: {err}");
    }
}

/// The built-in description's file with one line changed.
fn robot_with(from: &str, to: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join("robots/eezybot-mk2.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    let text = text
        .replace(from, to)
        .replace("\"eezybot-mk2.simtwo.xml\"", &format!("{:?}", root().join("robots/eezybot-mk2.simtwo.xml")));
    let p = tmp(&format!("robot-{:x}.toml", text.len() * 31 + from.len()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn robot_fields_are_bounded_and_exact() {
    for (from, to, field) in [
        ("physics_hz = 900.0", "physics_hz = 3000000.0", "twin.physics_hz"),
        ("j1_deg = [-45.0, 45.0]", "j1_deg = [-45.0, 45.0, 99.0]", "3 numbers where exactly 2"),
        ("joints_deg = [0.0, 90.0, -90.0]", "joints_deg = [0.0, 90.0, -90.0, 1.0]", "4 numbers where exactly 3"),
        ("gear_ratio = [2.0, 1.0, 1.0]", "gear_ratio = [2.0, 1.0]", "2 numbers where exactly 3"),
    ] {
        let p = robot_with(from, to);
        let o = armc(&["fk", "0", "90", "-90", "--robot", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{to}: {}", stderr(&o));
        assert!(
            stderr(&o).replace("│", " ").split_whitespace().collect::<Vec<_>>().join(" ").contains(field),
            "{to}: {}",
            stderr(&o)
        );
    }
}

/// Every number of the description fed as 1e308, one at a time: refused or not, no message
/// holds a run of digits.
#[test]
fn a_huge_number_in_any_robot_field_is_written_plainly() {
    let text = std::fs::read_to_string(root().join("robots/eezybot-mk2.toml")).unwrap();
    let mut fed = 0;
    for (n, line) in text.lines().enumerate() {
        let Some((key, value)) = line.split_once(" = ") else { continue };
        let value = value.split('#').next().unwrap().trim();
        if value.parse::<f64>().is_err() {
            continue;
        }
        let changed: String = text
            .lines()
            .enumerate()
            .map(|(i, l)| if i == n { format!("{key} = 1e308") } else { l.to_string() })
            .collect::<Vec<_>>()
            .join("\n");
        let p = tmp(&format!("huge-{n}.toml"));
        let changed = changed
            .replace("\"eezybot-mk2.simtwo.xml\"", &format!("{:?}", root().join("robots/eezybot-mk2.simtwo.xml")));
        std::fs::write(&p, changed).unwrap();
        let o = armc(&["check", "examples/units_demo.arm", "--robot", p.to_str().unwrap()]);
        assert!(!has_long_digits(&stderr(&o)) && !has_long_digits(&stdout(&o)), "{key} = 1e308: {}", stderr(&o));
        fed += 1;
    }
    assert!(fed > 30, "{fed} fields");
}

#[test]
fn a_huge_number_anywhere_in_a_program_is_written_plainly() {
    let p = tmp("huge.arm");
    std::fs::write(
        &p,
        "PROC main()\n  MOVL POSE(1e308mm, 0mm, 100mm) V=1e308mm/s ZONE=1e308mm\n  WAIT 1e308s\n  \
         MOVJ JOINTS(1e308deg, 90deg, -90deg) VJ=1e308deg/s ACC=1e308%\n  MOVL POSE(240mm, 0mm, 1e-308mm)\nEND\n",
    )
    .unwrap();
    for format in ["human", "json"] {
        let o = armc(&["check", "--format", format, p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1));
        let all = stderr(&o) + &stdout(&o);
        assert!(all.contains("1e308"), "{all}");
        assert!(!has_long_digits(&all), "{all}");
    }
}

#[test]
fn scenes_are_exact_non_empty_and_free_of_overlaps() {
    let part = |name: &str, size: &str, mass: &str, center: &str| {
        format!("[[parts]]\nname = '{name}'\nsize_mm = {size}\nmass_g = {mass}\ncenter_mm = {center}\n")
    };
    let cube = |name: &str, center: &str| part(name, "[20, 20, 20]", "63", center);
    for (scene, code, says) in [
        (part("a", "[20, 20, 20]", "63", "[240, 0, 80, 5]"), "E500", "4 numbers where exactly 3"),
        (part("a", "[20, 0.01, 20]", "63", "[240, 0, 10]"), "E500", "size_mm"),
        (part("a", "[20, 20, 20]", "0.01", "[240, 0, 10]"), "E500", "mass_g"),
        (String::new(), "E500", "no table, fixture, part or name"),
        ("# a comment, nothing else\n".to_string(), "E500", "an empty file is no cell"),
        (cube("a", "[240, 0, 10]") + &cube("b", "[245, 0, 10]"), "E501", "part 'a' and part 'b' overlap by 15.0 mm"),
        (
            "[table]\nsize_mm = [600, 600]\n".to_string() + &cube("a", "[240, 0, 5]"),
            "E501",
            "part 'a' and the table overlap by 5.0 mm",
        ),
    ] {
        let p = tmp("scene.toml");
        std::fs::write(&p, &scene).unwrap();
        let o = armc(&["check", "--format", "json", "examples/units_demo.arm", "--scene", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{scene}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let d = &v["files"][0]["diagnostics"][0];
        assert_eq!(d["code"], code, "{scene}: {d}");
        assert!(d["message"].as_str().unwrap().contains(says), "{scene}: {d}");
    }
    // Resting on the table, on a fixture and on each other is no overlap: the stack example.
    let stacked =
        "[table]\nsize_mm = [600, 600]\n".to_string() + &cube("a", "[240, 0, 10]") + &cube("b", "[240, 0, 30]");
    let p = tmp("stacked.toml");
    std::fs::write(&p, stacked).unwrap();
    let o = armc(&["check", "examples/units_demo.arm", "--scene", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(armc(&["check", "examples/stack.arm"]).status.code(), Some(0));
}
