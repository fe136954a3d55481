//! The host link on UART0: whole frames out with a bounded wait, bytes in through a ring that
//! keeps filling while a write waits (the UART's own receive FIFO holds only 128 bytes).

use esp_hal::time::{Duration, Instant};
use esp_hal::uart::Uart;
use esp_hal::Blocking;

/// The link's speed (8N1), the same as the host's default (`armc run --baud`).
pub const BAUD: u32 = 115_200;

/// Bytes received but not yet read by the firmware's loop.
const RING: usize = 1024;

pub struct Link<'d> {
    uart: Uart<'d, Blocking>,
    ring: [u8; RING],
    head: usize,
    len: usize,
    /// Received bytes lost because the ring was full or the UART reported an error.
    pub rx_lost: u32,
    /// Bytes not sent because a write ran out of time.
    pub tx_dropped: u32,
}

impl<'d> Link<'d> {
    pub fn new(uart: Uart<'d, Blocking>) -> Self {
        Link { uart, ring: [0; RING], head: 0, len: 0, rx_lost: 0, tx_dropped: 0 }
    }

    /// The next received byte, if one is waiting.
    pub fn read_byte(&mut self) -> Option<u8> {
        self.receive();
        (self.len > 0).then(|| {
            let b = self.ring[self.head];
            self.head = (self.head + 1) % RING;
            self.len -= 1;
            b
        })
    }

    /// Sends all of `bytes`, writing again after each partial write. Gives up on what is left
    /// after twice the bytes' time on the wire plus 5 ms, or on a UART error, and counts it in
    /// `tx_dropped`: the host sees a frame cut short (its CRC fails) and the loop goes on.
    pub fn write(&mut self, bytes: &[u8]) {
        let wire_us = bytes.len() as u64 * 10 * 1_000_000 / BAUD as u64;
        let deadline = Instant::now() + Duration::from_micros(2 * wire_us + 5_000);
        let mut rest = bytes;
        while !rest.is_empty() {
            if Instant::now() > deadline {
                break;
            }
            self.receive();
            if !self.uart.write_ready() {
                continue;
            }
            match self.uart.write(rest) {
                Ok(n) => rest = &rest[n.min(rest.len())..],
                Err(_) => break,
            }
        }
        self.tx_dropped = self.tx_dropped.saturating_add(rest.len() as u32);
    }

    /// Moves what the UART holds into the ring.
    fn receive(&mut self) {
        let mut buf = [0u8; 64];
        while self.uart.read_ready() {
            let n = match self.uart.read(&mut buf) {
                Ok(n) => n,
                Err(_) => {
                    self.rx_lost = self.rx_lost.saturating_add(1);
                    return;
                }
            };
            for &b in &buf[..n] {
                if self.len == RING {
                    self.rx_lost = self.rx_lost.saturating_add(1);
                } else {
                    self.ring[(self.head + self.len) % RING] = b;
                    self.len += 1;
                }
            }
        }
    }
}
