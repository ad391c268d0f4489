//! A CAN rover: an actuator profile on a bus, paired with a sensor source
//! (range signals of a DBC on the same bus). `read` waits for every range
//! CS to report again and lets the profile see every frame (faults stop
//! the loop); `drive` sends the profile's command and repeats it at the
//! profile's rate while the loop idles; `stop` sends the profile's stop.

use crate::bus::CanBus;
use crate::dbc::SignalRef;
use crate::frame::CanFrame;
use crate::profile::Profile;
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::stall::{Stall, StallSpec};
use operant_link::{LinkError, Reading, Robot, WireCounters};
use std::time::{Duration, Instant};

/// Where the range CSs come from.
pub enum Source {
    /// DBC signals on the bus (converted to metres by their units).
    Dbc(Vec<SignalRef>),
    /// The `proximity` of frames on a zenoh `sense` key (metres), this many CSs.
    Zenoh(Box<operant_link::sense_source::SenseSource>, usize),
}

impl Source {
    fn len(&self) -> usize {
        match self {
            Source::Dbc(v) => v.len(),
            Source::Zenoh(_, n) => *n,
        }
    }
}

/// Sensor mapping and timing.
pub struct Config {
    /// Range CSs.
    pub ranges: Source,
    /// Range that maps to "nothing near", m.
    pub max_range: f64,
    /// A range at or below this is a collision, m.
    pub collision_range: f64,
    /// Track width, m.
    pub track: f64,
    /// Forward speed, m/s.
    pub cruise: f64,
    /// Largest wheel speed, m/s.
    pub max_speed: f64,
    /// Seconds a read waits for every CS to report again.
    pub sensor_wait: f64,
    /// Seconds without a reading of some CS that fail the link (sensor loss).
    pub sensor_timeout: f64,
    /// Repeat the command at the profile's rate while waiting for sensors
    /// (off with `--free-run`: a lockstep simulator steps on every command).
    pub repeat_while_reading: bool,
    /// The stalled-wheels UCS for the forward speed (the turn rate's is the
    /// same, judged from 0.3 rad/s).
    pub stall: StallSpec,
    /// The control period, s: how long each command has had when the next read comes.
    pub period: f64,
}

/// The rover.
pub struct CanRover {
    bus: Box<dyn CanBus>,
    profile: Box<dyn Profile>,
    cfg: Config,
    values: Vec<Option<f64>>,
    fresh: Vec<bool>,
    updated: Vec<Instant>,
    last: Option<(Vec<CanFrame>, Instant)>,
    stall: Stall,
    /// The turn rate's, on magnitudes (not every profile reports its sign).
    stall_turn: Stall,
    frames_in: u64,
    frames_out: u64,
}

impl CanRover {
    /// Put the rover under control (the profile's start frames).
    pub fn start(
        bus: Box<dyn CanBus>,
        profile: Box<dyn Profile>,
        cfg: Config,
    ) -> Result<Self, LinkError> {
        let n = cfg.ranges.len();
        let spec = cfg.stall;
        if n == 0 {
            return Err(LinkError::Config(
                "no range sensors: give --dbc FILE and --ranges MESSAGE.SIGNAL,..., or --zenoh-sense ROBOT".into(),
            ));
        }
        let mut r = Self {
            bus,
            profile,
            cfg,
            values: vec![None; n],
            fresh: vec![false; n],
            updated: vec![Instant::now(); n],
            last: None,
            stall: Stall::new(spec),
            stall_turn: Stall::new(StallSpec { least: 0.3, ..spec }),
            frames_in: 0,
            frames_out: 0,
        };
        for f in r.profile.start() {
            r.send(&f)?;
        }
        Ok(r)
    }

    /// Frames sent and received so far.
    pub fn frames(&self) -> (u64, u64) {
        (self.frames_out, self.frames_in)
    }

    fn send(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        self.frames_out += 1;
        self.bus.send(f)
    }

    fn handle(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        self.frames_in += 1;
        self.profile.on_frame(f)?;
        let Source::Dbc(ranges) = &self.cfg.ranges else {
            return Ok(());
        };
        for (i, s) in ranges.iter().enumerate() {
            if s.id == f.id
                && s.extended == f.extended
                && let Some(v) = s.decode(&f.data)
            {
                self.values[i] = Some(v * s.metres());
                self.fresh[i] = true;
                self.updated[i] = Instant::now();
            }
        }
        Ok(())
    }

