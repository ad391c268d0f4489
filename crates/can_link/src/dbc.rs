//! DBC signals (parsed with the `can-dbc` crate) to and from frame bytes:
//! Intel (little-endian) and Motorola (big-endian, the DBC's "sawtooth" bit
//! numbering) layouts, signed or unsigned, physical = raw * factor + offset.

use can_dbc::{ByteOrder, Dbc, MessageId, ValueType};

/// One signal, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalRef {
    /// `MESSAGE.SIGNAL`.
    pub name: String,
    /// The message's CAN id.
    pub id: u32,
    /// 29-bit id.
    pub extended: bool,
    /// The message's length, bytes.
    pub len: usize,
    start: u64,
    size: u64,
    big_endian: bool,
    signed: bool,
    factor: f64,
    offset: f64,
    /// The signal's unit in the DBC.
    pub unit: String,
}

/// Parse a DBC file's text.
pub fn parse(text: &str) -> Result<Dbc, String> {
    Dbc::try_from(text).map_err(|e| format!("DBC: {e:?}").chars().take(300).collect())
}

/// Find `MESSAGE.SIGNAL`.
pub fn find(dbc: &Dbc, spec: &str) -> Result<SignalRef, String> {
    let (m, s) = spec
        .split_once('.')
        .ok_or_else(|| format!("signal {spec:?}: MESSAGE.SIGNAL"))?;
    let msg = dbc
        .messages()
        .iter()
        .find(|x| x.name() == m)
        .ok_or_else(|| format!("signal {spec:?}: no message {m:?} in the DBC"))?;
    let sig = msg
        .signals()
        .iter()
        .find(|x| x.name() == s)
        .ok_or_else(|| format!("signal {spec:?}: message {m} has no signal {s:?}"))?;
    let (id, extended) = match *msg.id() {
        MessageId::Standard(i) => (u32::from(i), false),
        MessageId::Extended(i) => (i, true),
    };
    if sig.size == 0 || sig.size > 64 {
        return Err(format!("signal {spec:?}: {} bits", sig.size));
    }
    Ok(SignalRef {
        name: spec.into(),
        id,
        extended,
        len: (*msg.size() as usize).min(8),
        start: sig.start_bit,
        size: sig.size,
        big_endian: *sig.byte_order() == ByteOrder::BigEndian,
        signed: *sig.value_type() == ValueType::Signed,
        factor: sig.factor,
        offset: sig.offset,
        unit: sig.unit().clone(),
    })
}

impl SignalRef {
    /// The bit positions (byte * 8 + bit, bit 0 the LSB of a byte), most significant first.
    fn bits(&self) -> Vec<u64> {
        let mut v = Vec::with_capacity(self.size as usize);
        if self.big_endian {
            let mut pos = self.start;
            for _ in 0..self.size {
                v.push(pos);
                pos = if pos.is_multiple_of(8) {
                    pos + 15
                } else {
                    pos - 1
                };
            }
        } else {
            for k in (0..self.size).rev() {
                v.push(self.start + k);
            }
        }
        v
    }

    /// The physical value in `data`, if the frame is long enough.
    pub fn decode(&self, data: &[u8]) -> Option<f64> {
        let mut raw: u64 = 0;
        for p in self.bits() {
            let byte = *data.get((p / 8) as usize)?;
            raw = raw << 1 | u64::from(byte >> (p % 8) & 1);
        }
        // Two's complement of `size` bits, sign-extended by shifting the
        // sign bit to the top and back (no overflow at 63 or 64 bits).
        let v = if self.signed {
            let up = 64 - self.size as u32;
            ((raw << up) as i64 >> up) as f64
        } else {
            raw as f64
        };
        Some(v * self.factor + self.offset)
    }

    /// Write the physical `value` (rounded, clamped to the signal's range) into `data`.
    pub fn encode(&self, value: f64, data: &mut [u8]) {
        let raw = if self.factor != 0.0 && value.is_finite() {
            ((value - self.offset) / self.factor).round()
        } else {
            0.0
        };
        let (lo, hi) = if self.signed {
            (
                -(2f64.powi(self.size as i32 - 1)),
                2f64.powi(self.size as i32 - 1) - 1.0,
            )
        } else {
            (0.0, 2f64.powi(self.size as i32) - 1.0)
        };
        let raw = raw.clamp(lo, hi) as i64 as u64;
        let bits = self.bits();
        for (k, p) in bits.iter().enumerate() {
            let bit = raw >> (self.size as usize - 1 - k) & 1;
            if let Some(b) = data.get_mut((p / 8) as usize) {
                *b = (*b & !(1 << (p % 8))) | ((bit as u8) << (p % 8));
            }
        }
    }

