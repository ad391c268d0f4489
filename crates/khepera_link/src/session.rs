//! The client side of the protocol as a sans-IO state machine (after
//! quinn-proto): requests go out as bytes, replies come in as bytes, time is
//! passed in. Requests may be pipelined; each reply is matched to the oldest
//! outstanding request of its letter. Echoed commands, noise and stray
//! replies are dropped and counted; a request whose reply does not come in
//! `timeout` (counted from when it reached the head of the queue) is sent
//! again, up to `retries` times, then the session fails.

use crate::lines::Lines;
use crate::protocol::{Command, Reply};
use std::collections::VecDeque;

/// Counters of what the session survived.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Noise lines and unparsable replies.
    pub garbage: u64,
    /// Our own commands echoed back.
    pub echoes: u64,
    /// Replies with no outstanding request.
    pub stray: u64,
    /// Requests sent again.
    pub retries: u64,
    /// `z` error replies.
    pub errors: u64,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    cmd: Command,
    tries: u32,
}

/// The session.
#[derive(Debug, Clone)]
pub struct Session {
    lines: Lines,
    pending: VecDeque<Pending>,
    head_since: f64,
    /// Seconds to wait for the head request's reply.
    pub timeout: f64,
    /// Resends before giving up.
    pub retries: u32,
    counters: Counters,
    scratch: Vec<String>,
}

impl Session {
    /// A session with these timings.
    pub fn new(timeout: f64, retries: u32) -> Self {
        Self {
            lines: Lines::default(),
            pending: VecDeque::new(),
            head_since: 0.0,
            timeout,
            retries,
            counters: Counters::default(),
            scratch: Vec::new(),
        }
    }

    /// What was survived so far.
    pub fn counters(&self) -> Counters {
        Counters {
            garbage: self.counters.garbage + self.lines.garbage,
            ..self.counters
        }
    }

    /// Requests still waiting for a reply.
    pub fn outstanding(&self) -> usize {
        self.pending.len()
    }

    /// Queue `cmd`: its bytes are appended to `out`.
    pub fn request(&mut self, cmd: Command, now: f64, out: &mut Vec<u8>) {
        if self.pending.is_empty() {
            self.head_since = now;
        }
        self.pending.push_back(Pending { cmd, tries: 0 });
        cmd.encode(out);
    }

    /// Forget every outstanding request (after a failure, before a final stop).
    pub fn clear(&mut self) {
        self.pending.clear();
    }

    /// When the head request times out, if one is outstanding.
    pub fn deadline(&self) -> Option<f64> {
        (!self.pending.is_empty()).then_some(self.head_since + self.timeout)
    }

    fn resend(&mut self, i: usize, now: f64, out: &mut Vec<u8>, why: &str) -> Result<(), String> {
        let p = &mut self.pending[i];
        if p.tries >= self.retries {
            return Err(format!(
                "no valid reply to {} after {} tries ({why})",
                p.cmd.text(),
                p.tries + 1
            ));
        }
        p.tries += 1;
        self.counters.retries += 1;
        p.cmd.encode(out);
        if i == 0 {
            self.head_since = now;
        }
        Ok(())
    }

    /// Bytes from the robot: completed requests go to `done` with their
    /// replies; resends (after lost or refused replies) are appended to `out`.
    pub fn receive(
        &mut self,
        bytes: &[u8],
        now: f64,
        out: &mut Vec<u8>,
        done: &mut Vec<(Command, Reply)>,
    ) -> Result<(), String> {
        let mut lines = std::mem::take(&mut self.scratch);
        lines.clear();
        self.lines.push(bytes, &mut lines);
        let mut result = Ok(());
        for line in lines.drain(..) {
            if result.is_err() {
                break;
            }
            if line.as_bytes()[0].is_ascii_uppercase() {
                self.counters.echoes += 1;
                continue;
            }
            let reply = match Reply::parse(&line) {
                Ok(r) => r,
                Err(_) => {
                    self.counters.garbage += 1;
                    continue;
                }
            };
            if let Reply::Error(m) = &reply {
                // The robot refused the oldest request: send it again.
                self.counters.errors += 1;
                if !self.pending.is_empty() {
                    result = self.resend(0, now, out, &format!("the robot replied z,{m}"));
                } else {
                    self.counters.stray += 1;
                }
                continue;
            }
            let want = reply.letter().to_ascii_uppercase();
            match self.pending.iter().position(|p| p.cmd.letter() == want) {
                None => self.counters.stray += 1,
                Some(i) => {
                    // Replies before it were lost: ask again at once.
                    for k in 0..i {
                        if let Err(e) = self.resend(k, now, out, "reply lost") {
                            result = Err(e);
                        }
                    }
                    let p = self.pending.remove(i).expect("index from position");
                    if i == 0 {
                        self.head_since = now;
                    }
                    done.push((p.cmd, reply));
                }
            }
        }
        self.scratch = lines;
        result
    }

