//! The host's peak memory while it streams a one-hour program (`WAIT 3600s`, the longest WAIT
//! the language allows) against a one-minute one (`WAIT 60s`), each for the same wall time, to
//! the emulator in a thread of this process — flat, since setpoints are made from the plan as
//! credit allows and a WAIT is one Dwell. Run with `cargo bench -p armc-bench-alloc`.
//!
//! The heap is counted by a global allocator over the system's: the bytes in use and their
//! high-water mark. That allocator is the only unsafe code in the workspace (see Cargo.toml).

use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_robot::Robot;
use armc_runtime::serial::emulator::{serve_in_thread, Options};
use armc_runtime::serial::host;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// The system allocator, counting the bytes in use and their high-water mark.
struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed to the system allocator unchanged, with the caller's own layout
// and pointer; the counters are plain atomics beside it.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let port = emulator();
    let streaming = Duration::from_secs(3);
    for wait in [60, 3600, 60] {
        let (peak, ran) = peak_while_streaming(&port, wait, streaming);
        eprintln!("host streaming `WAIT {wait}s` for {ran:.1} s: peak heap {:.1} KiB", peak as f64 / 1024.0);
    }
}

/// The emulator in a thread of this process; returns its port.
fn emulator() -> String {
    serve_in_thread(Robot::default_robot(), Options::default()).expect("the emulator starts")
}

/// The host's peak heap (above what was in use when it started) while it streams a program
/// with a WAIT of `wait_s` for `streaming` of wall time, then is stopped as by Ctrl-C.
fn peak_while_streaming(port: &str, wait_s: u32, streaming: Duration) -> (usize, f64) {
    let src = format!("PROC main()\n  MOVJ JOINTS(10deg, 90deg, -90deg)\n  WAIT {wait_s}s\n  MOVJ HOME\nEND\n");
    let file = SourceFile::new("wait.arm", src.as_str());
    let compiled = compile(&file, &RobotChoice::default(), &eval::Options::default());
    let plan = armc_planner::build::plan(compiled.motion_program().expect("the program checks"));
    let stop = AtomicBool::new(false);
    let base = IN_USE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let report = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(streaming);
            stop.store(true, Ordering::SeqCst);
        });
        host::run(port, 115_200, &plan, &host::RunOptions::default(), &stop, &mut |_| {}).expect("the run starts")
    });
    let peak = PEAK.load(Ordering::Relaxed) - base;
    (peak, report.duration_s)
}
