//! OMG CDR as ROS 2 puts it on the wire: little-endian, after the 4-byte
//! encapsulation header `00 01 00 00` (CDR_LE); every primitive is aligned
//! to its size counted from after the header; strings are a `u32` length
//! with the NUL, the bytes and the NUL; sequences a `u32` count and the
//! elements; fixed arrays the elements alone. Sans-IO and panic-free.

use thiserror::Error;

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why bytes are not a message.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CdrError {
    /// Fewer bytes than the message needs.
    #[error("truncated: {what} needs {need} bytes at offset {at}, {len} in all")]
    Truncated {
        /// The field being read.
        what: &'static str,
        /// Bytes it needs.
        need: usize,
        /// Where it starts (after the header).
        at: usize,
        /// Body length.
        len: usize,
    },
    /// Not `00 01 00 00` (big-endian and XCDR2 encapsulations are not spoken).
    #[error("encapsulation header {0:02x?}: only CDR_LE (00 01 00 00) is spoken")]
    Header(Vec<u8>),
    /// A string without its NUL, or not UTF-8.
    #[error("{0}: not a NUL-terminated UTF-8 string")]
    String(&'static str),
    /// A sequence longer than the bytes that are left.
    #[error("{what}: a sequence of {count} elements, only {left} bytes left")]
    Sequence {
        /// The field.
        what: &'static str,
        /// Its count.
        count: u32,
        /// Bytes left.
        left: usize,
    },
    /// A bool that is neither 0 nor 1.
    #[error("{0}: bool byte {1}, neither 0 nor 1")]
    Bool(&'static str, u8),
    /// Bytes after the message beyond the final alignment padding.
    #[error("{0} bytes after the message")]
    Trailing(usize),
    /// Well-formed CDR that says something impossible.
    #[error("{0}")]
    Inconsistent(String),
}

/// Writes one message.
#[derive(Debug, Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// A writer with the header written.
    pub fn new() -> Self {
        Self {
            buf: CDR_LE.to_vec(),
        }
    }

    fn align(&mut self, n: usize) {
        while !(self.buf.len() - 4).is_multiple_of(n) {
            self.buf.push(0);
        }
    }

    /// A `u8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A bool (one byte).
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    /// A `u32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// An `i32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A string: length with the NUL, bytes, NUL.
    pub fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// A `float32[]`: count, then the elements.
    pub fn f32_seq(&mut self, v: &[f32]) {
        self.u32(v.len() as u32);
        for &x in v {
            self.f32(x);
        }
    }

    /// The message's bytes, header first.
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads one message.
#[derive(Debug)]
pub struct Reader<'a> {
    body: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader after checking the header.
    pub fn new(bytes: &'a [u8]) -> Result<Self, CdrError> {
        match bytes.get(..4) {
            Some(h) if h == CDR_LE => Ok(Self {
                body: &bytes[4..],
                at: 0,
            }),
            Some(h) => Err(CdrError::Header(h.to_vec())),
            None => Err(CdrError::Truncated {
                what: "the encapsulation header",
                need: 4,
                at: 0,
                len: bytes.len(),
            }),
        }
    }

    fn take(&mut self, what: &'static str, n: usize, align: usize) -> Result<&'a [u8], CdrError> {
        let start = self.at.next_multiple_of(align);
        let end = start.checked_add(n).filter(|&e| e <= self.body.len());
        let Some(end) = end else {
            return Err(CdrError::Truncated {
                what,
                need: n,
                at: start,
                len: self.body.len(),
            });
        };
        self.at = end;
        Ok(&self.body[start..end])
    }

    fn array<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], CdrError> {
        let s = self.take(what, N, N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// A `u8`.
    pub fn u8(&mut self, what: &'static str) -> Result<u8, CdrError> {
        Ok(self.take(what, 1, 1)?[0])
    }

    /// A bool: 0 or 1, anything else refused.
    pub fn bool(&mut self, what: &'static str) -> Result<bool, CdrError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(CdrError::Bool(what, b)),
        }
    }

    /// A `u32`.
    pub fn u32(&mut self, what: &'static str) -> Result<u32, CdrError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    /// An `i32`.
    pub fn i32(&mut self, what: &'static str) -> Result<i32, CdrError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    /// A `float32`.
    pub fn f32(&mut self, what: &'static str) -> Result<f32, CdrError> {
        Ok(f32::from_le_bytes(self.array(what)?))
    }

    /// A `float64`.
    pub fn f64(&mut self, what: &'static str) -> Result<f64, CdrError> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    /// A string (its NUL checked and dropped).
    pub fn string(&mut self, what: &'static str) -> Result<String, CdrError> {
        let n = self.u32(what)? as usize;
        if n == 0 {
            // Some serialisers write an empty string as length 0.
            return Ok(String::new());
        }
        let s = self.take(what, n, 1)?;
        match s.split_last() {
            Some((0, text)) => std::str::from_utf8(text)
                .map(str::to_owned)
                .map_err(|_| CdrError::String(what)),
            _ => Err(CdrError::String(what)),
        }
    }

    /// A `float32[]`, its count checked against the bytes left before allocating.
    pub fn f32_seq(&mut self, what: &'static str) -> Result<Vec<f32>, CdrError> {
        let count = self.u32(what)?;
        let left = self.body.len() - self.at.min(self.body.len());
        if count as usize > left / 4 {
            return Err(CdrError::Sequence { what, count, left });
        }
        let b = self.take(what, 4 * count as usize, 4)?;
        Ok(b.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// The end: at most 3 bytes of padding may follow.
    pub fn finish(self) -> Result<(), CdrError> {
        match self.body.len() - self.at {
            0..=3 => Ok(()),
            n => Err(CdrError::Trailing(n)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_counts_from_after_the_header() {
        let mut w = Writer::new();
        w.u8(7);
        w.f64(1.0);
        w.string("ab");
        w.u32(5);
        let b = w.finish();
        // header, u8, 7 pad bytes, f64 at body offset 8, string at 16, u32 at 24.
        assert_eq!(b.len(), 4 + 1 + 7 + 8 + 4 + 3 + 1 + 4);
        assert_eq!(&b[12..20], &1.0f64.to_le_bytes());
        assert_eq!(&b[20..27], &[3, 0, 0, 0, b'a', b'b', 0]);
        let mut r = Reader::new(&b).unwrap();
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap(), 1.0);
        assert_eq!(r.string("c").unwrap(), "ab");
        assert_eq!(r.u32("d").unwrap(), 5);
        r.finish().unwrap();
    }

    #[test]
    fn bad_bytes_are_named_errors() {
        assert!(matches!(
            Reader::new(&[0, 0, 0, 0]),
            Err(CdrError::Header(_))
        ));
        assert!(matches!(
            Reader::new(&[0, 1]),
            Err(CdrError::Truncated { .. })
        ));
        let mut r = Reader::new(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff]).unwrap();
        let e = r.f32_seq("ranges").unwrap_err();
        assert!(e.to_string().contains("ranges"), "{e}");
        let mut r = Reader::new(&[0, 1, 0, 0, 2, 0, 0, 0, b'a', b'b']).unwrap();
        assert_eq!(r.string("frame_id"), Err(CdrError::String("frame_id")));
        let mut r = Reader::new(&[0, 1, 0, 0, 2]).unwrap();
        assert_eq!(r.bool("data"), Err(CdrError::Bool("data", 2)));
    }
}
