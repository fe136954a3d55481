//! `armc view`: the program checked, planned and run on the twin as `run --sim` does, then one
//! self-contained HTML page that replays it in 3D (plan, twin, and a recorded real arm) —
//! written next to the program or to `-o`, or served on localhost with `--serve`.

use super::args::ProgramOpts;
use super::exit::ExitCode;
use super::program::{load_plan_in_cell, read_program, Guard};
use super::render::{print_io, print_plain};
use super::sim::{print_summary, twin_run};
use armc::files;
use armc::output::view;
use armc_cell::arm::ArmShapes;
use armc_lang::{Code, Diagnostic};
use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};

/// Where `--serve` listens without `--addr`.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

pub struct ViewOpts {
    pub output: Option<PathBuf>,
    pub trace: Option<PathBuf>,
    pub serve: bool,
    pub addr: Option<String>,
}

/// `pick.arm` → `pick.view.html`, beside it.
pub fn default_output(program: &Path) -> PathBuf {
    program.with_extension("view.html")
}

pub fn view(path: &Path, opts: &ViewOpts, program: &ProgramOpts) -> ExitCode {
    view_or_exit(path, opts, program).unwrap_or_else(|status| status)
}

fn view_or_exit(path: &Path, opts: &ViewOpts, program: &ProgramOpts) -> Result<ExitCode, ExitCode> {
    let output = match (&opts.output, opts.serve) {
        (Some(o), _) => Some(o.clone()),
        (None, false) => Some(default_output(path)),
        // Served: written only where -o says.
        (None, true) => None,
    };
    let outputs: Vec<files::Named> = output.as_deref().map(|o| ("the page", o)).into_iter().collect();
    let inputs: Vec<files::Named> = opts.trace.as_deref().map(|p| ("the trace", p)).into_iter().collect();
    let guard = Guard { command: "view", outputs, inputs, port: None };
    // What the command line names, before the trace is read or anything runs.
    guard.check_command_line(path, program)?;
    // The trace is read before anything runs: a bad one fails at once.
    let rows = match &opts.trace {
        Some(p) => Some(read_trace(p)?),
        None => None,
    };
    let listener = match opts.serve {
        true => Some(bind(opts.addr.as_deref().unwrap_or(DEFAULT_ADDR))?),
        false => None,
    };
    let (plan, scene) = load_plan_in_cell(path, program, true, &guard).map(|(p, s)| (p, s.unwrap_or_default()))?;
    let source = read_program(path).map_err(|e| {
        print_plain(&Diagnostic::whole_file(Code::E001, e.to_string()));
        ExitCode::UsageOrIo
    })?;
    let arm =
        ArmShapes::from_robot(&plan.robot).map_err(|e| internal(format!("cannot build the arm's shapes: {e}")))?;
    let robot = &plan.robot;
    let row_dt = armc_runtime::servo_loop::steps_per_period(robot) as f64 / robot.twin.physics_hz;
    let dt = view::sample_dt(plan.duration, scene.parts.len(), row_dt);
    let twin = std::cell::RefCell::new(view::Twin::new(dt, scene.parts.iter().map(|p| p.name.clone())));
    let (report, wall) = twin_run(
        &plan,
        &scene,
        false,
        &mut |row| twin.borrow_mut().row(row),
        Some(&mut |poses| twin.borrow_mut().parts(poses)),
    )
    .map_err(|(status, _)| status)?;
    let twin = twin.into_inner();
    print_summary(path, &report, wall, robot.motion.following_error_deg);
    if let Some(f) = &report.fault {
        eprintln!("armc view: fault at t = {:.2} s: {}", f.at_s, f.message);
    }
    let status = if report.ok() { ExitCode::Success } else { ExitCode::ExecutionFault };
    let real = rows.map(|r| view::real::Real::new(&plan, &r, dt, &|t| twin.joints_at(t)));
    let title = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    let inputs = view::Inputs {
        title: &title,
        source: &source.text,
        exit_status: status.code(),
        plan: &plan,
        scene: &scene,
        arm: &arm,
        report: &report,
        twin: &twin,
        real: real.as_ref(),
        dt,
    };
    let data = view::data(&inputs).map_err(internal)?;
    let page = view::page(&title, &data);
    if let Some(o) = &output {
        armc::files::write_whole(o, page.as_bytes()).map_err(|e| {
            print_io(format!("cannot write {}: {e}", o.display()));
            ExitCode::UsageOrIo
        })?;
        println!("wrote {}", o.display());
    }
    Ok(match listener {
        Some(l) => serve(l, page.as_bytes()),
        None => status,
    })
}

