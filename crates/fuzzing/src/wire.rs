//! The robot links' sans-IO decoders and sessions, fed what a serial line,
//! a socket or a CAN bus may carry.

use crate::bytes::Bytes;

/// Khepera: one line as a reply and as a command (the virtual robot parses
/// commands), and the line splitter.
pub fn khepera_line(data: &[u8]) {
    use khepera_link::protocol::{Command, Reply};
    let text = String::from_utf8_lossy(data);
    let _ = Reply::parse(&text);
    if let Ok(c) = Command::parse(&text) {
        let mut out = Vec::new();
        c.encode(&mut out);
        let line = String::from_utf8_lossy(&out);
        assert_eq!(
            Command::parse(line.trim_end()),
            Ok(c),
            "a parsed command encodes to itself"
        );
    }
    let mut lines = khepera_link::lines::Lines::default();
    let mut out = Vec::new();
    lines.push(data, &mut out);
}

/// Khepera: the request/reply session with its timeouts and resends, fed
/// chunks of bytes between requests and polls.
pub fn khepera_session(data: &[u8]) {
    use khepera_link::protocol::Command;
    use khepera_link::session::Session;
    let mut b = Bytes(data);
    let mut s = Session::new(0.2, 2);
    let (mut out, mut done) = (Vec::new(), Vec::new());
    let mut now = 0.0;
    while !b.is_empty() {
        let cmd = match b.u8() % 8 {
            0 => Command::Version,
            1 => Command::SetSpeed(b.i32(), b.i32()),
            2 => Command::ReadSpeed,
            3 => Command::SetPosition(b.i32(), b.i32()),
            4 => Command::ReadPosition,
            5 => Command::Led(b.u8(), b.u8()),
            6 => Command::Proximity,
            _ => Command::Light,
        };
        s.request(cmd, now, &mut out);
        now += f64::from(b.u8()) / 100.0;
        let _ = s.receive(b.chunk(), now, &mut out, &mut done);
        let _ = s.poll(now, &mut out);
        out.clear();
        done.clear();
    }
}

/// Pioneer: the PSOS packet framer over a byte stream, each packet as a
/// SIP.
pub fn psos_stream(data: &[u8]) {
    use pioneer_link::packet::Decoder;
    use pioneer_link::sip::Sip;
    let mut d = Decoder::default();
    let mut packets = Vec::new();
    for part in data.chunks(61) {
        d.push(part, &mut packets);
    }
    for p in &packets {
        let _ = Sip::parse(p);
    }
    let _ = Sip::parse(data);
}

/// Pioneer: the client session (handshake, SIPs, keep-alive) fed chunks.
pub fn psos_client(data: &[u8]) {
    use pioneer_link::client::Client;
    let mut b = Bytes(data);
    let mut c = Client::default();
    let (mut out, mut ev) = (Vec::new(), Vec::new());
    c.start(0.0, &mut out);
    let mut now = 0.0;
    while !b.is_empty() {
        now += f64::from(b.u8()) / 50.0;
        let _ = c.receive(b.chunk(), now, &mut out, &mut ev);
        let _ = c.poll(now, &mut out);
        out.clear();
        ev.clear();
    }
}

/// SLCAN: the line decoder over a byte stream, and one line as a frame;
/// a parsed frame encodes back to a line that parses to it.
pub fn slcan(data: &[u8]) {
    use can_link::slcan::{Decoder, encode, parse_frame};
    let mut d = Decoder::default();
    let mut ev = Vec::new();
    for part in data.chunks(13) {
        d.push(part, &mut ev);
    }
    if let Ok(f) = parse_frame(&String::from_utf8_lossy(data)) {
        let mut line = Vec::new();
        encode(&f, &mut line);
        let text = String::from_utf8_lossy(&line);
        assert_eq!(
            parse_frame(text.trim_end_matches('\r')).as_ref(),
            Ok(&f),
            "{text:?}"
        );
    }
}

