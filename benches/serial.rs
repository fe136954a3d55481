//! The link: bytes per setpoint, the highest setpoint rate 115200 baud sustains, the
//! host-to-firmware round trip over a pseudo-terminal (a Heartbeat answered by an Ack, through
//! the real frame codec and state machine), and the host's peak memory while it streams a
//! one-hour program (`WAIT 3600s`) against a one-minute one (`WAIT 60s`) for the same time —
//! flat, since setpoints are made from the plan as credit allows and a WAIT is one Dwell. Run
//! with `cargo bench --bench serial`.

use armc_fw_core::frame::{encode, Receiver, MAX_FRAME};
use armc_fw_core::protocol::{Command, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME};
use armc_lang::{compile, eval, RobotChoice, SourceFile};
use armc_robot::Robot;
use armc_runtime::serial::emulator::{serve, Options};
use armc_runtime::serial::host;
use std::alloc::{GlobalAlloc, Layout, System};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// The system allocator, counting the bytes in use and their high-water mark.
struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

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
    // Sizes, printed once: a full Setpoints frame as it goes on the wire.
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    for (i, p) in points.iter_mut().enumerate() {
        p.joints_mdeg = [12_345 + i as i32, 87_654, -95_432];
    }
    let mut payload = [0u8; 300];
    let n = Command::Setpoints { session: 0xBEEF, first: 123_456, count: 16, points }.encode(7, &mut payload).unwrap();
    let mut wire = [0u8; MAX_FRAME];
    let m = encode(&payload[..n], &mut wire).unwrap();
    let per = m as f64 / 16.0;
    let rate = 115_200.0 / 10.0 / per;
    eprintln!("a frame of 16 setpoints: {m} bytes on the wire, {per:.2} bytes per setpoint");
    eprintln!(
        "115200 baud (8N1) sustains {rate:.0} setpoints/s; 100 setpoints/s use {:.1}% of it",
        100.0 / rate * 100.0
    );
    streaming_memory();
    divan::main();
}

/// The emulator in a thread of this process; returns its port.
fn emulator() -> String {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let robot = Robot::default_robot();
        let _ = serve(&robot, Options::default(), &mut |p| {
            let _ = tx.send(p.to_string());
        });
    });
    rx.recv().unwrap()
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

fn streaming_memory() {
    let port = emulator();
    let streaming = Duration::from_secs(3);
    for wait in [60, 3600, 86_400, 60] {
        let (peak, ran) = peak_while_streaming(&port, wait, streaming);
        eprintln!("host streaming `WAIT {wait}s` for {ran:.1} s: peak heap {:.1} KiB", peak as f64 / 1024.0);
    }
}

/// One Heartbeat → Ack round trip through `armc emulate`'s server on a pseudo-terminal.
#[divan::bench(sample_count = 200)]
fn round_trip_over_a_pty(b: divan::Bencher) {
    let path = emulator();
    let mut port = serialport::new(&path, 115_200).timeout(Duration::from_millis(100)).open_native().unwrap();
    let mut seq = 0u8;
    let mut receiver = Receiver::default();
    let mut buf = [0u8; 512];
    let mut out = [0u8; MAX_FRAME];
    b.bench_local(|| {
        seq = seq.wrapping_add(1);
        let mut payload = [0u8; 8];
        let n = Command::Heartbeat.encode(seq, &mut payload).unwrap();
        let mut wire = [0u8; MAX_FRAME];
        let m = encode(&payload[..n], &mut wire).unwrap();
        port.write_all(&wire[..m]).unwrap();
        loop {
            let k = port.read(&mut buf).unwrap_or(0);
            for &byte in &buf[..k] {
                if let Some(len) = receiver.push(byte, &mut out) {
                    if let Some(Reply::Ack { seq: s, .. }) = Reply::decode(&out[..len]) {
                        if s == seq {
                            return;
                        }
                    }
                }
            }
        }
    });
}
