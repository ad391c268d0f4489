//! Structured values taken from the front of fuzz input; past its end, zeros.

/// The input left.
pub struct Bytes<'a>(pub &'a [u8]);

impl<'a> Bytes<'a> {
    /// Nothing left.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// One byte.
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }

    /// Up to `n` bytes.
    pub fn take(&mut self, n: usize) -> &'a [u8] {
        let (a, b) = self.0.split_at(n.min(self.0.len()));
        self.0 = b;
        a
    }

    /// A little-endian u16.
    pub fn u16(&mut self) -> u16 {
        u16::from(self.u8()) | u16::from(self.u8()) << 8
    }

    /// A little-endian i32.
    pub fn i32(&mut self) -> i32 {
        let mut b = [0u8; 4];
        b.iter_mut().for_each(|x| *x = self.u8());
        i32::from_le_bytes(b)
    }

    /// An f64: any bit pattern (NaN and infinities too) when the selector
    /// byte says so, else a small value that parsers and models accept.
    pub fn f64(&mut self) -> f64 {
        let sel = self.u8();
        if sel < 32 {
            let mut b = [0u8; 8];
            b.iter_mut().for_each(|x| *x = self.u8());
            f64::from_le_bytes(b)
        } else {
            f64::from(self.u16()) / 64.0 - 512.0 * f64::from(sel & 1)
        }
    }

    /// A chunk: a length byte, then that many bytes.
    pub fn chunk(&mut self) -> &'a [u8] {
        let n = self.u8() as usize;
        self.take(n)
    }

    /// Everything left.
    pub fn rest(&mut self) -> &'a [u8] {
        self.take(usize::MAX)
    }
}
