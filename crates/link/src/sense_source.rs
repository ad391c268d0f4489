//! Range sensors from zenoh: the latest frame on `<prefix>/<robot>/sense`
//! (the wire's `Sense`, JSON or CBOR as its encoding says), for robots
//! whose sensors live on another computer or bus (a CAN rover's lidar node).
//! The frame's `proximity` values are the CSs, in the units the link's
//! layout expects.

use crate::LinkError;
use operant_zenoh_wire::messages::Sense;
use operant_zenoh_wire::{Format, Keys, Options, zenoh_config};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::sample::Sample;

/// A subscription to one robot's sense frames.
pub struct SenseSource {
    _session: zenoh::Session,
    sub: zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>,
    key: String,
    /// Frames that did not parse (counted, skipped).
    pub malformed: u64,
}

impl SenseSource {
    /// Subscribe to `<prefix>/<robot>/sense`.
    pub fn open(o: &Options, robot: &str) -> Result<Self, LinkError> {
        let session = zenoh::open(zenoh_config(o).map_err(LinkError::Config)?)
            .wait()
            .map_err(|e| LinkError::Remote(format!("zenoh: {e}")))?;
        let key = Keys::new(&o.prefix).key(robot, "sense");
        let sub = session
            .declare_subscriber(&key)
            .wait()
            .map_err(|e| LinkError::Remote(format!("{key}: {e}")))?;
        Ok(Self {
            _session: session,
            sub,
            key,
            malformed: 0,
        })
    }

    /// The key listened on.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The newest frame that arrived within `wait` (older ones are dropped).
    pub fn latest(&mut self, wait: Duration) -> Option<Sense> {
        let deadline = Instant::now() + wait;
        let mut newest = None;
        loop {
            let sample = match self.sub.try_recv() {
                Ok(Some(s)) => Some(s),
                _ if newest.is_some() => None,
                _ => {
                    let left = deadline.saturating_duration_since(Instant::now());
                    if left.is_zero() {
                        None
                    } else {
                        self.sub.recv_timeout(left).ok().flatten()
                    }
                }
            };
            let Some(s) = sample else { return newest };
            match Format::of(s.encoding()).decode::<Sense>(&s.payload().to_bytes()) {
                Ok(f) => newest = Some(f),
                Err(_) => self.malformed += 1,
            }
        }
    }
}
