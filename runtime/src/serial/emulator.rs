//! `armc emulate`: the firmware's own state machine on this computer, behind a pseudo-terminal
//! that opens like the robot's serial port. Ideal servos: the arm is where it is commanded.
//! The frame log goes to a writer the caller opened: the emulator writes no file of its own.

use crate::twin::rig::{motor_control, TwinMotors};
use armc_fw_core::app::{App, Board};
use armc_robot::{Joints, Robot};
use serialport::{SerialPort, TTYPort};
use std::io::{self, Read, Write};
use std::time::{Duration, Instant};

#[derive(Default)]
pub struct Options {
    /// Where the arm stands at start (j1, j2, j3 in degrees); HOME by default.
    pub start_deg: Option<[f64; 3]>,
    /// Record every frame, both ways, to this writer: a line per frame, the milliseconds since
    /// the start, who sent it and its payload in hex (buffered, flushed after every loop).
    pub log: Option<Box<dyn Write + Send>>,
    /// Probability that a byte on the link (either way) is flipped, and that one is dropped:
    /// a noisy cable, to test that corrupted frames are never executed.
    pub flip: f64,
    pub drop: f64,
    pub seed: u64,
    /// Close the loop through the digital twin instead of ideal servos: the servo commands
    /// drive the twin's controllers and motors, and telemetry reports the twin's joints.
    pub twin: bool,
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
    /// Applies the noise to `bytes` in place; returns how many are left after drops.
    fn mangle(&mut self, bytes: &mut [u8]) -> usize {
        if self.flip == 0.0 && self.drop == 0.0 {
            return bytes.len();
        }
        let mut kept = 0;
        for i in 0..bytes.len() {
            if self.drop > 0.0 && self.noise.next() < self.drop {
                continue;
            }
            let mut b = bytes[i];
            if self.flip > 0.0 && self.noise.next() < self.flip {
                b ^= 1 << (self.noise.next() * 8.0) as u8;
            }
            bytes[kept] = b;
            kept += 1;
        }
        kept
    }
}

impl Read for Wire {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.port.read(buf)?;
        Ok(self.mangle(&mut buf[..n]))
    }
}

impl Write for Wire {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut copy = buf.to_vec();
        let n = self.mangle(&mut copy);
        self.port.write_all(&copy[..n])?;
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(()) // see `link::send`: never tcdrain a pseudo-terminal
    }
}

/// The pseudo-terminal as the firmware's board: ideal servos (the arm is where it is told).
struct PtyBoard {
    wire: Wire,
    t0: Instant,
    inbox: Vec<u8>,
    pos: usize,
    log: Option<io::BufWriter<Box<dyn Write + Send>>>,
    log_rx: armc_fw_core::frame::Receiver,
    error: Option<io::Error>,
    twin: Option<TwinMotors>,
}

impl PtyBoard {
    fn log_line(&mut self, who: &str, bytes: &[u8]) {
        let t = self.t0.elapsed().as_millis();
        if let Some(l) = self.log.as_mut() {
            let _ = writeln!(l, "{t} {who} {}", hex(bytes));
        }
    }
}

