//! `armc experiment step | velocity-step`: the dissertation's motor experiments (Chapter 3–4) on
//! the twin or on the robot (the firmware's motor test, protocol 4), with their figures as text or
//! JSON and their curves as SVG or PNG.

use super::args::{ExperimentOpts, Format};
use super::exit::ExitCode;
use super::program::{check_outputs, robot_file, robot_or_exit};
use armc_runtime::experiment::{analyse, on_twin, Drive, Metrics, Response, Test};
use armc_runtime::motor;
use armc_runtime::serial::host::{self, experiment::run as on_port};
use serde_json::json;

/// Runs one experiment as the command line asked.
pub fn experiment(joint: u8, drive: Drive, duration_s: f64, opts: &ExperimentOpts) -> ExitCode {
    // The plot's name first: a name in no format armc writes is refused before anything runs.
    if let Some(Err(e)) = opts.plot.as_deref().map(armc::output::plot::format_of) {
        eprintln!("armc experiment: {e}");
        return ExitCode::UsageOrIo;
    }
    if !(1..=3).contains(&joint) {
        eprintln!("armc experiment: --joint is 1, 2 or 3 (the motors of j1, j2 and φ), not {joint}");
        return ExitCode::UsageOrIo;
    }
    let value = match drive {
        Drive::Volts(v) | Drive::Speed(v) => v,
    };
    // Each message names the one condition that failed.
    if !value.is_finite() || value == 0.0 {
        let flag = if matches!(drive, Drive::Volts(_)) { "--volts" } else { "--speed" };
        eprintln!("armc experiment: {flag} must be a non-zero number, but is {value}");
        return ExitCode::UsageOrIo;
    }
    if !(duration_s.is_finite() && duration_s <= 10.0) {
        eprintln!("armc experiment: --duration must be at most 10 s, but is {duration_s} s");
        return ExitCode::UsageOrIo;
    }
    let bound_s = f64::from(armc_runtime::experiment::TEST_MAX_MS) / 1000.0;
    if opts.port.is_some() && duration_s > bound_s {
        eprintln!(
            "armc experiment: the firmware's motor test lasts at most {bound_s} s: --duration up to that with --port"
        );
        return ExitCode::UsageOrIo;
    }
    let robot = match robot_or_exit(&opts.robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    // A step shorter than a few controller periods measures nothing.
    let shortest = 3.0 / robot.controller.rate_hz;
    if !(duration_s.is_finite() && duration_s >= shortest) {
        eprintln!(
            "armc experiment: --duration {duration_s} s is too short to measure: at least {shortest:.2} s (3 periods of the {} Hz controller)",
            robot.controller.rate_hz
        );
        return ExitCode::UsageOrIo;
    }
    // Past the supply the motor cannot go: a step beyond it would be reported as asked, not as run.
    let (supply, top) = (robot.motor.supply_v, motor::top_speed(&robot));
    // Below its friction the motor does not turn; below a hundredth of its top speed the
    // figures of a step would be noise.
    let m = &robot.motor;
    let breakaway = m.resistance_ohm * m.coulomb_friction_nm / m.back_emf_v_s_rad;
    match drive {
        Drive::Volts(v) if v.abs() <= breakaway => {
            eprintln!(
                "armc experiment: --volts {v} does not turn the motor: its friction holds it up to {breakaway:.2} V"
            );
            return ExitCode::UsageOrIo;
        }
        Drive::Speed(w) if w.abs() < top / 100.0 => {
            eprintln!(
                "armc experiment: --speed {w} rad/s is too slow to measure: at least {:.3} rad/s (a hundredth of the motor's top speed)",
                top / 100.0
            );
            return ExitCode::UsageOrIo;
        }
        Drive::Volts(_) | Drive::Speed(_) => {}
    }
    match drive {
        Drive::Volts(v) if v.abs() > supply => {
            eprintln!("armc experiment: --volts {v} is beyond the motors' {supply} V supply");
            return ExitCode::UsageOrIo;
        }
        Drive::Speed(w) if w.abs() > top => {
            eprintln!(
                "armc experiment: --speed {w} rad/s is beyond what the motor reaches at its {supply} V supply \
                 ({top:.2} rad/s at the shaft)"
            );
            return ExitCode::UsageOrIo;
        }
        Drive::Volts(_) | Drive::Speed(_) => {}
    }
    if let Some(plot) = &opts.plot {
        let inputs: Vec<_> = robot_file(Some(&opts.robot)).map(|p| ("the robot description", p)).into_iter().collect();
        if let Err(status) = check_outputs("experiment", &inputs, &[("--plot", plot.as_path())]) {
            return status;
        }
    }
    let test = Test { joint: usize::from(joint - 1), drive, duration_s };
    let response = match (&opts.port, opts.sim) {
        (None, true) => on_twin(&robot, &test),
        (Some(port), false) => on_port(port, opts.baud, &robot, &test, super::stop::flag(), &mut |e| {
            if let host::Event::Note(n) = e {
                eprintln!("armc experiment: {n}")
            }
        }),
        _ => {
            eprintln!("armc experiment: choose where to run: --sim for the digital twin, or --port PATH for the robot");
            return ExitCode::UsageOrIo;
        }
    };
    let response = match response {
        Ok(r) => r,
        Err(e) => {
            eprintln!("armc experiment: {e}");
            return ExitCode::ExecutionFault;
        }
    };
    let m = analyse(&response);
    if let Some(path) = &opts.plot {
        if let Err(e) = armc::output::plot::write_experiment(&response, path) {
            eprintln!("armc experiment: cannot write {}: {e}", path.display());
            return ExitCode::UsageOrIo;
        }
    }
    let model = Model::of(&robot, &test);
    match opts.format {
        Format::Json => println!("{}", to_json(&response, &m, &model)),
        Format::Human => print!("{}", to_text(&response, &m, &model)),
    }
    ExitCode::Success
}

/// What the identified motor model (the description's `[motor]`) predicts for the tested motor,
/// its load aside.
struct Model {
    time_constant_s: f64,
    steady_speed_rad_s: Option<f64>,
}

impl Model {
    fn of(robot: &armc_robot::Robot, test: &Test) -> Model {
        let steady = match test.drive {
            Drive::Volts(u) => Some(motor::steady_speed(&robot.motor, u)),
            Drive::Speed(w) => Some(w),
        };
        Model { time_constant_s: motor::time_constant(&robot.motor), steady_speed_rad_s: steady }
    }
}

fn what(r: &Response) -> String {
    let name = ["j1", "j2", "φ"][r.test.joint.min(2)];
    match r.test.drive {
        Drive::Volts(v) => format!("open-loop step of {v} V on motor {} ({name})", r.test.joint + 1),
        Drive::Speed(w) => {
            format!("velocity step to {w} rad/s on motor {} ({name}), PI + feed-forward", r.test.joint + 1)
        }
    }
}

fn opt(v: Option<f64>, scale: f64, unit: &str, digits: usize) -> String {
    v.map(|x| format!("{:.*} {unit}", digits, x * scale)).unwrap_or_else(|| "not reached".into())
}

fn to_text(r: &Response, m: &Metrics, model: &Model) -> String {
    let mut out = format!(
        "{} on the {} for {:.2} s\n",
        what(r),
        if r.backend == "twin" { "twin".to_string() } else { format!("robot at {}", r.backend) },
        r.samples.last().map(|s| s.t).unwrap_or(0.0)
    );
    for note in [&r.capped, &r.cut_short].into_iter().flatten() {
        out += &format!("  note: {note}\n");
    }
    let reference = model.steady_speed_rad_s.map(|w| format!("   (model: {w:.3} rad/s)")).unwrap_or_default();
    out += &format!("  steady speed     {:.3} rad/s{reference}\n", m.steady_speed_rad_s);
    if let Drive::Volts(_) = r.test.drive {
        out += &format!(
            "  time constant    {}   (model J/(B + K²/R): {:.1} ms)\n",
            opt(m.time_constant_s, 1000.0, "ms", 1),
            model.time_constant_s * 1000.0
        );
        out += &format!("  gain             {}\n", opt(m.gain_rad_s_per_v, 1.0, "rad/s/V", 3));
    }
    out += &format!("  rise (10–90 %)   {}\n", opt(m.rise_s, 1000.0, "ms", 0));
    out += &format!("  settling (2 %)   {}\n", opt(m.settling_s, 1000.0, "ms", 0));
    out += &format!("  overshoot        {:.1} %\n", m.overshoot_pct);
    out += &format!("  steady current   {}\n", opt(m.steady_current_a, 1.0, "A", 4));
    out
}

fn to_json(r: &Response, m: &Metrics, model: &Model) -> serde_json::Value {
    let (kind, volts, speed) = match r.test.drive {
        Drive::Volts(v) => ("step", Some(v), None),
        Drive::Speed(w) => ("velocity_step", None, Some(w)),
    };
    // The curve at 100 Hz at most: [t, speed, volts, amps].
    let mut samples = Vec::new();
    let mut next = 0.0;
    for s in &r.samples {
        if s.t + 1e-9 >= next {
            samples.push(json!([s.t, s.speed, s.volts, s.amps]));
            next = s.t + 0.01;
        }
    }
    json!({
        "experiment": kind,
        "backend": r.backend,
        "joint": r.test.joint + 1,
        "volts": volts,
        "speed_rad_s": speed,
        "duration_s": r.test.duration_s,
        "measured_s": r.samples.last().map(|s| s.t),
        "steady_speed_rad_s": m.steady_speed_rad_s,
        "time_constant_s": m.time_constant_s,
        "gain_rad_s_per_v": m.gain_rad_s_per_v,
        "rise_s": m.rise_s,
        "settling_s": m.settling_s,
        "overshoot_pct": m.overshoot_pct,
        "steady_current_a": m.steady_current_a,
        "model": { "time_constant_s": model.time_constant_s, "steady_speed_rad_s": model.steady_speed_rad_s },
        "capped": r.capped,
        "cut_short": r.cut_short,
        "samples": samples,
    })
}