    fn repeat_if_due(&mut self) -> Result<(), LinkError> {
        if let Some((frames, at)) = &self.last
            && at.elapsed() >= self.profile.repeat()
        {
            let frames = frames.clone();
            for f in &frames {
                self.send(f)?;
            }
            self.last = Some((frames, Instant::now()));
        }
        Ok(())
    }
}

impl Robot for CanRover {
    fn layout(&self) -> (SensorLayout, Wheels) {
        (
            SensorLayout {
                proximity: vec![
                    Polarity::Range {
                        max: self.cfg.max_range
                    };
                    self.cfg.ranges.len()
                ],
                light: vec![],
            },
            Wheels {
                base: self.cfg.track,
                cruise_speed: self.cfg.cruise,
                max_speed: self.cfg.max_speed,
            },
        )
    }

    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError> {
        let start = Instant::now();
        loop {
            if self.cfg.repeat_while_reading {
                self.repeat_if_due()?;
            }
            if let Some(f) = self.bus.recv(Duration::from_millis(5))? {
                self.handle(&f)?;
            }
            if let Source::Zenoh(src, n) = &mut self.cfg.ranges
                && let Some(frame) = src.latest(Duration::ZERO)
            {
                if frame.proximity.len() != *n {
                    return Err(LinkError::Protocol(format!(
                        "{}: {} proximity readings, the layout has {n}",
                        src.key(),
                        frame.proximity.len()
                    )));
                }
                for (i, v) in frame.proximity.iter().enumerate() {
                    if v.is_finite() {
                        self.values[i] = Some(*v);
                        self.fresh[i] = true;
                        self.updated[i] = Instant::now();
                    }
                }
            }
            if self.fresh.iter().all(|&f| f) {
                break;
            }
            let waited = start.elapsed().as_secs_f64();
            let oldest = self
                .updated
                .iter()
                .map(|t| t.elapsed().as_secs_f64())
                .fold(0.0, f64::max);
            let lost = oldest >= self.cfg.sensor_timeout;
            if waited >= self.cfg.sensor_wait && self.values.iter().all(Option::is_some) && !lost {
                break; // the latest, a little stale
            }
            if lost || waited >= self.cfg.sensor_timeout {
                let silent: Vec<String> = match &self.cfg.ranges {
                    Source::Dbc(r) => r
                        .iter()
                        .zip(&self.updated)
                        .filter(|(_, t)| t.elapsed().as_secs_f64() >= self.cfg.sensor_timeout)
                        .map(|(s, _)| s.name.clone())
                        .collect(),
                    Source::Zenoh(src, _) => vec![format!("frame on {}", src.key())],
                };
                return Err(LinkError::Timeout(format!(
                    "sensor loss: no {} for {:.1} s",
                    silent.join(", "),
                    self.cfg.sensor_timeout
                )));
            }
        }
        r.proximity.clear();
        r.proximity
            .extend(self.values.iter().map(|v| v.unwrap_or(self.cfg.max_range)));
        self.fresh.iter_mut().for_each(|f| *f = false);
        r.light.clear();
        let near = r.proximity.iter().any(|&d| d <= self.cfg.collision_range);
        // A stall (operant_link::stall): the rover's forward speed, or (where
        // it reports one) its turn rate, stays under a fraction of what its
        // response to the command would reach: a box against a wall may not
        // turn in place. Both detectors run every cycle.
        let dt = self.cfg.period;
        let v = self.stall.cycle(self.profile.speed(), dt);
        let w = self
            .stall_turn
            .cycle(self.profile.turn_rate().map(f64::abs), dt);
        let stalled = v || w;
        r.collision = near || stalled;
        r.pose = self.profile.pose();
        Ok(())
    }

    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError> {
        let m = self.cfg.max_speed;
        let peak = left.abs().max(right.abs());
        let (l, r) = if peak > m {
            (left * m / peak, right * m / peak)
        } else {
            (left, right)
        };
        let frames = self.profile.command(l, r, self.cfg.track);
        for f in &frames {
            self.send(f)?;
        }
        self.stall.command(0.5 * (l + r));
        self.stall_turn.command(((r - l) / self.cfg.track).abs());
        self.last = Some((frames, Instant::now()));
        Ok(())
    }

    fn idle(&mut self) -> Result<(), LinkError> {
        self.repeat_if_due()?;
        while let Some(f) = self.bus.recv(Duration::ZERO)? {
            self.handle(&f)?;
        }
        Ok(())
    }

    fn stop(&mut self) -> Result<(), LinkError> {
        self.last = None;
        self.stall.command(0.0);
        self.stall_turn.command(0.0);
        let mut r = Ok(());
        for f in self.profile.stop() {
            if let Err(e) = self.send(&f) {
                r = Err(e);
            }
        }
        let _ = self.bus.close();
        r
    }

