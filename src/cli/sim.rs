//! `armc run --sim`: the program on the digital twin, with its progress and summary.

use super::args::ProgramOpts;
use super::exit::ExitCode;
use super::program::load_plan_in_cell;
use super::render::{print_io, print_plain, progress_bar, say};
use super::run::RunOutputs;
use armc::output::{plot, run};
use armc_cell::scene::Scene;
use armc_lang::{Code, Diagnostic};
use armc_planner::plan::Plan;
use armc_runtime::report::{RunReport, TraceRow};
use armc_runtime::twin::sim;
use std::path::Path;

/// Runs a program on the twin in its scene (`SCENE` or `--scene`; none: an empty cell). A
/// program whose only errors are collisions with its scene (E305) runs, after they are printed:
/// the twin shows the crash.
pub fn run_sim(
    path: &Path,
    outputs: &RunOutputs,
    window: plot::Window,
    realtime: bool,
    program: &ProgramOpts,
) -> ExitCode {
    let guard = outputs.guard(None);
    if let Err(status) = guard.check_command_line(path, program) {
        return status;
    }
    // The plot's name and window are checked before anything is planned or run.
    if let Some(p) = &outputs.plot {
        if let Err(e) = plot::format_of(p).and_then(|_| window.check()) {
            eprintln!("armc run: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    let (plan, scene) = match load_plan_in_cell(path, program, true, &guard) {
        Ok((p, s)) => (p, s.unwrap_or_default()),
        Err(status) => return status,
    };
    if outputs.plot.is_some() {
        if let Err(e) = window.over(plan.duration) {
            eprintln!("armc run: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    let in_a_cell = scene.table.is_some() || !scene.fixtures.is_empty() || !scene.parts.is_empty();
    let (mut trace, summary) = match outputs.open(false, in_a_cell, &plan.robot.name) {
        Ok(o) => o,
        Err(status) => return status,
    };
    let mut rows = Vec::new();
    let keep_rows = outputs.plot.is_some();
    let (mut report, wall) = match twin_run(
        &plan,
        &scene,
        realtime,
        &mut |row| {
            if let Some(t) = trace.as_mut() {
                t.row(row);
            }
            if keep_rows {
                rows.push(*row);
            }
        },
        None,
    ) {
        Ok(r) => r,
        Err((status, why)) => {
            // A run that failed says so in its own summary: an earlier one's `ok` never stays.
            if let Some(s) = summary {
                let backend = armc_runtime::report::Backend::Sim(armc_runtime::report::SimRun { physics_steps: 0 });
                let _ = s.write(&RunReport::not_started(backend, &plan, why));
            }
            return status;
        }
    };
    super::stop::name_the_cause(&mut report);
    if let Some(Err(status)) = trace.map(|t| t.finish(Some(&report))) {
        return status;
    }
    if let Some(Err(status)) = summary.map(|s| s.write(&report)) {
        return status;
    }
    if let Some(p) = &outputs.plot {
        let cell = in_a_cell.then_some(&scene);
        if let Err(e) = plot::write_run(&plan, &rows, cell, window, p) {
            print_io(format!("cannot write {}: {e}", p.display()));
            return ExitCode::UsageOrIo;
        }
    }
    print_summary(path, &report, wall, plan.robot.motion.following_error_deg);
    if let Some(f) = &report.fault {
        eprintln!("armc run: fault at t = {:.2} s: {}", f.at_s, f.message);
    }
    // Incidents and unmet goals were printed with the summary; they fail the run as a fault does.
    if report.ok() {
        ExitCode::Success
    } else {
        ExitCode::ExecutionFault
    }
}

/// The plan on the twin in its scene, with the progress bar and the program's PRINTs as they
/// are reached: `on_row` sees every trace row, `on_parts` (if given) the parts' poses after it.
/// The report and the wall time it took, or the exit status and why (the twin could not be
/// built).
pub(super) fn twin_run(
    plan: &Plan,
    scene: &Scene,
    realtime: bool,
    on_row: &mut dyn FnMut(&TraceRow),
    on_parts: Option<sim::OnParts>,
) -> Result<(RunReport, f64), (ExitCode, String)> {
    let bar = progress_bar("twin", 1000);
    let prints: Vec<(f64, String)> =
        plan.prints().map(|(t, p)| (t, armc::output::diag::escape_controls(p).into_owned())).collect();
    let mut next_print = 0;
    let started = std::time::Instant::now();
    let result = sim::run_observed(
        plan,
        scene,
        sim::Options { realtime, stop: Some(super::stop::flag()) },
        &mut |row| {
            while next_print < prints.len() && prints[next_print].0 <= row.t {
                say(&bar, &prints[next_print].1);
                next_print += 1;
            }
            on_row(row);
        },
        on_parts,
        &mut |t, end| {
            if let Some(b) = &bar {
                b.set_position((t / end * 1000.0) as u64);
                b.set_message(format!("{t:.1} / {end:.1} s"));
            }
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    match result {
        Ok(r) => Ok((r, started.elapsed().as_secs_f64())),
        Err(e) => {
            let why = format!("cannot build the twin: {e}");
            print_plain(&Diagnostic::whole_file(Code::E500, why.clone()));
            Err((ExitCode::UsageOrIo, why))
        }
    }
}

pub(super) fn print_summary(path: &Path, r: &RunReport, wall: f64, tolerance: f64) {
    let e = r.max_tracking_error_deg;
    let j = r.final_joints_deg;
    println!(
        "{} on the twin: {:.2} s simulated in {:.2} s ({:.0}x real time)",
        path.display(),
        r.duration_s,
        wall,
        r.duration_s / wall.max(1e-9)
    );
    println!("  motions            {}", r.motions);
    println!("  max tracking error j1 {:.2}°, j2 {:.2}°, j3 {:.2}° (fault beyond {tolerance}°)", e[0], e[1], e[2]);
    if let Some(tcp) = r.max_tcp_error_mm {
        println!("  max TCP error      {tcp:.1} mm");
    }
    println!("  final joints       {:.2}°, {:.2}°, {:.2}°", j[0], j[1], j[2]);
    if !r.parts.is_empty() {
        println!("  parts moved        {} of {}", r.parts_moved(), r.parts.len());
        for p in &r.parts {
            let f = |v: [f64; 3]| format!("({:.0}, {:.0}, {:.0})", v[0], v[1], v[2]);
            println!(
                "    {:<12} {} → {} mm{}",
                p.name,
                f(p.start_mm),
                f(p.end_mm),
                if p.held { " (still held)" } else { "" }
            );
        }
    }
    for i in &r.incidents {
        println!("{}", run::incident_text(i));
    }
    if let Some(g) = r.goals {
        println!("  goals met          {} of {}", g.met, g.total);
    }
    println!("  {}", run::verdict_text(r));
}
