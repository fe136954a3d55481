//! `armc emulate`: the firmware's own logic behind a pseudo-terminal.

use super::exit::ExitCode;
use super::program::robot_or_exit;
#[cfg(unix)]
use std::io::Write;
use std::path::PathBuf;

pub fn emulate(
    robot: &str,
    log: Option<PathBuf>,
    start: Option<Vec<f64>>,
    twin: bool,
    flip: f64,
    drop: f64,
) -> ExitCode {
    if !(0.0..=1.0).contains(&flip) || !(0.0..=1.0).contains(&drop) {
        eprintln!("armc emulate: --flip-bytes and --drop-bytes are probabilities, from 0 to 1");
        return ExitCode::UsageOrIo;
    }
    let robot = match robot_or_exit(robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    let start_deg = start.map(|v| [v[0], v[1], v[2]]);
    if let Some(q) = start_deg {
        if let Err(b) = robot.check_limits(q) {
            eprintln!("armc emulate: --start-joints are outside the limits: {}", b.describe());
            return ExitCode::UsageOrIo;
        }
    }
    serve(&robot, start_deg, log, twin, flip, drop)
}

#[cfg(unix)]
fn serve(
    robot: &armc_robot::Robot,
    start_deg: Option<[f64; 3]>,
    log: Option<PathBuf>,
    twin: bool,
    flip: f64,
    drop: f64,
) -> ExitCode {
    let options = armc_runtime::serial::emulator::Options { start_deg, log, flip, drop, seed: 0x5EED, twin };
    let result = armc_runtime::serial::emulator::serve(robot, &options, &mut |port| {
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
    _flip: f64,
    _drop: f64,
) -> ExitCode {
    eprintln!(
        "armc emulate: the emulator serves the firmware on a pseudo-terminal, which this system does not have \
         (Linux and macOS do); run it there, or use the real arm with armc run --port COM3"
    );
    ExitCode::UsageOrIo
}
