//! Client commands (docs/protocols.md section 2): a command byte, then an
//! argument type byte and the argument: `0x3B` a non-negative int16
//! (little-endian), `0x1B` a negative one sent as its absolute value, `0x2B`
//! a string (length byte first). Encoders for the link, a parser for the
//! virtual robot.

use crate::packet;

/// Argument type: non-negative integer.
pub const ARG_INT: u8 = 0x3B;
/// Argument type: negative integer (absolute value sent).
pub const ARG_NINT: u8 = 0x1B;
/// Argument type: string.
pub const ARG_STR: u8 = 0x2B;

/// Command numbers.
#[allow(missing_docs)]
pub mod id {
    pub const PULSE: u8 = 0;
    pub const OPEN: u8 = 1;
    pub const CLOSE: u8 = 2;
    pub const ENABLE: u8 = 4;
    pub const SETA: u8 = 5;
    pub const SETV: u8 = 6;
    pub const SETO: u8 = 7;
    pub const MOVE: u8 = 8;
    pub const ROTATE: u8 = 9;
    pub const SETRV: u8 = 10;
    pub const VEL: u8 = 11;
    pub const HEAD: u8 = 12;
    pub const DHEAD: u8 = 13;
    pub const CONFIG: u8 = 18;
    pub const RVEL: u8 = 21;
    pub const SETRA: u8 = 23;
    pub const SONAR: u8 = 28;
    pub const STOP: u8 = 29;
    pub const VEL2: u8 = 32;
    pub const BUMP_STALL: u8 = 44;
    pub const ESTOP: u8 = 55;
}

/// An argument.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Arg {
    /// None.
    None,
    /// An int16.
    Int(i16),
    /// A string.
    Str(Vec<u8>),
}

/// A command: its number and argument.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Command {
    /// The command number (`id::*`; 0, 1, 2 are also SYNC0-2).
    pub id: u8,
    /// The argument.
    pub arg: Arg,
}

impl Command {
    /// A command with no argument (PULSE, OPEN, CLOSE, STOP, ESTOP, SYNCs).
    pub fn bare(id: u8) -> Self {
        Self { id, arg: Arg::None }
    }

    /// A command with an integer argument.
    pub fn int(id: u8, v: i16) -> Self {
        Self {
            id,
            arg: Arg::Int(v),
        }
    }

    /// VEL2: left and right wheel speeds in units of the robot's Vel2Divisor
    /// (mm/s divided by it), packed as `[right][left]` in one int16.
    pub fn vel2(left: i8, right: i8) -> Self {
        let v = (u16::from(left as u8) << 8 | u16::from(right as u8)) as i16;
        Self::int(id::VEL2, v)
    }

    /// The packet data.
    pub fn data(&self) -> Vec<u8> {
        let mut d = vec![self.id];
        match &self.arg {
            Arg::None => {}
            Arg::Int(v) => {
                d.push(if *v >= 0 { ARG_INT } else { ARG_NINT });
                d.extend_from_slice(&v.unsigned_abs().to_le_bytes());
            }
            Arg::Str(s) => {
                d.push(ARG_STR);
                let s = &s[..s.len().min(packet::MAX_DATA - 3)];
                d.push(s.len() as u8);
                d.extend_from_slice(s);
            }
        }
        d
    }

    /// Append the framed packet.
    pub fn encode(&self, out: &mut Vec<u8>) {
        packet::frame(&self.data(), out);
    }

