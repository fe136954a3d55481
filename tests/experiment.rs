//! `armc experiment`: the dissertation's motor experiments as commands, on the twin.

mod common;
use common::{armc, stderr, stdout};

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
}
