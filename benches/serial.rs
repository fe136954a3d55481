//! The link: bytes per setpoint, the highest setpoint rate 115200 baud sustains, and the
//! host-to-firmware round trip over a pseudo-terminal (a Heartbeat answered by an Ack, through
//! the real frame codec and state machine). Run with `cargo bench --bench serial`. The host's
//! peak memory while it streams is measured by a package of its own, which counts allocations:
//! `cargo bench -p armc-bench-alloc` (benches/alloc/).

use armc_fw_core::frame::{encode, Receiver, MAX_FRAME};
use armc_fw_core::protocol::{Command, Reply, Setpoint, MAX_SETPOINTS_PER_FRAME};
use armc_robot::Robot;
use armc_runtime::serial::emulator::{serve_in_thread, Options};
use std::io::{Read, Write};
use std::time::Duration;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    divan::main();
}

/// The emulator in a thread of this process; returns its port.
fn emulator() -> String {
    serve_in_thread(Robot::default_robot(), Options::default()).expect("the emulator starts")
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
