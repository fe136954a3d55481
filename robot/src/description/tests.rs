//! The description's parsing, validation and built-ins.

use super::*;
use crate::builtin::{BuiltIn, EEZYBOT_MK2};

fn fs() -> ReadText {
    Arc::new(|p: &Path| std::fs::read_to_string(p).map_err(|e| e.to_string()))
}

#[test]
fn the_built_in_description_loads() {
    let r = Robot::default_robot();
    assert_eq!(r.name, "eezybot-mk2");
    assert_eq!(r.home.joints_deg, [0.0, 90.0, -90.0]);
    assert_eq!(Robot::load("EEZYBOT-MK2", None, &no_files()).unwrap(), r);
    assert!(matches!(Robot::load("nope", None, &fs()), Err(LoadError::Unknown { .. })));
    assert!(matches!(Robot::load("missing.toml", None, &fs()), Err(LoadError::Io { .. })));
    assert!(matches!(Robot::load("a.toml", None, &no_files()), Err(LoadError::Io { .. })));
}

#[test]
fn files_the_description_names_are_read_by_its_reader() {
    let read: ReadText = Arc::new(|p: &Path| match p.to_str() {
        Some("dir/arm.toml") => Ok(BUILT_IN[0].1.to_string()),
        Some("dir/eezybot-mk2.simtwo.xml") => Ok("<model/>".to_string()),
        _ => Err(format!("no {}", p.display())),
    });
    let r = Robot::load("arm.toml", Some(Path::new("dir")), &read).unwrap();
    assert_eq!(r.read_file(&r.twin.model).unwrap(), "<model/>");
    assert!(matches!(r.read_file("other.xml"), Err(LoadError::Io { .. })));
    assert_eq!(Robot::default_robot().read_file(&r.twin.model).unwrap(), BUILT_IN_FILES[0].1);
}

#[test]
fn the_no_std_built_in_is_the_description_file() {
    let r = Robot::default_robot();
    // The whole built-in at once: a field added to a section is compared without being named.
    assert_eq!(BuiltIn::of(&r), EEZYBOT_MK2);
    assert_eq!(r.magnet, Magnet::default(), "a description without [magnet] gets the built-in arm's");
    assert_eq!(r.sensor, Sensor::default(), "a description without [sensor] gets the built-in arm's");
    assert!(!r.sensor.potentiometer, "the sensor model is off by default");
}

#[test]
fn the_built_in_view_differs_where_the_description_does() {
    let mut r = Robot::default_robot();
    r.name = "other".into();
    r.motor.gear_ratio[2] = 3.0;
    let b = BuiltIn::of(&r);
    assert_ne!(b, EEZYBOT_MK2);
    assert_eq!(BuiltIn { name: "eezybot-mk2", motor: EEZYBOT_MK2.motor, ..b }, EEZYBOT_MK2);
}

#[test]
fn sections_left_out_are_the_built_in_arms() {
    let cut = |text: &str, section: &str| {
        let start = text.find(section).unwrap();
        let end = text[start + 1..].find("\n[").map_or(text.len(), |e| start + 1 + e + 1);
        format!("{}{}", &text[..start], &text[end..])
    };
    let text = cut(&cut(BUILT_IN[0].1, "[magnet]"), "[sensor]");
    assert!(!text.contains("[magnet]") && !text.contains("[sensor]") && text.contains("[twin]"));
    let r = Robot::from_toml(&text, "x.toml").unwrap();
    assert_eq!(BuiltIn::of(&r), EEZYBOT_MK2);
}

#[test]
fn there_must_be_three_servos() {
    let text = BUILT_IN[0].1;
    // Without the third `[[servos]]` table (up to the blank line after it).
    let third = text.rfind("[[servos]]").unwrap();
    let rest = third + text[third..].find("\n\n").unwrap();
    let two = format!("{}{}", &text[..third], &text[rest..]);
    let e = Robot::from_toml(&two, "x.toml").unwrap_err().to_string();
    assert!(e.contains("servos: there must be 3 servos, one per coordinate, not 2"), "{e}");
}

fn with(change: impl Fn(&mut Robot)) -> String {
    let mut r = Robot::default_robot();
    change(&mut r);
    r.validate().unwrap_err()
}

#[test]
fn inconsistent_descriptions_name_the_field() {
    assert!(with(|r| r.geometry.d2_mm = -1.0).contains("geometry.d2_mm"));
    assert!(with(|r| r.limits.j2_deg = [130.0, 125.0]).contains("limits.j2_deg"));
    assert!(with(|r| r.home.joints_deg = [60.0, 90.0, -90.0].into()).contains("home.joints_deg"));
    assert!(with(|r| r.servos[0].gain = 3.0).contains("servos[0]"));
    assert!(with(|r| r.motion.max_speed_deg_s[1] = 0.0).contains("motion.max_speed_deg_s[1]"));
    assert!(with(|r| r.motor.gear_ratio[0] = f64::NAN).contains("motor.gear_ratio[0]"));
    assert!(with(|r| r.magnet.holding_force_n = 0.0).contains("magnet.holding_force_n"));
    assert!(with(|r| r.magnet.friction = -0.1).contains("magnet.friction"));
    assert!(with(|r| r.twin.physics_hz = 1000.0).contains("whole multiple"));
    assert!(with(|r| r.twin.physics_hz = f64::NAN).contains("twin.physics_hz"));
    assert!(with(|r| r.magnet.mass_g = -1.0).contains("magnet.mass_g"));
    assert!(with(|r| r.sensor.noise_deg = f64::NAN).contains("sensor.noise_deg"));
    assert!(with(|r| r.sensor.noise_deg = -1.0).contains("sensor.noise_deg"));
    assert!(with(|r| r.sensor.filter_alpha = 0.0).contains("sensor.filter_alpha"));
    assert!(with(|r| r.sensor.filter_alpha = 1.5).contains("sensor.filter_alpha"));
}

#[test]
fn unknown_and_missing_fields_are_refused() {
    let text = BUILT_IN[0].1.replace("d1_mm", "d1_cm");
    let e = Robot::from_toml(&text, "x.toml").unwrap_err().to_string();
    assert!(e.contains("d1_cm") || e.contains("d1_mm"), "{e}");
}

#[test]
fn nan_and_infinite_numbers_are_refused_naming_the_field() {
    let home = "joints_deg = [0.0, 90.0, -90.0]";
    assert!(BUILT_IN[0].1.contains(home));
    for (bad, field) in [("[nan, 90.0, -90.0]", "home.joints_deg[0]"), ("[0.0, inf, -90.0]", "home.joints_deg[1]")] {
        let text = BUILT_IN[0].1.replace(home, &format!("joints_deg = {bad}"));
        let e = Robot::from_toml(&text, "x.toml").unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("not a finite number"), "{e}");
    }
    let tcp = BUILT_IN[0].1.lines().find(|l| l.starts_with("max_tcp_speed_mm_s")).unwrap();
    let e = Robot::from_toml(&BUILT_IN[0].1.replace(tcp, "max_tcp_speed_mm_s = -inf"), "x.toml").unwrap_err();
    assert!(e.to_string().contains("motion.max_tcp_speed_mm_s"), "{e}");
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let text = format!("\u{FEFF}{}", BUILT_IN[0].1);
    assert_eq!(Robot::from_toml(&text, "x.toml").unwrap(), Robot::default_robot());
}
