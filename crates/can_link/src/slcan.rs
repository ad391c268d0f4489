//! SLCAN (Lawicel ASCII), sans-IO: `S0`..`S8` bit rates, `O` open, `C`
//! close, frames `tIIILDD..`, `TIIIIIIIILDD..`, remote `rIIIL`/`RIIIIIIIIL`,
//! each ended by CR; the adapter answers CR (OK) or BEL (error). The decoder
//! takes what real adapters and python-can send: repeated opens, empty
//! lines, LF as well as CR, lowercase hex, transmit acknowledgements (`z`,
//! `Z`), no acknowledgements at all.

use crate::frame::CanFrame;
use std::fmt::Write as _;

/// `S0`..`S8` for a bit rate in kbit/s.
pub fn bitrate_command(kbit: u32) -> Option<&'static str> {
    Some(match kbit {
        10 => "S0",
        20 => "S1",
        50 => "S2",
        100 => "S3",
        125 => "S4",
        250 => "S5",
        500 => "S6",
        800 => "S7",
        1000 => "S8",
        _ => return None,
    })
}

/// Append a frame's SLCAN line, CR-terminated.
pub fn encode(f: &CanFrame, out: &mut Vec<u8>) {
    let mut s = String::with_capacity(32);
    let len = if f.rtr {
        f.rtr_len.min(8)
    } else {
        f.data.len().min(8) as u8
    };
    match (f.extended, f.rtr) {
        (false, false) => write!(s, "t{:03X}{len}", f.id & 0x7FF),
        (false, true) => write!(s, "r{:03X}{len}", f.id & 0x7FF),
        (true, false) => write!(s, "T{:08X}{len}", f.id & 0x1FFF_FFFF),
        (true, true) => write!(s, "R{:08X}{len}", f.id & 0x1FFF_FFFF),
    }
    .expect("writing to a String");
    if !f.rtr {
        for b in f.data.iter().take(8) {
            write!(s, "{b:02X}").expect("writing to a String");
        }
    }
    s.push('\r');
    out.extend_from_slice(s.as_bytes());
}

/// Parse a frame line (terminator stripped).
pub fn parse_frame(line: &str) -> Result<CanFrame, String> {
    // Frames are ASCII; anything else (line noise decoded lossily) would
    // also make the byte offsets below fall inside a character.
    if !line.is_ascii() {
        return Err(format!("{line:?}: not ASCII, not a frame"));
    }
    let b = line.as_bytes();
    let (extended, rtr, idlen) = match b.first() {
        Some(b't') => (false, false, 3),
        Some(b'r') => (false, true, 3),
        Some(b'T') => (true, false, 8),
        Some(b'R') => (true, true, 8),
        _ => return Err(format!("{line:?}: not a frame")),
    };
    let hex =
        |s: &str| u32::from_str_radix(s, 16).map_err(|_| format!("{line:?}: {s:?} is not hex"));
    let id_s = line
        .get(1..1 + idlen)
        .ok_or_else(|| format!("{line:?}: short identifier"))?;
    let id = hex(id_s)?;
    if (!extended && id > 0x7FF) || id > 0x1FFF_FFFF {
        return Err(format!("{line:?}: identifier out of range"));
    }
    let len_s = line
        .get(1 + idlen..2 + idlen)
        .ok_or_else(|| format!("{line:?}: no length"))?;
    let len = hex(len_s)? as usize;
    if len > 8 {
        return Err(format!("{line:?}: length {len} (at most 8)"));
    }
    let body = &line[2 + idlen..];
    let mut data = Vec::with_capacity(len);
    if !rtr {
        if body.len() < 2 * len {
            return Err(format!(
                "{line:?}: {len} data bytes announced, {} present",
                body.len() / 2
            ));
        }
        for k in 0..len {
            let byte = body
                .get(2 * k..2 * k + 2)
                .ok_or_else(|| format!("{line:?}: short data"))?;
            data.push(hex(byte)? as u8);
        }
    }
    // A trailing 4-digit timestamp (adapters with Z1) is allowed and ignored.
    Ok(CanFrame {
        id,
        extended,
        rtr,
        data,
        rtr_len: if rtr { len as u8 } else { 0 },
    })
}

/// What came from the adapter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// A received frame.
    Frame(CanFrame),
    /// CR alone: a command was accepted.
    Ok,
    /// BEL: a command was refused.
    Error,
    /// Any other line (a command echoed by a peer, a version, a transmit ack).
    Other(String),
}

/// The line decoder.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    buf: Vec<u8>,
    /// Lines that looked like frames but were not.
    pub bad: u64,
}

