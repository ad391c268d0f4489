//! Pioneer packet framing (docs/protocols.md section 2), sans-IO: `FA FB N
//! data... CK_hi CK_lo`, N = len(data) + 2; the checksum sums the data's
//! big-endian 16-bit words modulo 2^16, XORs in an odd last byte, and is
//! sent high byte first. The decoder finds packets in any byte stream,
//! dropping garbage and bad checksums (counted) and resynchronising on the
//! next header.

/// The two header bytes.
pub const HEADER: [u8; 2] = [0xFA, 0xFB];
/// The largest data length the decoder accepts (N is one byte: 253 - 2).
pub const MAX_DATA: usize = 251;

/// The checksum of `data`.
pub fn checksum(data: &[u8]) -> u16 {
    let mut sum: u16 = 0;
    let mut it = data.chunks_exact(2);
    for w in &mut it {
        sum = sum.wrapping_add(u16::from(w[0]) << 8 | u16::from(w[1]));
    }
    if let [last] = it.remainder() {
        sum ^= u16::from(*last);
    }
    sum
}

/// Append the framed packet for `data` to `out`.
pub fn frame(data: &[u8], out: &mut Vec<u8>) {
    debug_assert!(data.len() <= MAX_DATA);
    out.extend_from_slice(&HEADER);
    out.push((data.len() + 2) as u8);
    out.extend_from_slice(data);
    out.extend_from_slice(&checksum(data).to_be_bytes());
}

/// Counters of what the decoder dropped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Bytes skipped looking for a header.
    pub garbage_bytes: u64,
    /// Packets whose checksum did not match.
    pub bad_checksums: u64,
    /// Headers with an impossible length byte.
    pub bad_lengths: u64,
}

/// A streaming packet decoder.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    buf: Vec<u8>,
    /// What was dropped so far.
    pub dropped: Dropped,
}

impl Decoder {
    /// Feed bytes; each complete, valid packet's data goes to `out`.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<Vec<u8>>) {
        self.buf.extend_from_slice(bytes);
        let mut start = 0;
        loop {
            let b = &self.buf[start..];
            // Find a header.
            let Some(h) = b.windows(2).position(|w| w == HEADER) else {
                // Keep a trailing 0xFA: it may begin the next header.
                let keep = usize::from(b.last() == Some(&HEADER[0]));
                self.dropped.garbage_bytes += (b.len() - keep) as u64;
                start = self.buf.len() - keep;
                break;
            };
            self.dropped.garbage_bytes += h as u64;
            let b = &b[h..];
            if b.len() < 3 {
                start += h;
                break;
            }
            let n = usize::from(b[2]);
            if !(2..=MAX_DATA + 2).contains(&n) {
                self.dropped.bad_lengths += 1;
                start += h + 2;
                continue;
            }
            if b.len() < 3 + n {
                start += h;
                break;
            }
            let data = &b[3..3 + n - 2];
            let ck = u16::from_be_bytes([b[1 + n], b[2 + n]]);
            if checksum(data) == ck {
                out.push(data.to_vec());
                start += h + 3 + n;
            } else {
                // Resynchronise just past this header: the real packet may
                // start inside what we took for this one.
                self.dropped.bad_checksums += 1;
                start += h + 2;
            }
        }
        self.buf.drain(..start);
    }
}

/// Bytes from space-separated hex: the test vectors' form.
#[cfg(test)]
pub(crate) fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sync_packets_frame_as_the_simulator_checked() {
        for (data, bytes) in [
            ([0u8], "FA FB 03 00 00 00"),
            ([1], "FA FB 03 01 00 01"),
            ([2], "FA FB 03 02 00 02"),
        ] {
            let mut v = vec![];
            frame(&data, &mut v);
            assert_eq!(v, hex(bytes));
        }
    }

    #[test]
    fn packets_are_found_among_garbage_split_reads_and_bad_checksums() {
        let mut stream = hex("00 FA 13 FA FB 03 01 00 01");
        stream.extend(hex("FA FB 06 0B 3B 2C 01 37 3D")); // bad checksum
        stream.extend(hex("FA FB 06 0B 3B 2C 01 37 3C")); // VEL 300
        let mut d = Decoder::default();
        let mut out = vec![];
        for chunk in stream.chunks(4) {
            d.push(chunk, &mut out);
        }
        assert_eq!(out, vec![vec![1], hex("0B 3B 2C 01")]);
        assert_eq!(d.dropped.bad_checksums, 1);
        assert!(d.dropped.garbage_bytes >= 3);
    }

    #[test]
    fn an_impossible_length_is_skipped() {
        let mut d = Decoder::default();
        let mut out = vec![];
        d.push(&hex("FA FB 01 FA FB 03 00 00 00"), &mut out);
        assert_eq!(out, vec![vec![0]]);
        assert_eq!(d.dropped.bad_lengths, 1);
    }
}