    /// Parse packet data (the robot's side).
    pub fn parse(data: &[u8]) -> Result<Command, String> {
        let (&id, rest) = data.split_first().ok_or("empty packet")?;
        let arg = match rest {
            [] => Arg::None,
            [ARG_INT, lo, hi, ..] => {
                let v = u16::from_le_bytes([*lo, *hi]);
                Arg::Int(
                    i16::try_from(v).map_err(|_| format!("command {id}: +{v} is not an int16"))?,
                )
            }
            [ARG_NINT, lo, hi, ..] => {
                let v = u16::from_le_bytes([*lo, *hi]);
                Arg::Int(
                    (-i32::from(v))
                        .try_into()
                        .map_err(|_| format!("command {id}: -{v} is not an int16"))?,
                )
            }
            [ARG_STR, n, s @ ..] => {
                let n = usize::from(*n);
                if s.len() < n {
                    return Err(format!(
                        "command {id}: string of {n} bytes, {} present",
                        s.len()
                    ));
                }
                Arg::Str(s[..n].to_vec())
            }
            [t, ..] => {
                return Err(format!(
                    "command {id}: argument type 0x{t:02X} (0x3B, 0x1B or 0x2B) or too short"
                ));
            }
        };
        Ok(Command { id, arg })
    }

    /// The integer argument (0 if none).
    pub fn int_arg(&self) -> i16 {
        match self.arg {
            Arg::Int(v) => v,
            _ => 0,
        }
    }

    /// VEL2's (left, right) bytes.
    pub fn vel2_wheels(&self) -> (i8, i8) {
        let v = self.int_arg() as u16;
        ((v >> 8) as u8 as i8, v as u8 as i8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packet::hex;

    fn bytes(c: &Command) -> Vec<u8> {
        let mut v = vec![];
        c.encode(&mut v);
        v
    }

    #[test]
    fn every_vector_of_the_protocol_table_byte_for_byte() {
        for (c, want) in [
            (Command::bare(0), "FA FB 03 00 00 00"),
            (Command::bare(id::OPEN), "FA FB 03 01 00 01"),
            (Command::bare(id::CLOSE), "FA FB 03 02 00 02"),
            (Command::int(id::ENABLE, 1), "FA FB 06 04 3B 01 00 05 3B"),
            (Command::int(id::SONAR, 1), "FA FB 06 1C 3B 01 00 1D 3B"),
            (Command::int(id::VEL, 300), "FA FB 06 0B 3B 2C 01 37 3C"),
            (Command::int(id::VEL, -300), "FA FB 06 0B 1B 2C 01 37 1C"),
            (Command::int(id::RVEL, 20), "FA FB 06 15 3B 14 00 29 3B"),
            (Command::int(id::SETV, 500), "FA FB 06 06 3B F4 01 FA 3C"),
            // VEL2 L200 R100 with divisor 20: left 10, right 5.
            (Command::vel2(10, 5), "FA FB 06 20 3B 05 0A 25 45"),
        ] {
            assert_eq!(bytes(&c), hex(want), "{c:?}");
        }
    }

    #[test]
    fn commands_round_trip_through_the_parser() {
        for c in [
            Command::bare(id::PULSE),
            Command::int(id::VEL, i16::MIN),
            Command::int(id::VEL, i16::MAX),
            Command::int(id::RVEL, -45),
            Command::vel2(-10, 5),
            Command::vel2(-128, 127),
            Command {
                id: id::CONFIG,
                arg: Arg::Str(b"abc".to_vec()),
            },
        ] {
            let d = c.data();
            assert_eq!(Command::parse(&d), Ok(c));
        }
        assert_eq!(Command::vel2(-10, 5).vel2_wheels(), (-10, 5));
    }

    #[test]
    fn bad_arguments_say_what_is_wrong() {
        assert!(Command::parse(&[]).unwrap_err().contains("empty"));
        assert!(
            Command::parse(&[11, 0x4B, 1, 0])
                .unwrap_err()
                .contains("argument type 0x4B")
        );
        assert!(
            Command::parse(&[11, 0x3B, 0xFF, 0xFF])
                .unwrap_err()
                .contains("not an int16")
        );
        assert!(
            Command::parse(&[18, 0x2B, 5, b'a'])
                .unwrap_err()
                .contains("string of 5")
        );
    }
}
