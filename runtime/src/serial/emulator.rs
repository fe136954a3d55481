//! `armc emulate`: the firmware's own state machine on this computer, behind a pseudo-terminal
//! that opens like the robot's serial port. Ideal servos: the arm is where it is commanded.

use super::link::{send, FrameReader};
use armc_fw_core::machine::Machine;
use armc_fw_core::protocol::Reply;
use armc_lang::robot::Robot;
use serialport::{SerialPort, TTYPort};
use std::io::{self, Read, Write};
use std::time::{Duration, Instant};

#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Where the arm stands at start (j1, j2, j3 in degrees); HOME by default.
    pub start_deg: Option<[f64; 3]>,
    /// Record every frame, both ways, to this file.
    pub log: Option<std::path::PathBuf>,
    /// Probability that a byte on the link (either way) is flipped, and that one is dropped:
    /// a noisy cable, to test that corrupted frames are never executed.
    pub flip: f64,
    pub drop: f64,
    pub seed: u64,
}

/// A tiny deterministic generator for the link's noise.
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The link's far end, with optional noise on what passes.
struct Wire {
    port: TTYPort,
    noise: Noise,
    flip: f64,
    drop: f64,
}

impl Wire {
    fn mangle(&mut self, bytes: &[u8]) -> Vec<u8> {
        let mut out = Vec::with_capacity(bytes.len());
        for &b in bytes {
            if self.drop > 0.0 && self.noise.next() < self.drop {
                continue;
            }
            let b = if self.flip > 0.0 && self.noise.next() < self.flip { b ^ (1 << (self.noise.next() * 8.0) as u8) } else { b };
            out.push(b);
        }
        out
    }
}

impl Read for Wire {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let mut raw = vec![0u8; buf.len()];
        let n = self.port.read(&mut raw)?;
        let m = self.mangle(&raw[..n]);
        buf[..m.len()].copy_from_slice(&m);
        Ok(m.len())
    }
}

impl Write for Wire {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let m = self.mangle(buf);
        self.port.write_all(&m)?;
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(()) // see `link::send`: never tcdrain a pseudo-terminal
    }
}

/// Serves until the process is killed (or the terminal fails). `ready` receives the path of the
/// port to open, once it can be opened.
pub fn serve(robot: &Robot, options: &Options, ready: &mut dyn FnMut(&str)) -> io::Result<()> {
    let (mut master, slave) = TTYPort::pair().map_err(io::Error::other)?;
    let path = slave.name().ok_or_else(|| io::Error::other("the pseudo-terminal has no name"))?;
    // Keep the far end open (never read it here), so the port survives a host that closes it.
    let _slave = slave;
    master.set_timeout(Duration::from_millis(1)).map_err(io::Error::other)?;
    let mut log = match &options.log {
        Some(p) => Some(io::BufWriter::new(std::fs::File::create(p)?)),
        None => None,
    };
    let start = options.start_deg.unwrap_or(robot.home.joints_deg);
    let mut machine = Machine::new(super::firmware_config(robot, start));
    let mut wire = Wire { port: master, noise: Noise(options.seed | 1), flip: options.flip, drop: options.drop };
    let mut reader = FrameReader::default();
    ready(&path);
    let t0 = Instant::now();
    let now_ms = || t0.elapsed().as_millis() as u32;
    let mut next_tick = 10u32;
    let mut next_telemetry = 50u32;
    let mut host_seen = false;
    let mut reply_buf = [0u8; 300];
    loop {
        let payloads = match reader.poll(&mut wire) {
            Ok(p) => p,
            // No host has the port open: wait for one.
            Err(e) if e.raw_os_error() == Some(5) => {
                std::thread::sleep(Duration::from_millis(5));
                Vec::new()
            }
            Err(e) => return Err(e),
        };
        for p in payloads {
            let t = now_ms();
            if let Some(l) = log.as_mut() {
                writeln!(l, "{t} host {}", hex(&p))?;
            }
            // Replies echoed back by a terminal still in cooked mode are not commands.
            if p.first().is_some_and(|b| *b >= 0x80) {
                continue;
            }
            host_seen = true;
            if let Some(reply) = machine.on_payload(&p, t) {
                if let Some(n) = reply.encode(&mut reply_buf) {
                    if let Some(l) = log.as_mut() {
                        writeln!(l, "{t} firmware {}", hex(&reply_buf[..n]))?;
                    }
                    let _ = send(&mut wire, &reply_buf[..n]);
                }
            }
        }
        let t = now_ms();
        while t >= next_tick {
            machine.tick(next_tick);
            next_tick += 10;
        }
        if host_seen && t >= next_telemetry {
            next_telemetry = t + 50;
            let tel = machine.telemetry(machine.joints_deg(), [0; 3]);
            if let Some(n) = Reply::Telemetry(tel).encode(&mut reply_buf) {
                let _ = send(&mut wire, &reply_buf[..n]);
            }
        }
    }
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}
