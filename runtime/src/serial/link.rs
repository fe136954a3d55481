//! Frames over a byte stream: write a payload as a frame, read payloads as they complete, and
//! [`Link`]: a port with its reader and the host's sequence numbers.

use armc_fw_core::frame::{self, Receiver, MAX_FRAME};
use armc_fw_core::protocol::Command;
use serialport::SerialPort;
use std::io::{self, Read, Write};

/// Writes one payload as a frame. No flush: on a terminal that is `tcdrain`, which waits for
/// the far end to read — and two ends draining at each other wait forever. The bytes are in the
/// kernel's buffer once written.
pub fn send(port: &mut dyn Write, payload: &[u8]) -> io::Result<()> {
    let mut wire = [0u8; MAX_FRAME];
    let n = frame::encode(payload, &mut wire).map_err(|e| io::Error::other(format!("{e:?}")))?;
    port.write_all(&wire[..n])
}

/// Reads what has arrived (up to a timeout set on the port) and returns the complete payloads.
pub struct FrameReader {
    rx: Receiver,
    buf: [u8; 512],
}

impl Default for FrameReader {
    fn default() -> Self {
        FrameReader { rx: Receiver::default(), buf: [0; 512] }
    }
}

impl FrameReader {
    /// Frames dropped as corrupted so far.
    pub fn dropped(&self) -> u32 {
        self.rx.dropped
    }

    /// Reads once; `Ok(payloads)` (possibly none on a timeout), or the port's error.
    pub fn poll(&mut self, port: &mut dyn Read) -> io::Result<Vec<Vec<u8>>> {
        let n = match port.read(&mut self.buf) {
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::TimedOut || e.kind() == io::ErrorKind::WouldBlock => 0,
            Err(e) => return Err(e),
        };
        let mut out = Vec::new();
        let mut payload = [0u8; MAX_FRAME];
        for i in 0..n {
            if let Some(len) = self.rx.push(self.buf[i], &mut payload) {
                out.push(payload[..len].to_vec());
            }
        }
        Ok(out)
    }
}

/// The host's end of the link: the port, its frame reader, and the next sequence number.
pub struct Link<'p> {
    /// The port's name, for messages.
    pub path: &'p str,
    port: &'p mut dyn SerialPort,
    reader: FrameReader,
    seq: u8,
}

impl<'p> Link<'p> {
    pub fn new(path: &'p str, port: &'p mut dyn SerialPort) -> Link<'p> {
        Link { path, port, reader: FrameReader::default(), seq: 0 }
    }

    /// Sends a command with the next sequence number, and returns that number.
    pub fn send(&mut self, cmd: &Command) -> Result<u8, String> {
        let seq = self.seq;
        self.seq = self.seq.wrapping_add(1);
        let mut buf = [0u8; MAX_FRAME];
        let n = cmd.encode(seq, &mut buf).ok_or_else(|| format!("a command too long for a frame: {cmd:?}"))?;
        send(self.port, &buf[..n]).map_err(|e| format!("cannot write to {}: {e}", self.path))?;
        Ok(seq)
    }

    /// Sends the same command again with the same sequence number (a repeated Hello).
    pub fn resend(&mut self, seq: u8, cmd: &Command) -> Result<(), String> {
        let mut buf = [0u8; MAX_FRAME];
        let n = cmd.encode(seq, &mut buf).ok_or_else(|| format!("a command too long for a frame: {cmd:?}"))?;
        send(self.port, &buf[..n]).map_err(|e| format!("cannot write to {}: {e}", self.path))
    }

    /// The payloads that have arrived (waiting up to the port's timeout), or the port's error.
    pub fn poll(&mut self) -> Result<Vec<Vec<u8>>, String> {
        self.reader.poll(self.port).map_err(|e| format!("{}: {e}", self.path))
    }

    /// Frames dropped as corrupted so far.
    pub fn dropped(&self) -> u32 {
        self.reader.dropped()
    }

    /// Holds DTR and RTS released: boards like the ESP32 reset when they toggle (a
    /// pseudo-terminal has no such lines, so errors are ignored).
    pub fn release_control_lines(&mut self) {
        let _ = self.port.write_data_terminal_ready(false);
        let _ = self.port.write_request_to_send(false);
    }
}