impl Board for PtyBoard {
    fn now_ms(&mut self) -> u32 {
        let t = self.t0.elapsed();
        if let Some(twin) = self.twin.as_mut() {
            twin.advance(t.as_secs_f64());
        }
        t.as_millis() as u32
    }
    fn read_byte(&mut self) -> Option<u8> {
        if self.pos >= self.inbox.len() {
            let mut buf = [0u8; 512];
            let n = match self.wire.read(&mut buf) {
                Ok(n) => n,
                Err(e) if matches!(e.kind(), io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock) => 0,
                // No host has the port open: wait for one.
                Err(e) if e.raw_os_error() == Some(5) => {
                    std::thread::sleep(Duration::from_millis(5));
                    0
                }
                Err(e) => {
                    self.error = Some(e);
                    0
                }
            };
            self.inbox.clear();
            self.inbox.extend_from_slice(&buf[..n]);
            self.pos = 0;
            if self.log.is_some() {
                let mut out = [0u8; armc_fw_core::frame::MAX_FRAME];
                for &b in &buf[..n] {
                    if let Some(len) = self.log_rx.push(b, &mut out) {
                        let frame = out[..len].to_vec();
                        self.log_line("host", &frame);
                    }
                }
            }
            if n == 0 {
                return None;
            }
        }
        self.pos += 1;
        Some(self.inbox[self.pos - 1])
    }
    fn write(&mut self, bytes: &[u8]) {
        if self.log.is_some() {
            let mut out = [0u8; armc_fw_core::frame::MAX_FRAME];
            let frame = bytes.strip_suffix(&[0]).unwrap_or(bytes);
            if let Ok(len) = armc_fw_core::frame::decode(frame, &mut out) {
                let payload = out[..len].to_vec();
                self.log_line("firmware", &payload);
            }
        }
        let _ = self.wire.write_all(bytes);
    }
    fn set_servo_pulse_us(&mut self, _k: usize, _us: f64) {}
    fn set_magnet(&mut self, _on: bool) {}
    fn encoders(&mut self) -> Option<([f64; 3], [f64; 3])> {
        self.twin.as_ref().map(TwinMotors::encoders)
    }
    fn set_motor_voltage(&mut self, k: usize, volts: f64) {
        if let Some(t) = self.twin.as_mut() {
            t.set_motor_voltage(k, volts);
        }
    }
    fn motor_currents(&mut self) -> Option<[f64; 3]> {
        self.twin.as_ref().map(TwinMotors::currents)
    }
}

/// [`serve`] on a thread of this process, for benchmarks: the pseudo-terminal's path once it is
/// ready (None if it could not start). It serves until the process ends.
pub fn serve_in_thread(robot: Robot, options: Options) -> Option<String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = serve(&robot, options, &mut |p| {
            let _ = tx.send(p.to_string());
        });
    });
    rx.recv().ok()
}

/// Serves until the process is killed (or the terminal or the log fails). `ready` receives the
/// path of the port to open, once it can be opened. The loop is the firmware's own
/// (`armc_fw_core::app`).
pub fn serve(robot: &Robot, options: Options, ready: &mut dyn FnMut(&str)) -> io::Result<()> {
    let (mut master, slave) = TTYPort::pair().map_err(io::Error::other)?;
    let path = slave.name().ok_or_else(|| io::Error::other("the pseudo-terminal has no name"))?;
    // Keep the far end open (never read it here), so the port survives a host that closes it.
    let _slave = slave;
    master.set_timeout(Duration::from_millis(1)).map_err(io::Error::other)?;
    let log = options.log.map(io::BufWriter::new);
    let start = options.start_deg.map(Joints::from).unwrap_or(robot.home.joints_deg);
    let wire = Wire { port: master, noise: Noise(options.seed | 1), flip: options.flip, drop: options.drop };
    // The twin's own clock starts with the board's: physics keeps pace with the wall clock.
    let twin = if options.twin { Some(TwinMotors::new(robot).map_err(io::Error::other)?) } else { None };
    if twin.is_some() && start != robot.home.joints_deg {
        return Err(io::Error::other("the twin starts at HOME: --twin cannot be combined with --start-joints"));
    }
    let mut board = PtyBoard {
        wire,
        t0: Instant::now(),
        inbox: Vec::new(),
        pos: 0,
        log,
        log_rx: Default::default(),
        error: None,
        twin,
    };
    let mut app = App::new(super::firmware_config(robot, start), 0);
    if options.twin {
        app = app.with_motor_control(motor_control(robot));
    }
    ready(&path);
    loop {
        app.poll(&mut board);
        if let Some(e) = board.error.take() {
            return Err(e);
        }
        if let Some(l) = board.log.as_mut() {
            l.flush()?;
        }
    }
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}
