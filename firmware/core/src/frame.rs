//! Framing: COBS-encoded payloads with a CRC-16, each frame ended by a zero byte.
//!
//! A frame on the wire is `COBS(payload ‖ crc16_le(payload)) ‖ 0x00`. COBS removes every zero
//! from the encoded bytes, so a zero always ends a frame and a receiver that lost bytes finds
//! the next frame at the next zero. The CRC (CRC-16/CCITT-FALSE) rejects corrupted frames.

/// CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection, no final xor.
pub fn crc16(data: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in data {
        crc ^= (b as u16) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 { (crc << 1) ^ 0x1021 } else { crc << 1 };
        }
    }
    crc
}

/// The longest payload a frame carries.
pub const MAX_PAYLOAD: usize = 256;
/// The longest frame on the wire: payload, CRC, COBS overhead and the delimiter.
pub const MAX_FRAME: usize = MAX_PAYLOAD + 2 + MAX_PAYLOAD.div_ceil(254) + 2;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    /// The payload is longer than [`MAX_PAYLOAD`].
    TooLong,
    /// The output buffer is too small.
    NoRoom,
    /// The COBS encoding is broken (a code points past the frame).
    BadEncoding,
    /// The CRC does not match: the frame was corrupted.
    BadCrc,
    /// Too short to hold a CRC.
    TooShort,
}

/// Encodes a payload into `out` as one frame (delimiter included); returns its length.
pub fn encode(payload: &[u8], out: &mut [u8]) -> Result<usize, FrameError> {
    if payload.len() > MAX_PAYLOAD {
        return Err(FrameError::TooLong);
    }
    let crc = crc16(payload).to_le_bytes();
    let mut o = 0usize;
    let mut code_at = 0usize;
    let mut code: u8 = 1;
    let put = |o: &mut usize, out: &mut [u8], b: u8| -> Result<(), FrameError> {
        *out.get_mut(*o).ok_or(FrameError::NoRoom)? = b;
        *o += 1;
        Ok(())
    };
    put(&mut o, out, 0)?; // placeholder for the first code
    for &b in payload.iter().chain(crc.iter()) {
        if b == 0 {
            out[code_at] = code;
            code_at = o;
            put(&mut o, out, 0)?;
            code = 1;
        } else {
            put(&mut o, out, b)?;
            code += 1;
            if code == 0xFF {
                out[code_at] = code;
                code_at = o;
                put(&mut o, out, 0)?;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    put(&mut o, out, 0)?;
    Ok(o)
}

/// Decodes one frame's bytes (without its delimiter) into `out`; returns the payload's length
/// after checking the CRC.
pub fn decode(frame: &[u8], out: &mut [u8]) -> Result<usize, FrameError> {
    let mut i = 0usize;
    let mut o = 0usize;
    while i < frame.len() {
        let code = frame[i] as usize;
        if code == 0 || i + code > frame.len() {
            return Err(FrameError::BadEncoding);
        }
        for &b in &frame[i + 1..i + code] {
            *out.get_mut(o).ok_or(FrameError::NoRoom)? = b;
            o += 1;
        }
        i += code;
        if code < 0xFF && i < frame.len() {
            *out.get_mut(o).ok_or(FrameError::NoRoom)? = 0;
            o += 1;
        }
    }
    if o < 2 {
        return Err(FrameError::TooShort);
    }
    let n = o - 2;
    let crc = u16::from_le_bytes([out[n], out[n + 1]]);
    if crc != crc16(&out[..n]) {
        return Err(FrameError::BadCrc);
    }
    Ok(n)
}

/// Collects bytes from the wire into frames: feed it every byte received; it yields a payload
/// whenever a zero ends a frame whose CRC checks. Broken frames are counted and dropped.
pub struct Receiver {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
    /// Frames dropped for a bad encoding, CRC or length.
    pub dropped: u32,
}

impl Default for Receiver {
    fn default() -> Self {
        Receiver { buf: [0; MAX_FRAME], len: 0, overflow: false, dropped: 0 }
    }
}

impl Receiver {
    /// Takes one byte; at the end of a good frame, writes its payload to `out` and returns its length.
    pub fn push(&mut self, byte: u8, out: &mut [u8]) -> Option<usize> {
        if byte != 0 {
            if self.len < self.buf.len() {
                self.buf[self.len] = byte;
                self.len += 1;
            } else {
                self.overflow = true;
            }
            return None;
        }
        let n = self.len;
        let overflow = self.overflow;
        self.len = 0;
        self.overflow = false;
        if n == 0 {
            return None; // an empty frame: a resynchronising zero
        }
        if overflow {
            self.dropped += 1;
            return None;
        }
        match decode(&self.buf[..n], out) {
            Ok(len) => Some(len),
            Err(_) => {
                self.dropped += 1;
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_matches_the_standard_check_value() {
        assert_eq!(crc16(b"123456789"), 0x29B1);
    }

    #[test]
    fn frames_round_trip_and_contain_no_zero_but_the_last() {
        let mut sparse = [0u8; MAX_PAYLOAD];
        for (i, b) in sparse.iter_mut().enumerate() {
            *b = (i * 7 % 5) as u8; // plenty of zeros
        }
        let dense = [0xABu8; MAX_PAYLOAD]; // no zeros: COBS's 254-byte blocks
        for (payload, len) in
            [0usize, 1, 2, 100, 252, 253, 254, 255, MAX_PAYLOAD].into_iter().flat_map(|l| [(&sparse, l), (&dense, l)])
        {
            let mut wire = [0u8; MAX_FRAME];
            let n = encode(&payload[..len], &mut wire).unwrap();
            assert_eq!(wire[n - 1], 0);
            assert!(wire[..n - 1].iter().all(|b| *b != 0));
            let mut out = [0u8; MAX_FRAME];
            let m = decode(&wire[..n - 1], &mut out).unwrap();
            assert_eq!(&out[..m], &payload[..len]);
        }
    }

    #[test]
    fn a_flipped_bit_is_caught() {
        let mut wire = [0u8; MAX_FRAME];
        let n = encode(b"move to 10 20 30", &mut wire).unwrap();
        for i in 0..n - 1 {
            for bit in 0..8 {
                let mut w = wire;
                w[i] ^= 1 << bit;
                let mut out = [0u8; MAX_FRAME];
                let mut rx = Receiver::default();
                for &b in &w[..n] {
                    if let Some(len) = rx.push(b, &mut out) {
                        // A corrupted frame is never delivered as a different payload.
                        assert_eq!(&out[..len], b"move to 10 20 30", "byte {i} bit {bit}");
                    }
                }
            }
        }
    }
}
