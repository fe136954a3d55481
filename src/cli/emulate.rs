//! `armc emulate`: the firmware's own logic behind a pseudo-terminal.

use super::exit::ExitCode;
use super::program::{check_outputs, robot_file, robot_or_exit};
#[cfg(unix)]
use std::io::Write;
use std::path::PathBuf;

pub fn emulate(
    robot_spec: &str,
    log: Option<PathBuf>,
    start: Option<Vec<f64>>,
    twin: bool,
    (flip, drop, seed): (f64, f64, u64),
) -> ExitCode {
    if !(0.0..=1.0).contains(&flip) || !(0.0..=1.0).contains(&drop) {
        eprintln!("armc emulate: --flip-bytes and --drop-bytes are probabilities, from 0 to 1");
        return ExitCode::UsageOrIo;
    }
    let robot = match robot_or_exit(robot_spec) {
        Ok(r) => r,
        Err(status) => return status,
    };
    if let Err(e) = armc_runtime::serial::check_name(&robot) {
        eprintln!("armc emulate: {e}");
        return ExitCode::UsageOrIo;
    }
    if let Some(log) = &log {
        let inputs: Vec<_> = robot_file(Some(robot_spec)).map(|p| ("the robot description", p)).into_iter().collect();
        if let Err(status) = check_outputs("emulate", &inputs, &[("--log", log.as_path())]) {
            return status;
        }
    }
    if spec_is_file(robot_spec) {
        note_the_limits(robot_spec, &robot);
    }
    let start_deg = start.map(|v| [v[0], v[1], v[2]]);
    if let Some(q) = start_deg.filter(|q| q.iter().any(|a| !a.is_finite())) {
        eprintln!("armc emulate: --start-joints must be three finite angles, but are {} {} {}", q[0], q[1], q[2]);
        return ExitCode::UsageOrIo;
    }
    if let Some(q) = start_deg {
        if let Err(b) = robot.check_limits(q) {
            eprintln!("armc emulate: --start-joints are outside the limits: {}", b.describe());
            return ExitCode::UsageOrIo;
        }
    }
    serve(&robot, start_deg, log, twin, (flip, drop, seed))
}

fn spec_is_file(spec: &str) -> bool {
    matches!(armc_robot::description::resolve(spec, None), Ok(armc_robot::description::Source::File(_)))
}

/// The emulated firmware enforces the limits of the `--robot` file, and its twin (with `--twin`)
/// has that file's physics. A file that changes only physical parameters (motor, masses,
/// controller) keeps the limits digest of the built-in description of its name, so a host using
/// that description accepts the arm; one that changes limits, speeds or accelerations does not:
/// say which, on stderr (stdout's first line is the port).
fn note_the_limits(spec: &str, robot: &armc_robot::Robot) {
    use armc_runtime::serial::firmware_config;
    let digest = |r: &armc_robot::Robot| firmware_config(r, r.home.joints_deg).limits_digest();
    let Ok(built_in) = armc_robot::Robot::load(&robot.name, None, &armc::files::description_reader()) else {
        return;
    };
    let (ours, theirs) = (digest(robot), digest(&built_in));
    if ours == theirs {
        eprintln!(
            "armc emulate: {spec} enforces the limits of the built-in '{}' (digest {ours:08x}): a host using that \
             description accepts this arm",
            robot.name
        );
    } else {
        eprintln!(
            "armc emulate: warning: {spec} enforces other limits than the built-in '{}' (digest {ours:08x}, not \
             {theirs:08x}): a host using the built-in description refuses this arm; give it --robot {spec} too",
            robot.name
        );
    }
}

#[cfg(unix)]
fn serve(
    robot: &armc_robot::Robot,
    start_deg: Option<[f64; 3]>,
    log: Option<PathBuf>,
    twin: bool,
    (flip, drop, seed): (f64, f64, u64),
) -> ExitCode {
    // The log is opened here, before the emulator starts: the runtime writes no files.
    let log: Option<Box<dyn Write + Send>> = match log {
        Some(path) => match std::fs::File::create(&path) {
            Ok(file) => Some(Box::new(file)),
            Err(e) => {
                eprintln!("armc emulate: cannot create the log {}: {e}", path.display());
                return ExitCode::UsageOrIo;
            }
        },
        None => None,
    };
    let options = armc_runtime::serial::emulator::Options { start_deg, log, flip, drop, seed, twin };
    let result = armc_runtime::serial::emulator::serve(robot, options, &mut |port| {
        println!("port: {port}");
        let _ = std::io::stdout().flush();
    });
    match result {
        Ok(()) => ExitCode::Success,
        Err(e) => {
            eprintln!("armc emulate: {e}");
            ExitCode::UsageOrIo
        }
    }
}

/// The emulator opens a pseudo-terminal, which only Unix systems (Linux, macOS) have.
#[cfg(not(unix))]
fn serve(
    _robot: &armc_robot::Robot,
    _start_deg: Option<[f64; 3]>,
    _log: Option<PathBuf>,
    _twin: bool,
    _noise: (f64, f64, u64),
) -> ExitCode {
    eprintln!(
        "armc emulate: the emulator serves the firmware on a pseudo-terminal, which this system does not have \
         (Linux and macOS do); run it there, or use the real arm with armc run --port COM3"
    );
    ExitCode::UsageOrIo
}
