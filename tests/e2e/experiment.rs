//! `armc experiment`: the dissertation's motor experiments as commands, on the twin and over a
//! pseudo-terminal on `armc emulate --twin` (an arm that measures) and plain `armc emulate` (hobby
//! servos: refused).

use crate::common;
use common::{armc, stderr, stdout, Cores, Emulator};

fn json(args: &[&str]) -> serde_json::Value {
    let o = armc(args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn an_open_loop_step_on_the_twin_gives_table_3_2s_speed_and_the_models_time_constant() {
    let v = json(&["experiment", "step", "--joint", "1", "--volts", "5", "--sim", "--format", "json"]);
    let speed = v["steady_speed_rad_s"].as_f64().unwrap();
    assert!((speed - 3.70856).abs() / 3.70856 < 0.03, "{speed}");
    let tau = v["time_constant_s"].as_f64().unwrap();
    let model = v["model"]["time_constant_s"].as_f64().unwrap();
    assert!((tau - model).abs() / model < 0.07, "{tau} vs {model}");
    assert!((v["gain_rad_s_per_v"].as_f64().unwrap() - speed / 5.0).abs() < 1e-9);
    assert!(v["steady_current_a"].as_f64().unwrap() > 0.0);
    assert_eq!(v["backend"], "twin");
    assert!(v["samples"].as_array().unwrap().len() > 50);
}

#[test]
fn a_velocity_step_reports_rise_settling_and_overshoot_as_text_and_svg() {
    let dir = std::env::temp_dir().join(format!("armc-experiment-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plot = dir.join("step.svg");
    let o = armc(&[
        "experiment",
        "velocity-step",
        "--joint",
        "1",
        "--speed",
        "2",
        "--sim",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    for word in ["velocity step to 2 rad/s", "settling (2 %)", "overshoot", "rise (10–90 %)"] {
        assert!(text.contains(word), "{text}");
    }
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    let v = json(&["experiment", "velocity-step", "--joint", "1", "--speed", "2", "--sim", "--format", "json"]);
    assert!(v["overshoot_pct"].as_f64().unwrap() < 5.0);
    assert!(v["time_constant_s"].is_null());
}

#[test]
fn nonsense_is_refused_with_usage_errors() {
    for args in [
        &["experiment", "step", "--joint", "4", "--volts", "5", "--sim"][..],
        &["experiment", "step", "--joint", "1", "--volts", "NaN", "--sim"],
        &["experiment", "step", "--joint", "1", "--volts", "5", "--duration", "1e9", "--sim"],
        &["experiment", "step", "--joint", "1", "--volts", "5"],
        &["experiment", "step", "--joint", "1", "--volts", "5", "--sim", "--port", "/dev/null"],
    ] {
        let o = armc(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    // Steps the motor cannot make are refused, not reported as if they had run.
    for (args, says) in [
        (&["experiment", "step", "--joint", "1", "--volts", "1e308", "--sim"][..], "supply"),
        (&["experiment", "velocity-step", "--joint", "1", "--speed", "1e308", "--sim"], "supply"),
    ] {
        let o = armc(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
}

fn run_json(args: &[&str]) -> (Option<i32>, serde_json::Value, String) {
    let o = armc(args);
    let v = serde_json::from_str(&stdout(&o)).unwrap_or(serde_json::Value::Null);
    (o.status.code(), v, stderr(&o))
}

#[test]
fn on_an_emulated_arm_that_measures_the_experiments_land_near_the_twins() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin"]);
    let step = ["experiment", "step", "--joint", "1", "--volts", "3", "--format", "json"];
    let (code, arm, err) = run_json(&[&step[..], &["--port", &emu.port]].concat());
    assert_eq!(code, Some(0), "{err}");
    let twin = json(&[&step[..], &["--sim"]].concat());
    assert_eq!(arm["backend"], emu.port.as_str());
    assert_eq!(arm["experiment"], "step");
    // The same keys, whichever the backend.
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&arm), keys(&twin));
    let near = |key: &str, tolerance: f64| {
        let (a, t) = (arm[key].as_f64().unwrap(), twin[key].as_f64().unwrap());
        assert!((a - t).abs() / t.abs() < tolerance, "{key}: arm {a}, twin {t}");
    };
    near("steady_speed_rad_s", 0.03);
    near("time_constant_s", 0.07);
    assert!(arm["steady_current_a"].as_f64().unwrap() > 0.0);
    // 200 Hz from the firmware, at most 100 Hz in the JSON's curve.
    assert!(arm["samples"].as_array().unwrap().len() > 80, "{}", arm["samples"]);
    assert!(arm["capped"].is_null());

    let vstep = ["experiment", "velocity-step", "--joint", "1", "--speed", "2", "--format", "json"];
    let (code, arm, err) = run_json(&[&vstep[..], &["--port", &emu.port]].concat());
    assert_eq!(code, Some(0), "{err}");
    let twin = json(&[&vstep[..], &["--sim"]].concat());
    let (a, t) = (arm["settling_s"].as_f64().unwrap(), twin["settling_s"].as_f64().unwrap());
    assert!((a - t).abs() / t < 0.15, "settling: arm {a}, twin {t}");
    assert!(arm["overshoot_pct"].as_f64().unwrap() < 5.0);
    assert!((arm["steady_speed_rad_s"].as_f64().unwrap() - 2.0).abs() < 0.04);
}

#[test]
fn the_firmware_caps_a_step_that_would_pass_the_speed_limit_and_says_so() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&["--twin"]);
    let (code, v, err) =
        run_json(&["experiment", "step", "--joint", "1", "--volts", "5", "--port", &emu.port, "--format", "json"]);
    assert_eq!(code, Some(0), "{err}");
    let note = v["capped"].as_str().unwrap_or_else(|| panic!("{v}"));
    assert!(note.contains("caps the step") && note.contains("speed limit"), "{note}");
    // j1's limit is 90°/s: 3.14 rad/s at its motor's shaft (2:1).
    let speed = v["steady_speed_rad_s"].as_f64().unwrap();
    assert!(speed > 2.0 && speed < 90f64.to_radians() * 2.0, "{speed}");
    // The figures are of the step made: the gain per volt applied.
    let volts = v["volts"].as_f64().unwrap();
    assert!(volts < 5.0, "{volts}");
    assert!((v["gain_rad_s_per_v"].as_f64().unwrap() - speed / volts).abs() < 1e-9);
}

#[test]
fn a_hobby_servo_build_is_refused_before_anything_moves() {
    let _cores = Cores::RealTime.take();
    let emu = Emulator::start(&[]);
    let o = armc(&["experiment", "step", "--joint", "1", "--volts", "3", "--port", &emu.port]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("cannot run motor experiments") && err.contains("--sim"), "{err}");
    assert!(!err.contains("moving j1"), "{err}");
    assert!(stdout(&o).is_empty());
}
