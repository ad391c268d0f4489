//! The K-Team Khepera ASCII protocol (docs/protocols.md section 1), sans-IO:
//! a command is an uppercase letter with optional `,<decimal>` arguments,
//! ended by LF; the reply is the lowercase letter and `,v1,v2...`, ended by
//! CRLF. Encoders write bytes, parsers take one line (terminator stripped)
//! and return a typed value or an error saying what was wrong.

use std::fmt::Write as _;

/// Sensors the robot has (N and O give 8 values each).
pub const SENSORS: usize = 8;

/// A command to the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `B`: BIOS and protocol version.
    Version,
    /// `D,l,r`: wheel speeds, pulses per 10 ms.
    SetSpeed(i32, i32),
    /// `E`: read the wheel speeds.
    ReadSpeed,
    /// `G,l,r`: set the position counters.
    SetPosition(i32, i32),
    /// `H`: read the position counters.
    ReadPosition,
    /// `L,n,s`: LED n off (s = 0) or on (1).
    Led(u8, u8),
    /// `N`: the 8 IR proximity readings.
    Proximity,
    /// `O`: the 8 ambient light readings.
    Light,
}

impl Command {
    /// The command letter.
    pub fn letter(&self) -> u8 {
        match self {
            Command::Version => b'B',
            Command::SetSpeed(..) => b'D',
            Command::ReadSpeed => b'E',
            Command::SetPosition(..) => b'G',
            Command::ReadPosition => b'H',
            Command::Led(..) => b'L',
            Command::Proximity => b'N',
            Command::Light => b'O',
        }
    }

    /// Append the command line, LF-terminated.
    pub fn encode(&self, out: &mut Vec<u8>) {
        let mut s = String::with_capacity(16);
        s.push(self.letter() as char);
        match *self {
            Command::SetSpeed(l, r) | Command::SetPosition(l, r) => {
                let _ = write!(s, ",{l},{r}");
            }
            Command::Led(n, on) => {
                let _ = write!(s, ",{n},{on}");
            }
            _ => {}
        }
        s.push('\n');
        out.extend_from_slice(s.as_bytes());
    }

    /// The command as text, without the terminator (for logs and `--dry-run`).
    pub fn text(&self) -> String {
        let mut v = Vec::new();
        self.encode(&mut v);
        v.pop();
        String::from_utf8(v).unwrap_or_default()
    }

    /// Parse a command line (the robot's side: the virtual Khepera).
    pub fn parse(line: &str) -> Result<Command, String> {
        let mut it = line.trim().split(',');
        let head = it.next().unwrap_or("");
        let args: Vec<&str> = it.collect();
        let nums = |n: usize| -> Result<Vec<i64>, String> {
            if args.len() != n {
                return Err(format!(
                    "{head}: expected {n} arguments, got {}",
                    args.len()
                ));
            }
            args.iter()
                .map(|a| {
                    a.trim()
                        .parse::<i64>()
                        .map_err(|_| format!("{head}: {a:?} is not an integer"))
                })
                .collect()
        };
        let i32_of = |v: i64| i32::try_from(v).map_err(|_| format!("{head}: {v} is out of range"));
        Ok(match head {
            "B" => {
                nums(0)?;
                Command::Version
            }
            "D" => {
                let v = nums(2)?;
                Command::SetSpeed(i32_of(v[0])?, i32_of(v[1])?)
            }
            "E" => {
                nums(0)?;
                Command::ReadSpeed
            }
            "G" => {
                let v = nums(2)?;
                Command::SetPosition(i32_of(v[0])?, i32_of(v[1])?)
            }
            "H" => {
                nums(0)?;
                Command::ReadPosition
            }
            "L" => {
                let v = nums(2)?;
                match (u8::try_from(v[0]), v[1]) {
                    (Ok(n), s @ 0..=2) => Command::Led(n, s as u8),
                    _ => return Err(format!("L: LED {} state {}", v[0], v[1])),
                }
            }
            "N" => {
                nums(0)?;
                Command::Proximity
            }
            "O" => {
                nums(0)?;
                Command::Light
            }
            "" => return Err("empty command".into()),
            other => return Err(format!("unknown command {other:?}")),
        })
    }
}

