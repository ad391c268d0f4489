//! Splitting a byte stream into lines, tolerant of what serial lines do:
//! CR, LF or CRLF terminators, partial lines across reads, noise bytes and
//! lines that never end (dropped past a length limit, then resynchronised
//! at the next terminator).

/// The longest line kept; longer ones are noise (a full `n` reply is 43 bytes).
pub const MAX_LINE: usize = 96;

/// A line splitter.
#[derive(Debug, Clone, Default)]
pub struct Lines {
    buf: Vec<u8>,
    overlong: bool,
    /// Lines dropped as noise (non-printable bytes, too long).
    pub garbage: u64,
}

impl Lines {
    /// Feed bytes; complete, non-empty, printable lines (terminator stripped) go to `out`.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<String>) {
        for &b in bytes {
            if b == b'\n' || b == b'\r' {
                if self.overlong {
                    self.garbage += 1;
                } else if !self.buf.is_empty() {
                    if self.buf.iter().all(|c| (0x20..0x7f).contains(c)) {
                        out.push(String::from_utf8_lossy(&self.buf).into_owned());
                    } else {
                        self.garbage += 1;
                    }
                }
                self.buf.clear();
                self.overlong = false;
            } else if self.buf.len() >= MAX_LINE {
                self.overlong = true;
                self.buf.clear();
            } else if !self.overlong {
                self.buf.push(b);
            }
        }
    }

    /// Bytes of an unfinished line held.
    pub fn partial(&self) -> usize {
        self.buf.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(chunks: &[&[u8]]) -> (Vec<String>, u64) {
        let mut l = Lines::default();
        let mut out = vec![];
        for c in chunks {
            l.push(c, &mut out);
        }
        (out, l.garbage)
    }

    #[test]
    fn cr_lf_and_crlf_all_end_a_line_and_partials_join() {
        let (v, g) = split(&[b"d\r\nh,12", b"50,-1250\r", b"\ne,1,2\nb\r"]);
        assert_eq!(v, ["d", "h,1250,-1250", "e,1,2", "b"]);
        assert_eq!(g, 0);
    }

    #[test]
    fn noise_is_dropped_and_counted_and_the_next_line_is_clean() {
        let (v, g) = split(&[b"\x00\xff\x13n,1\r\nd\r\n"]);
        assert_eq!(v, ["d"]);
        assert_eq!(g, 1);
    }

    #[test]
    fn an_endless_line_is_dropped_then_resynchronised() {
        let long = vec![b'x'; 1000];
        let (v, g) = split(&[&long, b"\r\nd\r\n"]);
        assert_eq!(v, ["d"]);
        assert_eq!(g, 1);
    }
}
