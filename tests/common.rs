//! Helpers for the end-to-end tests: run the real `armc` binary from the workspace root.

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn armc(args: &[&str]) -> Output {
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
#[allow(dead_code)]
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
#[allow(dead_code)]
pub fn tmp(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("armc-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// An `armc emulate` process (run from the workspace root) and the port it serves, killed when
/// dropped.
#[allow(dead_code)]
pub struct Emulator {
    pub child: std::process::Child,
    pub port: String,
}

#[allow(dead_code)]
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
