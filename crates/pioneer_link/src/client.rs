//! The client side of the Pioneer connection as a sans-IO state machine:
//! bytes and the time in, bytes and events out. The SYNC0, SYNC1, SYNC2
//! handshake (each echoed; SYNC2's reply carries the robot's name, class and
//! subclass), resent on timeout; a SIP during the handshake means the robot
//! is still open from an earlier client, so it is sent CLOSE and the
//! handshake starts again; then OPEN, ENABLE 1, SONAR 1. Once open, a PULSE
//! goes out whenever nothing else has for `keepalive` seconds (the robot's
//! watchdog stops it after about 2 s of silence).

use crate::command::{Command, id};
use crate::packet::{Decoder, Dropped};
use crate::sip::{Sip, is_motor_sip};

/// The robot's identification from SYNC2.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Ident {
    /// Robot name.
    pub name: String,
    /// Class (`Pioneer`).
    pub class: String,
    /// Subclass (`pion1m`, `p2dx`, `p3dx`, ...).
    pub subclass: String,
}

/// What the connection produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The handshake finished and OPEN was sent.
    Connected(Ident),
    /// A motor SIP.
    Sip(Sip),
    /// Any other packet (its type byte), or a SIP that did not parse.
    Other(u8),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Sync(u8),
    Open,
}

/// The connection.
#[derive(Debug, Clone)]
pub struct Client {
    decoder: Decoder,
    phase: Phase,
    last_sent: f64,
    sync_sent: f64,
    sync_tries: u32,
    /// Handshakes restarted because the robot was still open.
    pub restarts: u32,
    /// Seconds before a SYNC is sent again.
    pub sync_timeout: f64,
    /// Tries of one SYNC before giving up.
    pub sync_tries_max: u32,
    /// Seconds of silence after which a PULSE goes out.
    pub keepalive: f64,
    /// SIPs that did not parse.
    pub bad_sips: u64,
    packets: Vec<Vec<u8>>,
}

impl Default for Client {
    fn default() -> Self {
        Self {
            decoder: Decoder::default(),
            phase: Phase::Sync(0),
            last_sent: 0.0,
            sync_sent: 0.0,
            sync_tries: 0,
            restarts: 0,
            sync_timeout: 0.25,
            sync_tries_max: 12,
            keepalive: 0.25,
            bad_sips: 0,
            packets: Vec::new(),
        }
    }
}

impl Client {
    /// True once the handshake is done.
    pub fn is_open(&self) -> bool {
        self.phase == Phase::Open
    }

    /// What the framer dropped.
    pub fn dropped(&self) -> Dropped {
        self.decoder.dropped
    }

    /// Begin: SYNC0.
    pub fn start(&mut self, now: f64, out: &mut Vec<u8>) {
        self.phase = Phase::Sync(0);
        self.sync_tries = 0;
        self.send_sync(0, now, out);
    }

    fn send_sync(&mut self, k: u8, now: f64, out: &mut Vec<u8>) {
        self.sync_tries += 1;
        self.sync_sent = now;
        self.send(&Command::bare(k), now, out);
    }

    /// Send a command (it counts as the keepalive).
    pub fn send(&mut self, c: &Command, now: f64, out: &mut Vec<u8>) {
        c.encode(out);
        self.last_sent = now;
    }

    /// Bytes from the robot.
    pub fn receive(
        &mut self,
        bytes: &[u8],
        now: f64,
        out: &mut Vec<u8>,
        events: &mut Vec<Event>,
    ) -> Result<(), String> {
        let mut packets = std::mem::take(&mut self.packets);
        self.decoder.push(bytes, &mut packets);
        let mut result = Ok(());
        for d in packets.drain(..) {
            let Some(&kind) = d.first() else { continue };
            match self.phase {
                Phase::Open => {
                    if is_motor_sip(kind) {
                        match Sip::parse(&d) {
                            Ok(s) => events.push(Event::Sip(s)),
                            Err(_) => {
                                self.bad_sips += 1;
                                events.push(Event::Other(kind));
                            }
                        }
                    } else {
                        events.push(Event::Other(kind));
                    }
                }
                Phase::Sync(_) if is_motor_sip(kind) => {
                    // Still open from an earlier client: close it, sync again.
                    self.restarts += 1;
                    if self.restarts > 5 {
                        result = Err("the robot keeps sending SIPs: it will not close".into());
                        break;
                    }
                    self.send(&Command::bare(id::CLOSE), now, out);
                    self.start(now, out);
                }
                Phase::Sync(k) if kind == k && k < 2 && d.len() == 1 => {
                    self.phase = Phase::Sync(k + 1);
                    self.sync_tries = 0;
                    self.send_sync(k + 1, now, out);
                }
                Phase::Sync(2) if kind == 2 => {
                    let mut f = d[1..]
                        .split(|&b| b == 0)
                        .map(|s| String::from_utf8_lossy(s).trim().to_string());
                    let ident = Ident {
                        name: f.next().unwrap_or_default(),
                        class: f.next().unwrap_or_default(),
                        subclass: f.next().unwrap_or_default(),
                    };
                    self.phase = Phase::Open;
                    self.send(&Command::bare(id::OPEN), now, out);
                    self.send(&Command::int(id::ENABLE, 1), now, out);
                    self.send(&Command::int(id::SONAR, 1), now, out);
                    events.push(Event::Connected(ident));
                }
                Phase::Sync(_) => {} // out of sequence echoes: the timeout resends
            }
        }
        self.packets = packets;
        result
    }