/// A reply from the robot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// `b,...`: version fields.
    Version(Vec<String>),
    /// `d`: speeds set.
    SpeedSet,
    /// `e,l,r`: wheel speeds, pulses per 10 ms.
    Speed(i32, i32),
    /// `g`: counters set.
    PositionSet,
    /// `h,l,r`: position counters, pulses (32-bit).
    Position(i32, i32),
    /// `l`: LED set.
    Led,
    /// `n,...`: 8 proximity readings, 0..1023, larger = closer.
    Proximity([u16; SENSORS]),
    /// `o,...`: 8 ambient light readings, lower = brighter.
    Light([u16; SENSORS]),
    /// `z,...`: the robot did not understand the command (the K-Team BIOS's
    /// error reply; its exact text is unverified on a real robot).
    Error(String),
}

/// The text the virtual robot sends for a command it cannot parse.
pub const ERROR_TEXT: &str = "Protocol error";

impl Reply {
    /// The reply letter (lowercase).
    pub fn letter(&self) -> u8 {
        match self {
            Reply::Version(_) => b'b',
            Reply::SpeedSet => b'd',
            Reply::Speed(..) => b'e',
            Reply::PositionSet => b'g',
            Reply::Position(..) => b'h',
            Reply::Led => b'l',
            Reply::Proximity(_) => b'n',
            Reply::Light(_) => b'o',
            Reply::Error(_) => b'z',
        }
    }

    /// Append the reply line, CRLF-terminated.
    pub fn encode(&self, out: &mut Vec<u8>) {
        let mut s = String::with_capacity(48);
        s.push(self.letter() as char);
        match self {
            Reply::Version(v) => v.iter().for_each(|f| {
                s.push(',');
                s.push_str(f);
            }),
            Reply::Speed(l, r) | Reply::Position(l, r) => {
                let _ = write!(s, ",{l},{r}");
            }
            Reply::Proximity(v) | Reply::Light(v) => v.iter().for_each(|x| {
                let _ = write!(s, ",{x}");
            }),
            Reply::Error(m) => {
                let _ = write!(s, ",{m}");
            }
            _ => {}
        }
        s.push_str("\r\n");
        out.extend_from_slice(s.as_bytes());
    }

