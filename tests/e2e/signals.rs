//! Every ending finishes its files: Ctrl-C (SIGINT), SIGTERM and a closed terminal (SIGHUP)
//! stop a run on the twin, a plan being written, a served page and a run on the arm the way a
//! stop should — the arm told to stop, the trace and summary complete, exit 3 — and SIGKILL
//! leaves a trace readable up to its last second.

use crate::common::{self, *};
use std::path::Path;
use std::time::{Duration, Instant};

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("signals", name)
}

/// `run --sim --realtime` on the pick-and-place example, its trace (and summary) where said.
fn realtime_run(trace: &Path, summary: Option<&Path>) -> Background {
    let _ = std::fs::remove_file(trace);
    let mut args =
        vec!["run", "--sim", "--realtime", "examples/pick_and_place.arm", "--trace", trace.to_str().unwrap()];
    if let Some(s) = summary {
        args.extend(["--summary", s.to_str().unwrap()]);
    }
    Background::start(&args)
}

/// Waits until `path` holds more than `bytes`, for up to `within`.
fn wait_for_size(path: &Path, bytes: u64, within: Duration) -> bool {
    let deadline = Instant::now() + within;
    while Instant::now() < deadline {
        if std::fs::metadata(path).is_ok_and(|m| m.len() > bytes) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// The messages an MCAP reader reads, and the error it stopped at, if any.
fn messages(bytes: &[u8], options: enumset::EnumSet<mcap::read::Options>) -> (usize, Option<String>) {
    let stream = match mcap::MessageStream::new_with_options(bytes, options) {
        Ok(s) => s,
        Err(e) => return (0, Some(e.to_string())),
    };
    let mut n = 0;
    for m in stream {
        if let Err(e) = m {
            return (n, Some(e.to_string()));
        }
        n += 1;
    }
    (n, None)
}

/// A real-time run on the twin, a trace in MCAP, a summary: each signal stops it at once with
/// the files complete and the signal named.
#[test]
fn a_signal_stops_a_twin_run_with_its_trace_and_summary_finished() {
    for (sig, named) in
        [("INT", "stopped by Ctrl-C"), ("TERM", "stopped by SIGTERM"), ("HUP", "stopped by a closed terminal (SIGHUP)")]
    {
        let (trace, summary) = (tmp(&format!("{sig}.mcap")), tmp(&format!("{sig}.json")));
        let run = realtime_run(&trace, Some(&summary));
        // The trace has its first seconds on disk: the run is under way.
        assert!(wait_for_size(&trace, 30_000, Duration::from_secs(20)), "{sig}: no trace written");
        let asked = Instant::now();
        run.signal(sig);
        let (status, err, out) = run.finish_with_out(Duration::from_secs(20));
        assert!(asked.elapsed() < Duration::from_secs(5), "{sig}: took {:?} to stop", asked.elapsed());
        assert_eq!(status.code(), Some(3), "{sig}: {err}");
        assert!(err.contains(named), "{sig}: {err}");
        assert!(out.trim_end().ends_with("STOPPED"), "{sig}: {out}");
        let bytes = std::fs::read(&trace).unwrap();
        let (n, error) = messages(&bytes, enumset::EnumSet::empty());
        assert!(error.is_none(), "{sig}: the MCAP is not whole: {error:?}");
        assert!(n > 100, "{sig}: {n} messages");
        assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "{sig}: the MCAP has its summary section");
        let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        assert_eq!(
            (s["ok"].as_bool(), s["fault"]["kind"].as_str()),
            (Some(false), Some("stop_requested")),
            "{sig}: {s}"
        );
        assert!(s["fault"]["message"].as_str().unwrap().starts_with(named), "{sig}: {s}");
    }
}

/// SIGKILL cannot be caught: what is on disk is every record but the last second's, in whole
/// records — MCAP chunks a reader takes without the file's end (up to the chunk the kill cut
/// short), CSV rows of every column.
#[test]
fn sigkill_during_a_trace_leaves_a_readable_prefix() {
    for name in ["killed.mcap", "killed.csv"] {
        let trace = tmp(name);
        let run = realtime_run(&trace, None);
        // A second or two on disk (an MCAP chunk a second; CSV rows of a second at a time).
        let enough = if name.ends_with(".mcap") { 30_000 } else { 3_000 };
        assert!(wait_for_size(&trace, enough, Duration::from_secs(20)), "{name}: no trace written");
        run.signal("KILL");
        let _ = run.finish(Duration::from_secs(10));
        let bytes = std::fs::read(&trace).unwrap();
        if name.ends_with(".mcap") {
            assert!(messages(&bytes, enumset::EnumSet::empty()).1.is_some(), "a killed MCAP has no end");
            // Every chunk ended before the kill reads; the reader stops at the one it cut short.
            let (n, _) = messages(&bytes, mcap::read::Options::IgnoreEndMagic.into());
            assert!(n > 100, "{n} messages");
        } else {
            let text = String::from_utf8(bytes).unwrap();
            let columns = text.lines().next().unwrap().split(',').count();
            assert!(text.lines().count() > 30 && text.ends_with('\n'), "{} lines", text.lines().count());
            assert!(text.lines().all(|l| l.split(',').count() == columns), "a torn row");
        }
    }
}

/// A plan stopped while it is written leaves no file (an earlier one stays) and no temporary one.
#[test]
fn ctrl_c_on_a_plan_being_written_leaves_the_earlier_file() {
    let program = tmp("long.arm");
    let body: String = (0..400)
        .map(|i| format!("  MOVL POSE(240mm, {}mm, 120mm) V=20mm/s\n", if i % 2 == 0 { -60 } else { 60 }))
        .collect();
    std::fs::write(&program, format!("PROC main()\n  MOVJ POSE(240mm, -60mm, 120mm)\n{body}END\n")).unwrap();
    let out = tmp("long.mcap");
    std::fs::write(&out, "an earlier plan").unwrap();
    let run = Background::start(&["plan", program.to_str().unwrap(), "--dt", "1ms", "-o", out.to_str().unwrap()]);
    std::thread::sleep(Duration::from_millis(300));
    run.interrupt();
    let (status, err) = run.finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains(&format!("stopped by Ctrl-C: {} not written", out.display())), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "an earlier plan");
    let dir = out.parent().unwrap();
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.contains("long.mcap") && n.ends_with(".armc-part"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_served_page_stops_on_sigterm() {
    use std::io::BufRead;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(["view", "--serve", "--addr", "127.0.0.1:0", "examples/units_demo.arm"])
        .current_dir(root())
        .env("NO_COLOR", "1")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Served once it says where.
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    while !line.starts_with("serving http://") {
        line.clear();
        assert!(out.read_line(&mut line).unwrap() > 0, "armc view ended before serving");
    }
    let asked = Instant::now();
    let sent = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    while child.try_wait().unwrap().is_none() {
        assert!(asked.elapsed() < Duration::from_secs(5), "still serving after SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert!(asked.elapsed() < Duration::from_secs(2), "took {:?}", asked.elapsed());
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains("stopped serving (SIGTERM)"));
}

/// On the arm, SIGTERM is Ctrl-C: the robot is told to stop (a Stop frame after the last
/// setpoint in the emulator's log), exit 3, the signal named.
#[test]
fn sigterm_on_the_arm_sends_stop() {
    use armc_fw_core::protocol::Command as Cmd;
    let _cores = Cores::RealTime.take();
    let log = tmp("term.log");
    let emu = Emulator::start(&["--log", log.to_str().unwrap()]);
    let run = Background::start(&["run", "--port", &emu.port, "examples/units_demo.arm"]);
    // Under way: the run's setpoints are streaming (the program lasts 4.6 s).
    std::thread::sleep(Duration::from_millis(1500));
    run.signal("TERM");
    let (status, err) = run.finish(Duration::from_secs(30));
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("stopped by SIGTERM"), "{err}");
    std::thread::sleep(Duration::from_millis(300));
    let text = std::fs::read_to_string(&log).unwrap();
    let sent: Vec<Cmd> = text
        .lines()
        .filter_map(|line| {
            let mut parts = line.split(' ');
            let (Some(_), Some("host"), Some(hex)) = (parts.next(), parts.next(), parts.next()) else { return None };
            let bytes: Vec<u8> =
                (0..hex.len() / 2).map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap()).collect();
            Cmd::decode(&bytes).map(|(_, c)| c)
        })
        .collect();
    let last_setpoints = sent.iter().rposition(|c| matches!(c, Cmd::Setpoints { .. })).expect("setpoints were sent");
    assert!(sent[last_setpoints..].iter().any(|c| matches!(c, Cmd::Stop)), "no Stop after the last setpoints");
}
