//! Helpers for the end-to-end tests: run the real `armc` binary from the workspace root.

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `armc` to its end. A command that runs the twin (`--sim`, `view`, an experiment not on a
/// port) takes the busy cores' turn while it runs, unless its test holds a turn already.
pub fn armc(args: &[&str]) -> Output {
    let twin = args.contains(&"--sim")
        || args.first() == Some(&"view")
        || (args.first() == Some(&"experiment") && !args.contains(&"--port"));
    let _turn = twin.then(|| Cores::Busy.take());
    Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("armc runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The `.arm` files of a folder under the workspace root, as relative paths, sorted.
pub fn arm_files(dir: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join(dir))
        .expect("folder exists")
        .filter_map(|e| {
            let p = e.ok()?.path();
            let name = p.file_name()?.to_string_lossy().into_owned();
            (p.extension()? == "arm").then(|| format!("{dir}/{name}"))
        })
        .collect();
    v.sort();
    v
}

/// A file in this test process's own temporary folder.
pub fn tmp(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("armc-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// An `armc emulate` process (run from the workspace root) and the port it serves, killed when
/// dropped.
pub struct Emulator {
    pub child: std::process::Child,
    pub port: String,
}

impl Emulator {
    pub fn start(args: &[&str]) -> Emulator {
        use std::io::BufRead;
        let mut child = Command::new(env!("CARGO_BIN_EXE_armc"))
            .arg("emulate")
            .args(args)
            .current_dir(root())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("armc emulate starts");
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let port = line.trim().strip_prefix("port: ").unwrap_or_else(|| panic!("first line {line:?}")).to_string();
        assert!(port.starts_with("/dev/"), "{port}");
        Emulator { child, port }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Which tests share the cores. Those that stream to an emulated robot in real time (their
/// timing is the robot's: a 500 ms silence is a lost link, 200 ms the firmware's watchdog) take
/// turns with those that keep both cores busy (the twin, the browser); the tests of one group run
/// together, and a group waits while the other has tests running or waiting. A real-time test
/// takes its turn first thing; `armc` takes the busy turn for a command that runs the twin, and
/// the browser tests for their whole test. Tests in neither group (a check, a plan) run beside
/// either.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cores {
    RealTime,
    Busy,
}

/// A test's turn on the cores, held until dropped (a turn taken again on the thread that holds
/// one is that same turn: nothing to wait for).
pub struct Turn(Option<Cores>);

thread_local! {
    static HELD: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

struct Turns {
    running: Option<Cores>,
    holders: usize,
    /// Waiting tests of each group, so that a group that keeps starting tests cannot starve the
    /// other.
    waiting: [usize; 2],
}

static TURNS: std::sync::Mutex<Turns> = std::sync::Mutex::new(Turns { running: None, holders: 0, waiting: [0, 0] });
static TURN_CHANGED: std::sync::Condvar = std::sync::Condvar::new();

impl Cores {
    /// Waits for this group's turn. A test takes it on its own thread (a second take there is
    /// the same turn); a real-time test takes it first thing, before anything that could take
    /// the busy turn.
    pub fn take(self) -> Turn {
        if HELD.with(|h| h.get()) {
            return Turn(None);
        }
        let (me, other) = match self {
            Cores::RealTime => (0, 1),
            Cores::Busy => (1, 0),
        };
        let mut t = TURNS.lock().unwrap_or_else(|e| e.into_inner());
        t.waiting[me] += 1;
        let mut t = TURN_CHANGED
            .wait_while(t, |t| match t.running {
                None => false,
                Some(g) => g != self || t.waiting[other] > 0,
            })
            .unwrap_or_else(|e| e.into_inner());
        t.waiting[me] -= 1;
        t.running = Some(self);
        t.holders += 1;
        HELD.with(|h| h.set(true));
        Turn(Some(self))
    }
}

impl Drop for Turn {
    fn drop(&mut self) {
        let Some(group) = self.0 else { return };
        HELD.with(|h| h.set(false));
        let mut t = TURNS.lock().unwrap_or_else(|e| e.into_inner());
        debug_assert_eq!(t.running, Some(group));
        t.holders -= 1;
        if t.holders == 0 {
            t.running = None;
        }
        TURN_CHANGED.notify_all();
    }
}

/// What a program that is to be interrupted prints once the robot has left HOME.
pub const AWAY: &str = "away from HOME, moving on";

/// A program for tests that interrupt a run: it leaves HOME, says so (a PRINT, which `armc run`
/// passes on once the robot has played past it) and goes on moving for several seconds.
pub fn away_and_moving(group: &str) -> PathBuf {
    moving_program(group, "away_and_moving.arm", false)
}

/// [`away_and_moving`] with the magnet on from its start until just before its last move.
pub fn away_and_moving_holding(group: &str) -> PathBuf {
    moving_program(group, "away_and_moving_holding.arm", true)
}

fn moving_program(group: &str, name: &str, magnet: bool) -> PathBuf {
    let p = tmp(group, name);
    let (on, off) = if magnet { ("  MAGNET ON\n", "  MAGNET OFF\n") } else { ("", "") };
    let mut text = format!("PROC main()\n{on}  MOVJ JOINTS(40deg, 90deg, -90deg)\n");
    text.push_str(&format!("  PRINT \"{AWAY}\"\n"));
    for _ in 0..3 {
        text.push_str("  MOVJ JOINTS(-40deg, 90deg, -90deg)\n  MOVJ JOINTS(40deg, 90deg, -90deg)\n");
    }
    text.push_str(&format!("{off}  MOVJ HOME\nEND\n"));
    std::fs::write(&p, text).unwrap();
    p
}

/// `armc` (run from the workspace root) in the background, its stderr read line by line as it
/// comes, so that a test can wait for what it says, and its stdout kept whole.
pub struct Background {
    pub child: std::process::Child,
    lines: std::sync::mpsc::Receiver<String>,
    out: Option<std::thread::JoinHandle<String>>,
    pub err: String,
}

impl Background {
    pub fn start(args: &[&str]) -> Background {
        use std::io::BufRead;
        let mut child = Command::new(env!("CARGO_BIN_EXE_armc"))
            .args(args)
            .current_dir(root())
            .env("NO_COLOR", "1")
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("armc starts");
        let stdout = child.stdout.take().unwrap();
        let out = Some(std::thread::spawn(move || std::io::read_to_string(stdout).unwrap_or_default()));
        let (tx, lines) = std::sync::mpsc::channel();
        let err = std::io::BufReader::new(child.stderr.take().unwrap());
        std::thread::spawn(move || {
            for line in err.lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Background { child, lines, out, err: String::new() }
    }

    /// Waits until a line of stderr contains `text`, for up to `within`; whether one did.
    pub fn wait_for(&mut self, text: &str, within: std::time::Duration) -> bool {
        let deadline = std::time::Instant::now() + within;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    let found = line.contains(text);
                    self.err.push_str(&line);
                    self.err.push('\n');
                    if found {
                        return true;
                    }
                }
                Err(_) => return false,
            }
        }
    }

    /// [`Background::finish`], and all its stdout too.
    pub fn finish_with_out(mut self, within: std::time::Duration) -> (std::process::ExitStatus, String, String) {
        let out = self.out.take();
        let (status, err) = self.finish(within);
        // It has ended: its stdout is closed.
        (status, err, out.and_then(|h| h.join().ok()).unwrap_or_default())
    }

    /// Waits for the process to end, for up to `within` (then kills it and fails): its status and
    /// all its stderr.
    pub fn finish(mut self, within: std::time::Duration) -> (std::process::ExitStatus, String) {
        let deadline = std::time::Instant::now() + within;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.err.push_str(&line);
                    self.err.push('\n');
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    let _ = self.child.kill();
                    panic!("armc still runs after {within:?}; it said:\n{}", self.err);
                }
            }
        }
        // Its stderr is closed: it has ended, or is about to.
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return (status, std::mem::take(&mut self.err));
            }
            if std::time::Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("armc closed its stderr but still runs after {within:?}:\n{}", self.err);
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }

    /// Sends SIGINT, as Ctrl-C in a terminal does.
    pub fn interrupt(&self) {
        self.signal("INT");
    }

    /// Sends a signal by name: `INT`, `TERM`, `HUP`, `KILL`.
    pub fn signal(&self, name: &str) {
        let sent = Command::new("kill").args([&format!("-{name}"), &self.child.id().to_string()]).status().unwrap();
        assert!(sent.success());
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
