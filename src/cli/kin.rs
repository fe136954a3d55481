//! `armc fk` and `armc ik`: the robot's kinematics on the command line.

use super::args::{Format, RobotArg};
use super::exit::ExitCode;
use super::program::robot_or_exit;
use super::render::print_plain;
use armc::output::diag::to_json;
use armc_lang::{Code, Diagnostic, SourceFile};

pub fn fk(j: &[f64], opts: &RobotArg) -> ExitCode {
    let robot = match robot_or_exit(&opts.robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    let q = [j[0], j[1], j[2]];
    if let Err(b) = robot.check_limits(q) {
        print_plain(&Diagnostic::whole_file(
            Code::W301,
            format!("the angles are outside the limits: {}", b.describe()),
        ));
    }
    let p = robot.fk(q);
    match opts.format {
        Format::Human => println!("{:.3} {:.3} {:.3}", p[0], p[1], p[2]),
        Format::Json => println!("{}", serde_json::json!({"x": p[0], "y": p[1], "z": p[2]})),
    }
    ExitCode::Success
}

pub fn ik(p: &[f64], opts: &RobotArg) -> ExitCode {
    let robot = match robot_or_exit(&opts.robot) {
        Ok(r) => r,
        Err(status) => return status,
    };
    match robot.ik([p[0], p[1], p[2]]) {
        Ok(q) => {
            match opts.format {
                Format::Human => println!("{:.3} {:.3} {:.3}", q[0], q[1], q[2]),
                Format::Json => println!("{}", serde_json::json!({"j1": q[0], "j2": q[1], "j3": q[2]})),
            }
            ExitCode::Success
        }
        Err(e) => {
            let code = if e.is_limit() { Code::E301 } else { Code::E300 };
            let at = format!(
                "({}, {}, {}) mm",
                armc_robot::fmt::number(p[0]),
                armc_robot::fmt::number(p[1]),
                armc_robot::fmt::number(p[2])
            );
            let d = Diagnostic::whole_file(
                code,
                if e.is_limit() {
                    format!("{at} breaks a limit: {}", e.describe())
                } else {
                    format!("{at} cannot be reached: {}", e.describe())
                },
            );
            match opts.format {
                Format::Human => print_plain(&d),
                Format::Json => eprintln!("{}", to_json(&d, &SourceFile::new("", ""))),
            }
            ExitCode::ProgramErrors
        }
    }
}