/// Longest line kept (an extended frame with 8 bytes and a timestamp is 31).
const MAX_LINE: usize = 64;

impl Decoder {
    /// Feed bytes.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<Event>) {
        for &b in bytes {
            match b {
                0x07 => {
                    self.buf.clear();
                    out.push(Event::Error);
                }
                b'\r' | b'\n' => {
                    if self.buf.is_empty() {
                        if b == b'\r' {
                            out.push(Event::Ok);
                        }
                        continue;
                    }
                    let line = String::from_utf8_lossy(&self.buf).into_owned();
                    self.buf.clear();
                    if matches!(line.as_bytes()[0], b't' | b'T' | b'r' | b'R') {
                        match parse_frame(&line) {
                            Ok(f) => out.push(Event::Frame(f)),
                            Err(_) => self.bad += 1,
                        }
                    } else {
                        out.push(Event::Other(line));
                    }
                }
                _ if self.buf.len() >= MAX_LINE => {
                    self.bad += 1;
                    self.buf.clear();
                }
                _ => self.buf.push(b),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_noise_that_is_not_ascii_is_an_error_not_a_panic() {
        // Found by the slcan fuzz target: a byte 0xFA in the data field,
        // decoded lossily to U+FFFD, put a slice inside a character.
        let noise: &[u8] = &[
            116, 54, 49, 49, 51, 49, 49, 50, 49, 250, 49, 0, 0, 0, 24, 51, 52, 50, 50, 51, 51, 0,
            0, 52, 13,
        ];
        let line = String::from_utf8_lossy(&noise[..noise.len() - 1]);
        assert!(parse_frame(&line).unwrap_err().contains("not ASCII"));
        let mut d = Decoder::default();
        let mut ev = vec![];
        d.push(noise, &mut ev);
        assert!(!ev.iter().any(|e| matches!(e, Event::Frame(_))), "{ev:?}");
        assert_eq!(
            parse_frame("t1232").unwrap_err(),
            "\"t1232\": 2 data bytes announced, 0 present"
        );
    }

    fn line(f: &CanFrame) -> String {
        let mut v = vec![];
        encode(f, &mut v);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn the_protocol_vectors_encode_byte_for_byte() {
        // docs/protocols.md section 4.
        assert_eq!(
            line(&CanFrame::new(0x111, &[0x01, 0xF4, 0xFE, 0xD4, 0, 0, 0, 0])),
            "t111801F4FED400000000\r"
        );
        assert_eq!(
            line(&CanFrame::new(0x067, &[8, 0, 0, 0])),
            "t067408000000\r"
        );
        assert_eq!(
            line(&CanFrame::new(0x06D, &[0, 0, 0, 0x40, 0, 0, 0, 0])),
            "t06D80000004000000000\r"
        );
        let ext = CanFrame {
            id: 0x18DAF110,
            extended: true,
            data: vec![0xAB],
            ..CanFrame::default()
        };
        assert_eq!(line(&ext), "T18DAF1101AB\r");
        let rtr = CanFrame {
            id: 0x7FF,
            rtr: true,
            rtr_len: 2,
            ..CanFrame::default()
        };
        assert_eq!(line(&rtr), "r7FF2\r");
        assert_eq!(bitrate_command(500), Some("S6"));
        assert_eq!(bitrate_command(250), Some("S5"));
        assert_eq!(bitrate_command(333), None);
    }

    #[test]
    fn what_python_can_and_adapters_send_is_taken_in_stride() {
        let mut d = Decoder::default();
        let mut ev = vec![];
        d.push(
            b"C\rS6\r\rO\rO\r\nt21180000000000000000\r\x07z\rt1a10\r",
            &mut ev,
        );
        assert_eq!(
            ev,
            vec![
                Event::Other("C".into()),
                Event::Other("S6".into()),
                Event::Ok,
                Event::Other("O".into()),
                Event::Other("O".into()),
                Event::Frame(CanFrame::new(0x211, &[0; 8])),
                Event::Error,
                Event::Other("z".into()),
                Event::Frame(CanFrame::new(0x1A1, &[])),
            ]
        );
    }

    #[test]
    fn bad_frames_are_counted_and_skipped() {
        let mut d = Decoder::default();
        let mut ev = vec![];
        d.push(b"t1119\rtXYZ0\rt11180102\rT2000000080\rt1110\r", &mut ev);
        assert_eq!(ev, vec![Event::Frame(CanFrame::new(0x111, &[]))]);
        assert_eq!(d.bad, 4);
    }
}
