//! `armc run --port`: the program streamed to the robot (or the emulator) over serial.

use super::args::ProgramOpts;
use super::exit::ExitCode;
use super::program::load_plan;
use super::render::{progress_bar, say};
use super::run::RunOutputs;
use armc::output::plot;
use armc::output::run::mirror_text;
use armc_runtime::mirror::Mirror;
use armc_runtime::report::RunReport;
use armc_runtime::serial::host::{self, Event};
use std::path::Path;

/// How `run --port` runs: clearing a latched fault first, mirroring the twin.
#[derive(Clone, Copy, Debug, Default)]
pub struct PortOpts {
    pub clear_fault: bool,
    /// `--release-part` / `--keep-magnet`: what to do with a magnet on before the run.
    pub release_part: bool,
    pub keep_magnet: bool,
    pub mirror: bool,
}

pub fn run_port(
    path: &Path,
    port: &str,
    baud: u32,
    opts: PortOpts,
    outputs: &RunOutputs,
    window: plot::Window,
    program: &ProgramOpts,
) -> ExitCode {
    let guard = outputs.guard(Some(Path::new(port)));
    if let Err(status) = guard.check_command_line(path, program) {
        return status;
    }
    // The plot's name and window are checked before anything is planned or moves.
    if let Some(p) = &outputs.plot {
        if let Err(e) = plot::format_of(p).and_then(|_| window.check()) {
            eprintln!("armc run: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    let plan = match load_plan(path, program, &guard) {
        Ok(p) => p,
        Err(status) => return status,
    };
    if outputs.plot.is_some() {
        if let Err(e) = window.over(plan.duration) {
            eprintln!("armc run: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    // The robot's reports, kept only for the plot.
    let mut rows = Vec::new();
    let keep_rows = outputs.plot.is_some();
    let mut mirror = match opts.mirror.then(|| Mirror::new(&plan.robot, &plan)).transpose() {
        Ok(m) => m,
        Err(e) => {
            eprintln!("armc run: cannot build the twin for --mirror: {e}");
            return ExitCode::UsageOrIo;
        }
    };
    let (mut trace, summary) = match outputs.open(mirror.is_some(), false, &plan.robot.name) {
        Ok(o) => o,
        Err(status) => return status,
    };
    // Without the handler, Ctrl-C would kill the host with no Stop sent: the arm only has its
    // watchdog then.
    if !super::stop::installed() {
        eprintln!("armc run: Ctrl-C and stop signals cannot be caught here: refusing to drive the arm without a way to stop it");
        return ExitCode::UsageOrIo;
    }
    let stop = super::stop::flag();
    let bar = progress_bar("robot", 1);
    let magnet = match (opts.release_part, opts.keep_magnet) {
        (true, _) => host::HeldMagnet::Release,
        (false, true) => host::HeldMagnet::Keep,
        (false, false) => host::HeldMagnet::Refuse,
    };
    let host_opts = host::RunOptions { clear_fault: opts.clear_fault, magnet };
    let mut trouble_told = false;
    let result = host::run(port, baud, &plan, &host_opts, stop, &mut |e| match e {
        Event::Note(t) => say(&bar, &format!("armc run: {t}")),
        Event::Print(t) => say(&bar, &armc::output::diag::escape_controls(t)),
        Event::Progress { done, total, tracking_deg } => {
            if let Some(b) = &bar {
                b.set_length(total as u64);
                b.set_position(done as u64);
                let twin = mirror.as_ref().map(|m| format!(", {}", mirror_text(&m.gap()))).unwrap_or_default();
                b.set_message(format!("{done}/{total} ticks, tracking error {tracking_deg:.2}°{twin}"));
            }
        }
        Event::Telemetry { row, program_tick, .. } => {
            let twin = match (mirror.as_mut(), program_tick) {
                (Some(m), Some(tick)) => {
                    m.observe(tick, row.meas_deg);
                    if let (Some(why), false) = (m.trouble(), trouble_told) {
                        say(&bar, &format!("armc run: the mirrored twin stopped following the plan: {why}"));
                        trouble_told = true;
                    }
                    Some(m.twin_joints())
                }
                _ => None,
            };
            if let Some(t) = trace.as_mut() {
                match mirror {
                    Some(_) => t.row_mirrored(&row, twin),
                    None => t.row(&row),
                }
            }
            if keep_rows {
                rows.push(row);
            }
        }
    });
    // The host says Ctrl-C; the stop may have come from SIGTERM or a closed terminal.
    let mut result = result;
    if let Ok(r) = result.as_mut() {
        super::stop::name_the_cause(r);
    }
    if let Some(Err(status)) = trace.map(|t| t.finish(result.as_ref().ok())) {
        return status;
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (result, summary) = match (result, summary) {
        // A run that failed to start says so in its own summary: an earlier one's `ok` never stays.
        (Err(e), Some(s)) => {
            let backend = armc_runtime::report::Backend::Serial(Default::default());
            let _ = s.write(&RunReport::not_started(backend, &plan, e.to_string()));
            (Err(e), None)
        }
        other => other,
    };
    let mut report = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("armc run: {e}");
            return match e {
                host::StartError::Open(_) => ExitCode::UsageOrIo,
                host::StartError::Link(_) => ExitCode::ExecutionFault,
            };
        }
    };
    report.mirror = mirror.as_ref().map(Mirror::gap);
    // The plot is drawn whatever the run's end: a fault is what it is most wanted for.
    if let Some(p) = &outputs.plot {
        if let Err(e) = plot::write_run(&plan, &rows, None, window, p) {
            eprintln!("armc run: cannot write {}: {e}", p.display());
            return ExitCode::UsageOrIo;
        }
    }
    if let Some(Err(status)) = summary.map(|s| s.write(&report)) {
        return status;
    }
    let j = report.final_joints_deg;
    let e = report.max_tracking_error_deg;
    let link = report.serial().cloned().unwrap_or_default();
    println!(
        "{} on the robot at {port}: {:.2} s, {} of {} ticks played",
        path.display(),
        report.duration_s,
        link.played,
        link.setpoints
    );
    println!("  max tracking error j1 {:.2}°, j2 {:.2}°, j3 {:.2}°", e[0], e[1], e[2]);
    println!("  final joints       {:.2}°, {:.2}°, {:.2}°", j[0], j[1], j[2]);
    if let Some(g) = &report.mirror {
        println!("  mirror             {} over {} reports", mirror_text(g), g.samples);
    }
    if link.retransmitted > 0 || link.dropped > 0 {
        println!("  link               {} corrupted frames dropped, {} resends", link.dropped, link.retransmitted);
    }
    match &report.fault {
        None => {
            println!("  ok");
            ExitCode::Success
        }
        Some(f) => {
            println!("  {}", armc::output::run::verdict_text(&report));
            eprintln!("armc run: {} at t = {:.2} s: {}", f.kind.describe(), f.at_s, f.message);
            ExitCode::ExecutionFault
        }
    }
}