fn internal(message: String) -> ExitCode {
    print_plain(&Diagnostic::whole_file(Code::E500, message));
    ExitCode::UsageOrIo
}

fn read_trace(path: &Path) -> Result<Vec<view::real::Row>, ExitCode> {
    let text = files::read_text(path, "trace", files::MAX_BYTES).map_err(|e| {
        print_io(e.to_string());
        ExitCode::UsageOrIo
    })?;
    view::real::parse(&text).map_err(|e| {
        print_io(format!("cannot read trace {}: {e}", path.display()));
        ExitCode::UsageOrIo
    })
}

fn bind(addr: &str) -> Result<std::net::TcpListener, ExitCode> {
    std::net::TcpListener::bind(addr).map_err(|e| {
        eprintln!("armc view: cannot listen on {addr}: {e}");
        ExitCode::UsageOrIo
    })
}

/// Serves the page until a stop is asked for (Ctrl-C, SIGTERM, a closed terminal): GET of `/` or `/index.html`; anything
/// else is 404. One connection at a time, each given a few seconds to say what it wants.
fn serve(listener: std::net::TcpListener, page: &[u8]) -> ExitCode {
    match listener.local_addr() {
        Ok(a) => println!("serving http://{a}/"),
        Err(e) => {
            eprintln!("armc view: cannot serve: {e}");
            return ExitCode::UsageOrIo;
        }
    }
    let _ = std::io::stdout().flush();
    // The accept loop wakes every 50 ms to see whether a stop was asked for.
    if let Err(e) = listener.set_nonblocking(true) {
        eprintln!("armc view: cannot serve: {e}");
        return ExitCode::UsageOrIo;
    }
    loop {
        if super::stop::requested() {
            eprintln!("armc view: stopped serving ({})", super::stop::cause());
            return ExitCode::Success;
        }
        let mut stream = match listener.accept() {
            Ok((s, _)) => s,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(std::time::Duration::from_millis(50));
                continue;
            }
            Err(_) => continue,
        };
        let _ = stream.set_nonblocking(false);
        let _ = stream.set_read_timeout(Some(std::time::Duration::from_secs(5)));
        let _ = stream.set_write_timeout(Some(std::time::Duration::from_secs(30)));
        let request = read_request(&stream);
        let words: Vec<&str> = request.as_deref().unwrap_or("").split_whitespace().collect();
        let (status, body, kind): (&str, &[u8], &str) = match words.as_slice() {
            ["GET", "/" | "/index.html", ..] => ("200 OK", page, "text/html; charset=utf-8"),
            _ => ("404 Not Found", b"not found\n", "text/plain; charset=utf-8"),
        };
        let head = format!(
            "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
            body.len()
        );
        let _ = stream.write_all(head.as_bytes()).and_then(|_| stream.write_all(body)).and_then(|_| stream.flush());
    }
}

/// The request line of an HTTP request, its headers read and dropped (at most 16 KiB in all).
fn read_request(stream: &std::net::TcpStream) -> Option<String> {
    let mut reader = std::io::BufReader::new(stream.take(16 << 10));
    let mut first = String::new();
    reader.read_line(&mut first).ok()?;
    loop {
        let mut line = String::new();
        match reader.read_line(&mut line) {
            Ok(0) | Err(_) => break,
            Ok(_) if line.trim().is_empty() => break,
            Ok(_) => {}
        }
    }
    Some(first.trim().to_string())
}
