//! The command line (see docs/cli.md): one file per command, with the arguments, the terminal
//! output and the exit status apart. The writers of files are in [`armc::output`], the reading
//! of inputs in [`armc::files`].

/// Terminal output that never panics: after a hangup (the terminal gone: EIO) or into a closed
/// pipe, a line that cannot be written is dropped. (These shadow std's macros in every command.)
macro_rules! println {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// Messages on stderr also write their numbers as a person does (`1e308`, not 309 digits:
/// `armc_lang::diag::plain_numbers`).
macro_rules! eprintln {
    () => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr());
    }};
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let line = format!($($t)*);
        let _ = writeln!(std::io::stderr(), "{}", armc_lang::diag::plain_numbers(&line));
    }};
}

mod args;
mod check;
mod collide;
mod emulate;
mod exit;
mod experiment;
mod kin;
mod plan;
mod port;
mod program;
mod render;
mod run;
mod sim;
mod stop;
mod view;

use args::{Cli, Command, ExperimentCommand};
use clap::Parser;
pub use exit::ExitCode;

pub fn main() -> ExitCode {
    // First: a stop request (Ctrl-C, SIGTERM, a closed terminal) is the commands' to handle.
    if let Err(e) = stop::install() {
        eprintln!("armc: cannot catch Ctrl-C and stop signals: {e}");
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { ExitCode::UsageOrIo } else { ExitCode::Success };
        }
    };
    match cli.command {
        Command::Check { files, format, program } => check::check(files, format, &program),
        Command::Plan { file, format, dt, output, plot, window, program } => {
            plan::plan(&file, format, dt, output.as_deref(), (plot.as_deref(), window.window()), &program)
        }
        Command::Run {
            file,
            sim,
            port,
            baud,
            clear_fault,
            release_part,
            keep_magnet,
            mirror,
            trace,
            summary,
            plot,
            window,
            realtime,
            program,
        } => {
            let outputs = run::RunOutputs { trace, summary, plot };
            match (sim, port) {
                (true, _) => sim::run_sim(&file, &outputs, window.window(), realtime, &program),
                (false, Some(port)) => port::run_port(
                    &file,
                    &port,
                    baud,
                    port::PortOpts { clear_fault, release_part, keep_magnet, mirror },
                    &outputs,
                    window.window(),
                    &program,
                ),
                (false, None) => {
                    eprintln!(
                        "armc run: choose where to run: --sim for the digital twin, or --port PATH for the robot"
                    );
                    ExitCode::UsageOrIo
                }
            }
        }
        Command::View { file, output, trace, serve, addr, program } => {
            view::view(&file, &view::ViewOpts { output, trace, serve, addr }, &program)
        }
        Command::Emulate { robot, log, start_joints, twin, flip_bytes, drop_bytes, seed } => {
            emulate::emulate(&robot, log, start_joints, twin, (flip_bytes, drop_bytes, seed))
        }
        Command::Experiment(ExperimentCommand::Step { joint, volts, duration, opts }) => {
            experiment::experiment(joint, armc_runtime::experiment::Drive::Volts(volts), duration, &opts)
        }
        Command::Experiment(ExperimentCommand::VelocityStep { joint, speed, duration, opts }) => {
            experiment::experiment(joint, armc_runtime::experiment::Drive::Speed(speed), duration, &opts)
        }
        Command::Fk { j1, j2, j3, opts } => kin::fk(&[j1, j2, j3], &opts),
        Command::Ik { x, y, z, opts } => kin::ik(&[x, y, z], &opts),
    }
}