    /// Metres per physical unit: from the DBC's unit (`mm`, `cm`, `m`).
    pub fn metres(&self) -> f64 {
        match self.unit.trim() {
            "mm" => 0.001,
            "cm" => 0.01,
            _ => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DBC: &str = r#"VERSION ""

NS_ :

BS_:

BU_: Rover

BO_ 273 MOTION: 8 Rover
 SG_ linear : 7|16@0- (0.001,0) [-32.768|32.767] "m/s" Rover
 SG_ angular : 23|16@0- (0.001,0) [-32.768|32.767] "rad/s" Rover

BO_ 1696 RANGES_A: 8 Rover
 SG_ r0 : 0|16@1+ (1,0) [0|65535] "mm" Rover
 SG_ r1 : 16|16@1+ (1,0) [0|65535] "mm" Rover
 SG_ tiny : 36|3@1- (1,0) [-4|3] "" Rover

BO_ 1697 WIDE: 8 Rover
 SG_ w63 : 0|63@1- (1,0) [0|0] "" Rover
 SG_ w64 : 0|64@1- (1,0) [0|0] "" Rover
"#;

    #[test]
    fn signed_signals_of_63_and_64_bits_sign_extend_without_overflow() {
        // Found by the dbc fuzz target: a 63-bit signed signal overflowed
        // the subtraction that sign-extended it.
        let d = parse(DBC).unwrap();
        let (w63, w64) = (find(&d, "WIDE.w63").unwrap(), find(&d, "WIDE.w64").unwrap());
        assert_eq!(w63.decode(&[0xFF; 8]), Some(-1.0));
        assert_eq!(w64.decode(&[0xFF; 8]), Some(-1.0));
        let mut top = [0u8; 8];
        top[7] = 0x40; // bit 62: the 63-bit signal's sign bit alone
        assert_eq!(w63.decode(&top), Some(-(2f64.powi(62))));
        assert_eq!(w64.decode(&top), Some(2f64.powi(62)));
    }

    #[test]
    fn motorola_signals_match_the_agilex_vector() {
        let d = parse(DBC).unwrap();
        let (lin, ang) = (
            find(&d, "MOTION.linear").unwrap(),
            find(&d, "MOTION.angular").unwrap(),
        );
        let mut data = [0u8; 8];
        lin.encode(0.5, &mut data);
        ang.encode(-0.3, &mut data);
        // docs/protocols.md: 0.5 m/s, -0.3 rad/s = 01 F4 FE D4 00 00 00 00.
        assert_eq!(data, [0x01, 0xF4, 0xFE, 0xD4, 0, 0, 0, 0]);
        assert!((lin.decode(&data).unwrap() - 0.5).abs() < 1e-9);
        assert!((ang.decode(&data).unwrap() + 0.3).abs() < 1e-9);
    }

    #[test]
    fn intel_signals_round_trip_and_clamp() {
        let d = parse(DBC).unwrap();
        let (r0, r1, tiny) = (
            find(&d, "RANGES_A.r0").unwrap(),
            find(&d, "RANGES_A.r1").unwrap(),
            find(&d, "RANGES_A.tiny").unwrap(),
        );
        let mut data = [0u8; 8];
        r0.encode(1500.0, &mut data);
        r1.encode(70000.0, &mut data);
        tiny.encode(-3.0, &mut data);
        assert_eq!(&data[..4], &[0xDC, 0x05, 0xFF, 0xFF]);
        assert_eq!(r0.decode(&data), Some(1500.0));
        assert_eq!(tiny.decode(&data), Some(-3.0));
        assert_eq!(r0.metres(), 0.001);
        assert_eq!((r0.id, r0.len), (0x6A0, 8));
        assert_eq!(r0.decode(&[1]), None, "a short frame");
    }

    #[test]
    fn unknown_names_say_what_is_missing() {
        let d = parse(DBC).unwrap();
        assert!(find(&d, "NOPE.x").unwrap_err().contains("no message"));
        assert!(find(&d, "MOTION.x").unwrap_err().contains("no signal"));
        assert!(find(&d, "MOTION").unwrap_err().contains("MESSAGE.SIGNAL"));
        assert!(parse("not a dbc").is_err());
    }
}