    /// Advance time: resend a SYNC that was not answered, or keep the open
    /// connection alive with a PULSE.
    pub fn poll(&mut self, now: f64, out: &mut Vec<u8>) -> Result<(), String> {
        match self.phase {
            Phase::Sync(k) if now - self.sync_sent >= self.sync_timeout => {
                if self.sync_tries >= self.sync_tries_max {
                    return Err(format!(
                        "no answer to SYNC{k} after {} tries: is a Pioneer on the line?",
                        self.sync_tries
                    ));
                }
                // Restart from SYNC0, as ARIA does.
                let tries = self.sync_tries;
                self.start(now, out);
                self.sync_tries = tries + 1;
                Ok(())
            }
            Phase::Open if now - self.last_sent >= self.keepalive => {
                self.send(&Command::bare(id::PULSE), now, out);
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packet::frame;

    fn pkt(data: &[u8]) -> Vec<u8> {
        let mut v = vec![];
        frame(data, &mut v);
        v
    }

    fn sync2_reply() -> Vec<u8> {
        pkt(b"\x02Robbie\0Pioneer\0pion1m\0")
    }

    fn datas(bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut d = Decoder::default();
        let mut v = vec![];
        d.push(bytes, &mut v);
        v
    }

    #[test]
    fn the_handshake_syncs_then_opens_enables_and_starts_the_sonars() {
        let mut c = Client::default();
        let (mut out, mut ev) = (vec![], vec![]);
        c.start(0.0, &mut out);
        assert_eq!(datas(&out), vec![vec![0]]);
        out.clear();
        c.receive(&pkt(&[0]), 0.01, &mut out, &mut ev).unwrap();
        assert_eq!(datas(&out), vec![vec![1]]);
        out.clear();
        c.receive(&pkt(&[1]), 0.02, &mut out, &mut ev).unwrap();
        assert_eq!(datas(&out), vec![vec![2]]);
        out.clear();
        c.receive(&sync2_reply(), 0.03, &mut out, &mut ev).unwrap();
        assert!(c.is_open());
        assert_eq!(
            datas(&out),
            vec![vec![1], vec![4, 0x3B, 1, 0], vec![28, 0x3B, 1, 0]]
        );
        assert_eq!(
            ev,
            vec![Event::Connected(Ident {
                name: "Robbie".into(),
                class: "Pioneer".into(),
                subclass: "pion1m".into()
            })]
        );
    }

    #[test]
    fn a_robot_still_open_is_closed_and_synced_again() {
        let mut c = Client::default();
        let (mut out, mut ev) = (vec![], vec![]);
        c.start(0.0, &mut out);
        out.clear();
        let sip = crate::sip::Sip {
            kind: 0x32,
            ..Default::default()
        };
        c.receive(&pkt(&sip.data()), 0.05, &mut out, &mut ev)
            .unwrap();
        assert_eq!(datas(&out), vec![vec![2], vec![0]], "CLOSE, then SYNC0");
        assert_eq!(c.restarts, 1);
    }

    #[test]
    fn an_unanswered_sync_is_resent_then_the_connection_fails() {
        let mut c = Client {
            sync_tries_max: 3,
            ..Client::default()
        };
        let mut out = vec![];
        c.start(0.0, &mut out);
        out.clear();
        c.poll(0.1, &mut out).unwrap();
        assert!(out.is_empty());
        c.poll(0.3, &mut out).unwrap();
        assert_eq!(datas(&out), vec![vec![0]]);
        c.poll(0.6, &mut out).unwrap();
        let e = c.poll(0.9, &mut out).unwrap_err();
        assert!(e.contains("no answer to SYNC0 after 3 tries"), "{e}");
    }

    #[test]
    fn an_idle_open_connection_sends_a_pulse_every_keepalive() {
        let mut c = Client::default();
        let (mut out, mut ev) = (vec![], vec![]);
        c.start(0.0, &mut out);
        for r in [pkt(&[0]), pkt(&[1]), sync2_reply()] {
            c.receive(&r, 0.0, &mut out, &mut ev).unwrap();
        }
        out.clear();
        c.poll(0.2, &mut out).unwrap();
        assert!(out.is_empty());
        c.poll(0.25, &mut out).unwrap();
        assert_eq!(datas(&out), vec![vec![0]], "PULSE");
    }
}
