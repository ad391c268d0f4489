//! The robot's side of the wire: publish a frame, wait for the command that
//! answers it (matched by `seq`), and ask for `control` operations.

use crate::format::Format;
use crate::keys::Keys;
use crate::messages::{Cmd, Sense};
use crate::options::{Options, zenoh_config};
use std::time::Duration;
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;

/// How often a frame is sent again while its command has not come.
pub const RESEND: Duration = Duration::from_millis(500);

/// One robot's connection to the service.
pub struct Client {
    session: zenoh::Session,
    keys: Keys,
    /// The robot's `sense` publisher, on a declared key expression (sent as
    /// a number). A declared publisher only sends once it has heard of a
    /// subscriber: an access-control set-up must let the service's
    /// `sense` subscriber declaration reach the robot (config/secure).
    sense: zenoh::pubsub::Publisher<'static>,
    /// The robot id.
    pub robot: String,
    cmds: zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>,
    seq: u64,
    /// How long to wait for a command.
    pub timeout: Duration,
}

impl Client {
    /// Connect as `robot`.
    pub fn open(o: &Options, robot: &str) -> Result<Self, String> {
        let session = zenoh::open(zenoh_config(o)?)
            .wait()
            .map_err(|e| format!("zenoh: {e}"))?;
        let keys = Keys::new(&o.prefix);
        let cmds = session
            .declare_subscriber(keys.key(robot, "cmd"))
            .wait()
            .map_err(|e| e.to_string())?;
        let sense_key = session
            .declare_keyexpr(keys.key(robot, "sense"))
            .wait()
            .map_err(|e| e.to_string())?;
        let sense = session
            .declare_publisher(sense_key)
            .encoding(Format::Json.encoding())
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            session,
            keys,
            sense,
            robot: robot.into(),
            cmds,
            seq: 0,
            timeout: Duration::from_secs(5),
        })
    }

    /// Publish a frame (its `seq` is set here) and wait for the command that
    /// answers it, sending the frame again every [`RESEND`] meanwhile: a
    /// frame put before the service's subscription reached the router (a
    /// service starting or restarting) is dropped there, and the service
    /// answers a frame it already stepped with the same command.
    pub fn exchange(&mut self, mut sense: Sense) -> Result<Cmd, String> {
        self.seq += 1;
        sense.seq = self.seq;
        let bytes = Format::Json.encode(&sense)?;
        let now = std::time::Instant::now();
        let deadline = now + self.timeout;
        let mut resend = now;
        loop {
            let now = std::time::Instant::now();
            if deadline <= now {
                return Err(format!(
                    "no command on {} for seq {} within {:?} (is the service up and \
                     reachable, and does its access control let robot {:?} publish its sense?)",
                    self.keys.key(&self.robot, "cmd"),
                    self.seq,
                    self.timeout,
                    self.robot
                ));
            }
            if now >= resend {
                self.sense
                    .put(bytes.clone())
                    .wait()
                    .map_err(|e| e.to_string())?;
                resend = now + RESEND;
            }
            let left = deadline
                .saturating_duration_since(now)
                .min(resend.saturating_duration_since(now));
            if let Ok(Some(s)) = self.cmds.recv_timeout(left) {
                let c: Cmd = Format::of(s.encoding()).decode(&s.payload().to_bytes())?;
                if c.seq == self.seq {
                    return Ok(c);
                }
            }
        }
    }

    /// A `control` operation (`learn_on`, `learn_off`, `reset`, `save`, `load`).
    pub fn control(&self, op: &str) -> Result<String, String> {
        let replies = self
            .session
            .get(format!("{}?op={op}", self.keys.key(&self.robot, "control")))
            .wait()
            .map_err(|e| e.to_string())?;
        match replies.recv_timeout(self.timeout) {
            Ok(Some(r)) => match r.result() {
                Ok(s) => Ok(String::from_utf8_lossy(&s.payload().to_bytes()).into_owned()),
                Err(e) => Err(String::from_utf8_lossy(&e.payload().to_bytes()).into_owned()),
            },
            _ => Err(format!("no reply to control {op}")),
        }
    }
}
