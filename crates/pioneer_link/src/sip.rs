//! The standard server information packet (SIP), docs/protocols.md section 2:
//! raw fields as they are on the wire (decode and encode), and their SI
//! values through a robot's conversion factors.

/// A motor SIP, raw.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Sip {
    /// Packet type: 0x32 stopped, 0x33 moving (0x30-0x3F).
    pub kind: u8,
    /// x, 15 bits, wraps.
    pub x: u16,
    /// y, 15 bits, wraps.
    pub y: u16,
    /// θ, robot units.
    pub theta: i16,
    /// Left wheel velocity, robot units.
    pub left_vel: i16,
    /// Right wheel velocity.
    pub right_vel: i16,
    /// Battery, 0.1 V.
    pub battery: u8,
    /// Byte 12: bit 0 left-wheel stall, bits 1-7 rear bumpers.
    pub stall_left: u8,
    /// Byte 13: bit 0 right-wheel stall, bits 1-7 front bumpers.
    pub stall_right: u8,
    /// Heading setpoint.
    pub control: i16,
    /// Flags (bit 0: motors on).
    pub flags: u16,
    /// Compass, 2 degree units.
    pub compass: u8,
    /// (sonar index, raw range).
    pub sonars: Vec<(u8, u16)>,
    /// The optional trailer (timer or gripper u16, analog, digin, digout), if present.
    pub trailer: Option<[u8; 5]>,
}

/// True for a motor SIP's type byte.
pub fn is_motor_sip(kind: u8) -> bool {
    (0x30..=0x3F).contains(&kind)
}

impl Sip {
    /// Decode packet data.
    pub fn parse(d: &[u8]) -> Result<Sip, String> {
        if d.len() < 20 {
            return Err(format!("SIP of {} bytes: at least 20", d.len()));
        }
        if !is_motor_sip(d[0]) {
            return Err(format!("packet type 0x{:02X} is not a motor SIP", d[0]));
        }
        let u = |i: usize| u16::from_le_bytes([d[i], d[i + 1]]);
        let n = usize::from(d[19]);
        let end = 20 + 3 * n;
        if d.len() < end {
            return Err(format!(
                "SIP says {n} sonar readings, has room for {}",
                (d.len() - 20) / 3
            ));
        }
        let sonars = (0..n)
            .map(|k| {
                let o = 20 + 3 * k;
                (d[o], u(o + 1))
            })
            .collect();
        let trailer = d.get(end..end + 5).map(|t| [t[0], t[1], t[2], t[3], t[4]]);
        Ok(Sip {
            kind: d[0],
            x: u(1) & 0x7FFF,
            y: u(3) & 0x7FFF,
            theta: u(5) as i16,
            left_vel: u(7) as i16,
            right_vel: u(9) as i16,
            battery: d[11],
            stall_left: d[12],
            stall_right: d[13],
            control: u(14) as i16,
            flags: u(16),
            compass: d[18],
            sonars,
            trailer,
        })
    }

    /// Encode packet data (the robot's side).
    pub fn data(&self) -> Vec<u8> {
        let mut d = Vec::with_capacity(25 + 3 * self.sonars.len());
        d.push(self.kind);
        for v in [
            self.x & 0x7FFF,
            self.y & 0x7FFF,
            self.theta as u16,
            self.left_vel as u16,
            self.right_vel as u16,
        ] {
            d.extend_from_slice(&v.to_le_bytes());
        }
        d.extend_from_slice(&[self.battery, self.stall_left, self.stall_right]);
        d.extend_from_slice(&(self.control as u16).to_le_bytes());
        d.extend_from_slice(&self.flags.to_le_bytes());
        d.push(self.compass);
        d.push(self.sonars.len() as u8);
        for &(i, r) in &self.sonars {
            d.push(i);
            d.extend_from_slice(&r.to_le_bytes());
        }
        if let Some(t) = self.trailer {
            d.extend_from_slice(&t);
        }
        d
    }

    /// Either wheel stalled.
    pub fn stalled(&self) -> bool {
        (self.stall_left | self.stall_right) & 1 != 0
    }

    /// Any bumper pressed (front or rear).
    pub fn bumped(&self) -> bool {
        (self.stall_left | self.stall_right) & 0xFE != 0
    }
}

/// Signed difference of two 15-bit wrapping coordinates.
pub fn delta15(now: u16, before: u16) -> i32 {
    let d = (i32::from(now) - i32::from(before)).rem_euclid(0x8000);
    if d >= 0x4000 { d - 0x8000 } else { d }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packet;
    use crate::packet::hex;

    const EXAMPLE: &str = "FA FB 21 32 E8 03 D0 07 00 04 64 00 78 00 7D 03 00 00 04 01 00 00 02 00 DC 05 03 90 01 00 00 00 00 00 DC F7";

    fn example() -> Sip {
        Sip {
            kind: 0x32,
            x: 1000,
            y: 2000,
            theta: 1024,
            left_vel: 100,
            right_vel: 120,
            battery: 125,
            stall_left: 0x03,
            stall_right: 0,
            control: 1024,
            flags: 1,
            compass: 0,
            sonars: vec![(0, 1500), (3, 400)],
            trailer: Some([0; 5]),
        }
    }

    #[test]
    fn the_protocols_sip_example_decodes_field_by_field() {
        let bytes = hex(EXAMPLE);
        let mut d = packet::Decoder::default();
        let mut out = vec![];
        d.push(&bytes, &mut out);
        assert_eq!(out.len(), 1, "checksum DC F7 verifies");
        let s = Sip::parse(&out[0]).unwrap();
        assert_eq!(s, example());
        assert!(s.stalled(), "left stall");
        assert!((f64::from(s.battery) / 10.0 - 12.5).abs() < 1e-12);
    }

    #[test]
    fn the_example_encodes_back_byte_for_byte() {
        let mut v = vec![];
        packet::frame(&example().data(), &mut v);
        assert_eq!(v, hex(EXAMPLE));
    }

    #[test]
    fn short_or_foreign_packets_are_refused() {
        assert!(Sip::parse(&[0x32; 10]).unwrap_err().contains("at least 20"));
        assert!(
            Sip::parse(&[0x20; 30])
                .unwrap_err()
                .contains("not a motor SIP")
        );
        let mut d = example().data();
        d[19] = 9;
        assert!(Sip::parse(&d).unwrap_err().contains("9 sonar"));
    }

    #[test]
    fn coordinates_unwrap_across_15_bits() {
        assert_eq!(delta15(5, 0x7FFB), 10);
        assert_eq!(delta15(0x7FFB, 5), -10);
        assert_eq!(delta15(100, 40), 60);
    }
}