    /// Advance time: a timed-out head request is sent again (its bytes to
    /// `out`), or the session fails once it has had all its tries.
    pub fn poll(&mut self, now: f64, out: &mut Vec<u8>) -> Result<(), String> {
        match self.deadline() {
            Some(d) if now >= d => self.resend(0, now, out, "timeout"),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s() -> Session {
        Session::new(0.2, 2)
    }

    fn feed(s: &mut Session, bytes: &[u8], now: f64) -> (Vec<(Command, Reply)>, Vec<u8>) {
        let (mut out, mut done) = (vec![], vec![]);
        s.receive(bytes, now, &mut out, &mut done).unwrap();
        (done, out)
    }

    #[test]
    fn pipelined_requests_complete_in_order() {
        let mut s = s();
        let mut out = vec![];
        for c in [Command::Proximity, Command::Light, Command::ReadSpeed] {
            s.request(c, 0.0, &mut out);
        }
        assert_eq!(out, b"N\nO\nE\n");
        let (done, resent) = feed(
            &mut s,
            b"n,1,2,3,4,5,6,7,8\r\no,9,9,9,9,9,9,9,9\r\ne,5,",
            0.01,
        );
        assert_eq!(done.len(), 2);
        assert!(resent.is_empty());
        let (done, _) = feed(&mut s, b"5\r\n", 0.02);
        assert_eq!(done, [(Command::ReadSpeed, Reply::Speed(5, 5))]);
        assert_eq!(s.outstanding(), 0);
    }

    #[test]
    fn echoes_and_noise_are_skipped() {
        let mut s = s();
        let mut out = vec![];
        s.request(Command::SetSpeed(10, -10), 0.0, &mut out);
        let (done, _) = feed(&mut s, b"D,10,-10\r\n\x07\xfe\r\nd\r\n", 0.01);
        assert_eq!(done, [(Command::SetSpeed(10, -10), Reply::SpeedSet)]);
        let c = s.counters();
        assert_eq!((c.echoes, c.garbage), (1, 1));
    }

    #[test]
    fn a_timeout_resends_then_fails_after_the_retries() {
        let mut s = s();
        let mut out = vec![];
        s.request(Command::Proximity, 0.0, &mut out);
        out.clear();
        s.poll(0.1, &mut out).unwrap();
        assert!(out.is_empty(), "not yet");
        s.poll(0.21, &mut out).unwrap();
        assert_eq!(out, b"N\n");
        s.poll(0.42, &mut out).unwrap();
        let e = s.poll(0.63, &mut out).unwrap_err();
        assert!(e.contains("no valid reply to N after 3 tries"), "{e}");
    }

    #[test]
    fn a_lost_reply_is_asked_again_as_soon_as_a_later_one_arrives() {
        let mut s = s();
        let mut out = vec![];
        s.request(Command::Proximity, 0.0, &mut out);
        s.request(Command::ReadSpeed, 0.0, &mut out);
        let (done, resent) = feed(&mut s, b"e,0,0\r\n", 0.05);
        assert_eq!(done, [(Command::ReadSpeed, Reply::Speed(0, 0))]);
        assert_eq!(resent, b"N\n");
        assert_eq!(s.counters().retries, 1);
    }

    #[test]
    fn an_error_reply_resends_the_refused_command_and_strays_are_counted() {
        let mut s = s();
        let mut out = vec![];
        s.request(Command::SetSpeed(1, 1), 0.0, &mut out);
        let (_, resent) = feed(&mut s, b"z,Protocol error\r\n", 0.01);
        assert_eq!(resent, b"D,1,1\n");
        let (done, _) = feed(&mut s, b"d\r\nd\r\n", 0.02);
        assert_eq!(done.len(), 1);
        let c = s.counters();
        assert_eq!((c.errors, c.stray), (1, 1));
    }
}