/// CAN: the AgileX and ODrive feedback decoders fed frames (11-bit id,
/// up to 8 bytes).
pub fn can_feedback(data: &[u8]) {
    use can_link::frame::CanFrame;
    use can_link::profile::{Agilex, Odrive, Profile};
    let mut b = Bytes(data);
    let mut a = Agilex::default();
    let mut o = Odrive::new((0, 1), 0.1, (1.0, -1.0));
    while !b.is_empty() {
        let id = b.u16() & 0x7FF;
        let n = (b.u8() % 9) as usize;
        let f = CanFrame::new(id, b.take(n));
        let _ = a.on_frame(&f);
        let _ = o.on_frame(&f);
        let _ = (a.speed(), a.turn_rate(), a.pose(), o.speed(), o.pose());
    }
}

/// DBC: a DBC text (up to the first NUL), then every signal of it decoded
/// from and encoded into the frame bytes after the NUL.
pub fn dbc(data: &[u8]) {
    use can_link::dbc::{find, parse};
    let (text, frame) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let Ok(text) = std::str::from_utf8(text) else {
        return;
    };
    let Ok(d) = parse(text) else { return };
    for m in d.messages().iter().take(16) {
        for s in m.signals().iter().take(16) {
            let Ok(sig) = find(&d, &format!("{}.{}", m.name(), s.name())) else {
                continue;
            };
            let _ = sig.decode(frame);
            let mut out = frame.to_vec();
            sig.encode(1.0, &mut out);
            let _ = sig.metres();
        }
    }
}

/// MAVLink: messages read from a byte stream (v1 and v2) into the link's
/// vehicle state, both ways of reading ranges.
pub fn mavlink_vehicle(data: &[u8]) {
    use mavlink::dialects::common::MavMessage;
    use mavlink_link::vehicle::{RangeKey, Ranges, Vehicle};
    let keys = (0..4)
        .map(|i| RangeKey {
            id: i,
            orientation: 0,
        })
        .collect();
    let mut vs = [
        Vehicle::new(Ranges::Distance(keys), None),
        Vehicle::new(Ranges::Obstacle(8), Some((1, 1))),
    ];
    let mut r = mavlink::MavlinkReader::new(data);
    let mut now = 0.0;
    let mut out = Vec::new();
    for _ in 0..=data.len() {
        match r.read_any_message::<MavMessage>() {
            Ok((h, m)) => {
                now += 0.05;
                for v in &mut vs {
                    v.on_message(&h, &m, now);
                    v.take(f64::NAN, &mut out);
                    let _ = (v.pose(), v.all_fresh(), v.complete(), v.cs());
                    let _ = (v.heartbeat_age(now), v.silent_for(now));
                }
            }
            Err(mavlink::error::MessageReadError::Io(_)) => break,
            Err(_) => {}
        }
    }
}

/// ROS 2: every CDR message decoder and the attachment on the same bytes;
/// a decoded scan binned, a decoded range as a CS; what decodes re-encodes
/// to something that decodes equal.
pub fn ros2_cdr(data: &[u8]) {
    use ros2_link::keys::Attachment;
    use ros2_link::mapping::{Bins, range_of};
    use ros2_link::msgs::{Bool, LaserScan, Message, Odometry, Range, Twist};
    if let Ok(s) = LaserScan::decode(data) {
        let mut out = Vec::new();
        Bins { n: 8, fov: 4.7 }.nearest(&s, &mut out);
        assert_eq!(out.len(), 8);
        round_trip(&s);
    }
    if let Ok(t) = Twist::decode(data) {
        round_trip(&t);
    }
    if let Ok(o) = Odometry::decode(data) {
        round_trip(&o);
    }
    let _ = Bool::decode(data);
    for variance in [true, false] {
        if let Ok(r) = Range::decode(data, variance) {
            let _ = range_of(&r);
        }
    }
    let _ = Attachment::decode(data);
}

fn round_trip<M: ros2_link::msgs::Message + PartialEq + std::fmt::Debug>(m: &M) {
    let again = M::decode(&m.encode()).expect("a decoded message re-encodes to one that decodes");
    // NaN fields make equality fail without anything being wrong: compare
    // the encodings instead.
    assert_eq!(again.encode(), m.encode());
}
