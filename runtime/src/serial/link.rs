//! Frames over a byte stream: write a payload as a frame, read payloads as they complete.

use armc_fw_core::frame::{self, Receiver, MAX_FRAME};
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