    /// Parse one reply line (terminator stripped).
    pub fn parse(line: &str) -> Result<Reply, String> {
        let mut it = line.split(',');
        let head = it.next().unwrap_or("");
        let args: Vec<&str> = it.collect();
        let ints = |n: usize| -> Result<Vec<i64>, String> {
            if args.len() != n {
                return Err(format!(
                    "reply {head:?}: expected {n} values, got {}",
                    args.len()
                ));
            }
            args.iter()
                .map(|a| {
                    a.trim()
                        .parse::<i64>()
                        .map_err(|_| format!("reply {head:?}: {a:?} is not an integer"))
                })
                .collect()
        };
        let pair = |v: Vec<i64>| -> Result<(i32, i32), String> {
            match (i32::try_from(v[0]), i32::try_from(v[1])) {
                (Ok(a), Ok(b)) => Ok((a, b)),
                _ => Err(format!("reply {head:?}: value out of range")),
            }
        };
        let eight = |v: Vec<i64>| -> Result<[u16; SENSORS], String> {
            let mut out = [0u16; SENSORS];
            for (o, x) in out.iter_mut().zip(v) {
                *o = u16::try_from(x)
                    .ok()
                    .filter(|&x| x <= 4095)
                    .ok_or_else(|| format!("reply {head:?}: reading {x} out of range"))?;
            }
            Ok(out)
        };
        Ok(match head {
            "b" => Reply::Version(args.iter().map(|a| a.to_string()).collect()),
            "d" if args.is_empty() => Reply::SpeedSet,
            "e" => {
                let (l, r) = pair(ints(2)?)?;
                Reply::Speed(l, r)
            }
            "g" if args.is_empty() => Reply::PositionSet,
            "h" => {
                let (l, r) = pair(ints(2)?)?;
                Reply::Position(l, r)
            }
            "l" if args.is_empty() => Reply::Led,
            "n" => Reply::Proximity(eight(ints(SENSORS)?)?),
            "o" => Reply::Light(eight(ints(SENSORS)?)?),
            "z" => Reply::Error(args.join(",")),
            other => return Err(format!("not a reply: {other:?}")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enc(c: Command) -> String {
        let mut v = vec![];
        c.encode(&mut v);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn commands_encode_as_the_protocol_table_says() {
        // docs/protocols.md section 1: `D,10,-10\n`, `H\n`.
        assert_eq!(enc(Command::SetSpeed(10, -10)), "D,10,-10\n");
        assert_eq!(enc(Command::ReadPosition), "H\n");
        assert_eq!(enc(Command::Version), "B\n");
        assert_eq!(enc(Command::ReadSpeed), "E\n");
        assert_eq!(enc(Command::SetPosition(0, 0)), "G,0,0\n");
        assert_eq!(enc(Command::Led(1, 1)), "L,1,1\n");
        assert_eq!(enc(Command::Proximity), "N\n");
        assert_eq!(enc(Command::Light), "O\n");
    }

    #[test]
    fn replies_parse_to_typed_values() {
        // docs/protocols.md section 1: `d\r\n`, `h,1250,-1250\r\n`, `b,5.02,5.01`.
        assert_eq!(Reply::parse("d"), Ok(Reply::SpeedSet));
        assert_eq!(
            Reply::parse("h,1250,-1250"),
            Ok(Reply::Position(1250, -1250))
        );
        assert_eq!(
            Reply::parse("b,5.02,5.01"),
            Ok(Reply::Version(vec!["5.02".into(), "5.01".into()]))
        );
        assert_eq!(Reply::parse("e,-3,7"), Ok(Reply::Speed(-3, 7)));
        assert_eq!(
            Reply::parse("n,0,1,2,3,1023,5,6,7"),
            Ok(Reply::Proximity([0, 1, 2, 3, 1023, 5, 6, 7]))
        );
        assert_eq!(
            Reply::parse("o,480,470,50,460,450,500,499,498"),
            Ok(Reply::Light([480, 470, 50, 460, 450, 500, 499, 498]))
        );
        assert_eq!(
            Reply::parse("z,Protocol error"),
            Ok(Reply::Error("Protocol error".into()))
        );
        assert_eq!(Reply::parse("g"), Ok(Reply::PositionSet));
        assert_eq!(Reply::parse("l"), Ok(Reply::Led));
    }

    #[test]
    fn bad_replies_say_what_is_wrong() {
        for (line, why) in [
            ("n,1,2,3", "expected 8 values"),
            ("e,1,x", "not an integer"),
            ("n,1,2,3,4,5,6,7,99999", "out of range"),
            ("h,1,99999999999", "out of range"),
            ("q,1", "not a reply"),
            ("d,1", "not a reply"),
            ("", "not a reply"),
        ] {
            let e = Reply::parse(line).unwrap_err();
            assert!(e.contains(why), "{line}: {e}");
        }
    }

    #[test]
    fn replies_and_commands_round_trip() {
        for r in [
            Reply::SpeedSet,
            Reply::Speed(-127, 127),
            Reply::Position(i32::MIN, i32::MAX),
            Reply::Proximity([1023; 8]),
            Reply::Light([0, 500, 1, 2, 3, 4, 5, 6]),
            Reply::Error("Protocol error".into()),
        ] {
            let mut v = vec![];
            r.encode(&mut v);
            let s = String::from_utf8(v).unwrap();
            assert!(s.ends_with("\r\n"));
            assert_eq!(Reply::parse(s.trim_end()), Ok(r));
        }
        for c in [
            Command::SetSpeed(-5, 5),
            Command::SetPosition(1, 2),
            Command::Led(0, 1),
            Command::Proximity,
            Command::Light,
            Command::ReadSpeed,
            Command::ReadPosition,
            Command::Version,
        ] {
            assert_eq!(Command::parse(enc(c).trim_end()), Ok(c));
        }
    }

    #[test]
    fn bad_commands_are_refused_with_a_reason() {
        for (line, why) in [
            ("D,1", "expected 2 arguments"),
            ("D,a,b", "not an integer"),
            ("D,1,99999999999", "out of range"),
            ("X", "unknown command"),
            ("", "empty"),
            ("N,1", "expected 0 arguments"),
        ] {
            let e = Command::parse(line).unwrap_err();
            assert!(e.contains(why), "{line}: {e}");
        }
    }
}