    fn describe_drive(&self, left: f64, right: f64) -> String {
        format!(
            "{} command: wheels {left:.3} {right:.3} m/s",
            self.profile.name()
        )
    }

    fn counters(&self) -> WireCounters {
        // Bytes are the transport's business; the frames are counted in `frames`.
        WireCounters {
            garbage: self.bus.bad(),
            ..WireCounters::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bus::Loopback;
    use crate::profile::Agilex;

    fn ranges() -> Vec<SignalRef> {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/can/operant_rover.dbc"
        ))
        .unwrap();
        let d = crate::dbc::parse(&text).unwrap();
        vec![crate::dbc::find(&d, "RANGES_A.range_0").unwrap()]
    }

    fn cfg() -> Config {
        Config {
            ranges: Source::Dbc(ranges()),
            max_range: 0.5,
            collision_range: 0.1,
            track: 0.5,
            cruise: 0.2,
            max_speed: 0.4,
            sensor_wait: 0.0,
            sensor_timeout: 0.05,
            repeat_while_reading: false,
            stall: StallSpec::default(),
            period: 0.1,
        }
    }

    fn range_frame(mm: u16) -> CanFrame {
        let b = mm.to_le_bytes();
        CanFrame::new(0x6A0, &[b[0], b[1], 0, 0, 0, 0, 0, 0])
    }

    #[test]
    fn through_the_bus_trait_start_read_drive_and_stop() {
        let mut bus = Loopback::default();
        bus.incoming.push_back(range_frame(80));
        let sent = std::sync::Arc::clone(&bus.sent);
        let mut r = CanRover::start(Box::new(bus), Box::new(Agilex::default()), cfg()).unwrap();
        let mut reading = Reading::default();
        r.read(&mut reading).unwrap();
        assert_eq!(reading.proximity, [0.08], "mm by the DBC unit, in metres");
        assert!(
            reading.collision,
            "80 mm is inside the 100 mm collision range"
        );
        r.drive(0.3, 0.1).unwrap();
        r.stop().unwrap();
        let sent = sent.lock().unwrap().clone();
        // CAN mode, 0.2 m/s turning right at 0.4 rad/s, zero, standby.
        let want = [
            CanFrame::new(0x421, &[1]),
            CanFrame::new(0x111, &crate::profile::agilex_motion(0.2, -0.4)),
            CanFrame::new(0x111, &[0; 8]),
            CanFrame::new(0x421, &[0]),
        ];
        assert_eq!(sent, want);
    }

    #[test]
    fn a_turn_in_place_that_does_not_turn_is_a_stall_and_one_that_turns_is_not() {
        // Two turns in place at 0.8 rad/s asked, then the AgileX's motion
        // state (0x221: linear mm/s, angular mrad/s) reports the turn rate.
        let read_after = |turn_mrad: i16| {
            let mut bus = Loopback::default();
            for _ in 0..8 {
                bus.incoming.push_back(range_frame(400));
            }
            let mut r = CanRover::start(Box::new(bus), Box::new(Agilex::default()), cfg()).unwrap();
            let mut reading = Reading::default();
            r.read(&mut reading).unwrap();
            let state = crate::profile::agilex_motion(0.0, f64::from(turn_mrad) / 1000.0);
            // Cycles of 0.1 s: the stall waits out the rover's response and
            // the 0.3 s window, well within a second.
            (0..7)
                .map(|_| {
                    r.drive(-0.2, 0.2).unwrap();
                    r.handle(&CanFrame::new(crate::profile::agilex::MOTION_STATE, &state))
                        .unwrap();
                    r.read(&mut reading).unwrap();
                    reading.collision
                })
                .collect::<Vec<_>>()
        };
        let none = read_after(0);
        assert!(
            none[..2].iter().all(|&c| !c),
            "a start is not a stall: {none:?}"
        );
        assert!(
            none[6],
            "asked 0.8 rad/s, turned none for 0.7 s: stalled: {none:?}"
        );
        assert!(read_after(800).iter().all(|&c| !c), "turned as asked: free");
    }

    #[test]
    fn a_silent_sensor_is_a_sensor_loss() {
        let r = CanRover::start(
            Box::new(Loopback::default()),
            Box::new(Agilex::default()),
            cfg(),
        );
        let mut r = r.unwrap();
        let e = r.read(&mut Reading::default()).unwrap_err();
        assert!(
            e.to_string().contains("sensor loss: no RANGES_A.range_0"),
            "{e}"
        );
    }
}
