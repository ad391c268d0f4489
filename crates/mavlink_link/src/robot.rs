//! A MAVLink rover behind a `mavlink` crate connection: a reader thread
//! feeds the sans-IO `Vehicle`; `read` waits for a fresh set of range
//! readings, `drive` streams setpoints; a 1 Hz companion heartbeat and the
//! last setpoint are kept going while the loop idles; the vehicle's
//! heartbeat missing for 3 s is a lost link.

use crate::setpoint::{Limits, Setpoint, Target};
use crate::vehicle::{RangeKey, Ranges, Vehicle};
use mavlink::dialects::common::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavState,
    MavType,
};
use mavlink::{MavConnection, MavHeader, MavlinkVersion, Message};
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::{LinkError, Reading, Robot, WireCounters};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// ArduPilot Rover's custom modes (docs/protocols.md section 3).
pub mod mode {
    /// HOLD.
    pub const HOLD: u32 = 4;
    /// GUIDED.
    pub const GUIDED: u32 = 15;
}

/// Everything the link is told.
#[derive(Debug, Clone)]
pub struct Config {
    /// Range CSs; `Distance(empty)`: discover the DISTANCE_SENSORs at start.
    pub ranges: Ranges,
    /// Range that maps to "nothing near", m (the CSs' full scale).
    pub max_range: f64,
    /// A range at or below this is a collision, m.
    pub collision_range: f64,
    /// Stall: commanded at least 0.05 m/s and moving at less than this fraction of it.
    pub stall_ratio: f64,
    /// Which message carries the command.
    pub setpoint: Setpoint,
    /// The rover's limits.
    pub limits: Limits,
    /// Track width, m (wheel speeds to turn rate).
    pub track: f64,
    /// Forward speed the controller holds, m/s.
    pub cruise: f64,
    /// Setpoints and requested sensor messages per second.
    pub rate: f64,
    /// Seconds without the vehicle's heartbeat that count as a lost link.
    pub heartbeat_timeout: f64,
    /// Seconds a read waits for every CS to report again.
    pub sensor_wait: f64,
    /// Seconds without any reading of a CS that fail the link; a CS not heard
    /// yet (at start, after discovery) gets this long before a read fails.
    pub sensor_timeout: f64,
    /// Our system and component ids.
    pub ours: (u8, u8),
    /// The vehicle's, if given (else from its heartbeat).
    pub target: Option<(u8, u8)>,
    /// Switch to GUIDED at start (HOLD again on exit).
    pub set_guided: bool,
    /// Arm at start.
    pub arm: bool,
    /// MAVLink 1 instead of 2.
    pub mavlink1: bool,
    /// MAVLink 2 signing key.
    pub signing_key: Option<[u8; 32]>,
    /// Resend the last setpoint at `rate` while waiting for sensors (off with
    /// `--free-run`: a lockstep vehicle steps on every setpoint).
    pub repeat_while_reading: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            ranges: Ranges::Distance(vec![]),
            max_range: 0.5,
            collision_range: 0.1,
            stall_ratio: 0.25,
            setpoint: Setpoint::LocalNed,
            limits: Limits {
                speed: 1.0,
                turn: 2.0,
            },
            track: 0.33,
            cruise: 0.2,
            rate: 10.0,
            heartbeat_timeout: 3.0,
            sensor_wait: 0.2,
            sensor_timeout: 2.0,
            ours: (1, 191),
            target: None,
            set_guided: false,
            arm: false,
            mavlink1: false,
            signing_key: None,
            repeat_while_reading: true,
        }
    }
}

type Conn = Arc<dyn MavConnection<MavMessage> + Send + Sync>;

/// The rover.
pub struct Rover {
    conn: Conn,
    rx: Receiver<Result<(MavHeader, MavMessage), String>>,
    vehicle: Vehicle,
    cfg: Config,
    epoch: Instant,
    last_heartbeat: Option<Instant>,
    last_setpoint: Option<(f64, f64, Instant)>,
    commanded: [f64; 2],
    mode_set: bool,
    bad: Arc<AtomicU64>,
    sent: u64,
    ranges: Vec<f64>,
}

impl Rover {
    /// Connect (`udpin:`, `udpout:`, `tcpin:`, `tcpout:`, `serial:PATH:BAUD`),
    /// wait for the vehicle's heartbeat, request the sensor rates, optionally
    /// set GUIDED and arm, and discover the range sensors if none are given.
    pub fn connect(address: &str, cfg: Config, wait: Duration) -> Result<Self, LinkError> {
        let mut conn = mavlink::connect::<MavMessage>(address)
            .map_err(|e| LinkError::Io(format!("{address}: {e}")))?;
        conn.set_protocol_version(if cfg.mavlink1 {
            MavlinkVersion::V1
        } else {
            MavlinkVersion::V2
        });
        conn.set_allow_recv_any_version(true);
        if let Some(key) = cfg.signing_key {
            conn.setup_signing(Some(mavlink::SigningConfig::new(key, 0, true, false)));
        }
        let conn: Conn = Arc::new(conn);
        let (tx, rx) = std::sync::mpsc::channel();
        let bad = Arc::new(AtomicU64::new(0));
        {
            let (conn, bad) = (Arc::clone(&conn), Arc::clone(&bad));
            std::thread::spawn(move || {
                loop {
                    match conn.recv() {
                        Ok(m) => {
                            if tx.send(Ok(m)).is_err() {
                                return;
                            }
                        }
                        Err(mavlink::error::MessageReadError::Parse(_)) => {
                            bad.fetch_add(1, Ordering::Relaxed);
                        }
                        Err(mavlink::error::MessageReadError::Io(e)) => match e.kind() {
                            std::io::ErrorKind::WouldBlock
                            | std::io::ErrorKind::TimedOut
                            | std::io::ErrorKind::Interrupted => {}
                            _ => {
                                let _ = tx.send(Err(e.to_string()));
                                return;
                            }
                        },
                    }
                }
            });
        }
        let discover = matches!(&cfg.ranges, Ranges::Distance(k) if k.is_empty());
        let mut r = Self {
            conn,
            rx,
            vehicle: Vehicle::new(cfg.ranges.clone(), cfg.target),
            cfg,
            epoch: Instant::now(),
            last_heartbeat: None,
            last_setpoint: None,
            commanded: [0.0; 2],
            mode_set: false,
            bad,
            sent: 0,
            ranges: Vec::new(),
        };
        let deadline = Instant::now() + wait;
        while r.vehicle.heartbeat_age(r.now()).is_none() {
            if Instant::now() >= deadline {
                return Err(LinkError::Timeout(format!(
                    "{address}: no vehicle heartbeat in {} s",
                    wait.as_secs_f64()
                )));
            }
            r.pump(Duration::from_millis(50))?;
        }
        r.request_rates()?;
        if r.cfg.set_guided {
            r.command(MavCmd::MAV_CMD_DO_SET_MODE, [1.0, mode::GUIDED as f32, 0.0])?;
            r.mode_set = true;
        }
        if r.cfg.arm {
            r.command(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, [1.0, 0.0, 0.0])?;
        }
        if discover {
            r.discover(Duration::from_secs(2))?;
        }
        Ok(r)
    }

    fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn time_boot_ms(&self) -> u32 {
        self.epoch.elapsed().as_millis() as u32
    }

    fn target(&self) -> Target {
        let (system, component) = self.vehicle.target.unwrap_or((1, 1));
        Target { system, component }
    }

    fn send(&mut self, m: &MavMessage) -> Result<(), LinkError> {
        let h = MavHeader {
            system_id: u32::from(self.cfg.ours.0),
            component_id: self.cfg.ours.1,
            sequence: 0,
        };
        self.sent += 1;
        self.conn
            .send(&h, m)
            .map(|_| ())
            .map_err(|e| LinkError::Io(format!("sending {}: {e}", m.message_name())))
    }

    fn command(&mut self, cmd: MavCmd, p: [f32; 3]) -> Result<(), LinkError> {
        let t = self.target();
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: cmd,
            target_system: t.system,
            target_component: t.component,
            param1: p[0],
            param2: p[1],
            param3: p[2],
            ..Default::default()
        }))
    }

    fn request_rates(&mut self) -> Result<(), LinkError> {
        let us = (1e6 / self.cfg.rate.max(0.1)) as f32;
        let ranges = match self.cfg.ranges {
            Ranges::Distance(_) => 132.0, // DISTANCE_SENSOR
            Ranges::Obstacle(_) => 330.0, // OBSTACLE_DISTANCE
        };
        // LOCAL_POSITION_NED (32) for speed and position, ATTITUDE (30) for yaw.
        for id in [ranges, 32.0, 30.0] {
            self.command(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, [id, us, 0.0])?;
        }
        Ok(())
    }

    fn discover(&mut self, for_: Duration) -> Result<(), LinkError> {
        let mut keys = std::collections::BTreeSet::new();
        let deadline = Instant::now() + for_;
        while Instant::now() < deadline {
            let now = self.now();
            self.heartbeat_if_due()?;
            match self.rx.recv_timeout(Duration::from_millis(20)) {
                Ok(Ok((h, m))) => {
                    if let MavMessage::DISTANCE_SENSOR(d) = &m {
                        keys.insert(RangeKey {
                            id: d.id,
                            orientation: d.orientation as u8,
                        });
                    }
                    self.vehicle.on_message(&h, &m, now);
                }
                Ok(Err(e)) => return Err(LinkError::Closed(e)),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(LinkError::Closed("the MAVLink reader stopped".into()));
                }
            }
        }
        if keys.is_empty() {
            return Err(LinkError::Config(
                "no DISTANCE_SENSOR in 2 s: give --ranges ID:ORIENTATION,... or check the rangefinders".into(),
            ));
        }
        let keys: Vec<_> = keys.into_iter().collect();
        eprintln!(
            "mavlink-link: range CSs (id:orientation): {}",
            keys.iter()
                .map(|k| format!("{}:{}", k.id, k.orientation))
                .collect::<Vec<_>>()
                .join(",")
        );
        self.vehicle.set_ranges(Ranges::Distance(keys));
        Ok(())
    }

    fn heartbeat_if_due(&mut self) -> Result<(), LinkError> {
        if self
            .last_heartbeat
            .is_some_and(|t| t.elapsed() < Duration::from_secs(1))
        {
            return Ok(());
        }
        self.last_heartbeat = Some(Instant::now());
        self.send(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 0,
            mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            base_mode: MavModeFlag::empty(),
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        }))
    }

    /// Heartbeat, setpoint stream, lost-link check, then what arrives within `wait`.
    fn pump(&mut self, wait: Duration) -> Result<(), LinkError> {
        self.pump_with(wait, true)
    }

    fn pump_with(&mut self, wait: Duration, stream: bool) -> Result<(), LinkError> {
        self.heartbeat_if_due()?;
        if stream
            && let Some((v, w, t)) = self.last_setpoint
            && t.elapsed().as_secs_f64() >= 1.0 / self.cfg.rate.max(0.1)
        {
            self.setpoint(v, w)?;
        }
        let now = self.now();
        if let Some(age) = self.vehicle.heartbeat_age(now)
            && age > self.cfg.heartbeat_timeout
        {
            return Err(LinkError::Timeout(format!(
                "no heartbeat from the vehicle for {age:.1} s: link lost"
            )));
        }
        let mut first = true;
        loop {
            let r = if first {
                self.rx.recv_timeout(wait)
            } else {
                self.rx.try_recv().map_err(|e| match e {
                    std::sync::mpsc::TryRecvError::Empty => RecvTimeoutError::Timeout,
                    std::sync::mpsc::TryRecvError::Disconnected => RecvTimeoutError::Disconnected,
                })
            };
            first = false;
            match r {
                Ok(Ok((h, m))) => {
                    self.vehicle
                        .on_message(&h, &m, self.epoch.elapsed().as_secs_f64())
                }
                Ok(Err(e)) => return Err(LinkError::Closed(e)),
                Err(RecvTimeoutError::Timeout) => return Ok(()),
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(LinkError::Closed("the MAVLink reader stopped".into()));
                }
            }
        }
    }

    fn setpoint(&mut self, v: f64, omega: f64) -> Result<(), LinkError> {
        let m = self.cfg.setpoint.message(
            v,
            omega,
            self.cfg.limits,
            self.target(),
            self.time_boot_ms(),
        );
        self.last_setpoint = Some((v, omega, Instant::now()));
        self.send(&m)
    }

    fn v_omega(&self, left: f64, right: f64) -> (f64, f64) {
        if !(left.is_finite() && right.is_finite()) {
            return (0.0, 0.0);
        }
        (0.5 * (left + right), (right - left) / self.cfg.track)
    }

    /// Range CSs in use.
    pub fn cs(&self) -> usize {
        self.vehicle.cs()
    }

    /// Messages sent so far.
    pub fn sent(&self) -> u64 {
        self.sent
    }
}

impl Robot for Rover {
    fn layout(&self) -> (SensorLayout, Wheels) {
        (
            SensorLayout {
                proximity: vec![
                    Polarity::Range {
                        max: self.cfg.max_range
                    };
                    self.vehicle.cs()
                ],
                light: vec![],
            },
            Wheels {
                base: self.cfg.track,
                cruise_speed: self.cfg.cruise,
                max_speed: self.cfg.limits.speed,
            },
        )
    }

    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError> {
        let start = Instant::now();
        loop {
            self.pump_with(Duration::from_millis(5), self.cfg.repeat_while_reading)?;
            if self.vehicle.all_fresh() {
                break;
            }
            let waited = start.elapsed().as_secs_f64();
            // A CS heard and then silent for the timeout is lost at once; one
            // not heard yet gets the whole timeout of this read.
            let lost = self.vehicle.silent_for(self.now()) >= self.cfg.sensor_timeout;
            if self.vehicle.complete() && waited >= self.cfg.sensor_wait && !lost {
                break; // use the latest, a little stale
            }
            if lost && waited >= self.cfg.sensor_wait || waited >= self.cfg.sensor_timeout {
                return Err(LinkError::Timeout(format!(
                    "range sensors silent for {:.1} s",
                    self.cfg.sensor_timeout
                )));
            }
        }
        self.vehicle.take(self.cfg.max_range, &mut self.ranges);
        r.proximity.clone_from(&self.ranges);
        r.light.clear();
        let near = self.ranges.iter().any(|&d| d <= self.cfg.collision_range);
        let asked = self.commanded[0].abs().min(self.commanded[1].abs());
        let stalled = asked >= 0.05
            && self
                .vehicle
                .speed
                .is_some_and(|(s, _)| s < self.cfg.stall_ratio * asked);
        r.collision = near || stalled;
        r.pose = self.vehicle.pose();
        Ok(())
    }

    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError> {
        let (v, w) = self.v_omega(left, right);
        self.commanded = [self.commanded[1], v];
        self.setpoint(v, w)
    }

    fn idle(&mut self) -> Result<(), LinkError> {
        self.pump(Duration::ZERO)
    }

    fn stop(&mut self) -> Result<(), LinkError> {
        // A zero setpoint, twice (UDP may drop one), then HOLD if we set the mode.
        self.commanded = [0.0; 2];
        let r = self
            .setpoint(0.0, 0.0)
            .and_then(|()| self.setpoint(0.0, 0.0));
        self.last_setpoint = None;
        if self.mode_set {
            self.command(MavCmd::MAV_CMD_DO_SET_MODE, [1.0, mode::HOLD as f32, 0.0])?;
        }
        r
    }

    fn describe_drive(&self, left: f64, right: f64) -> String {
        let (v, w) = self.v_omega(left, right);
        let m = self
            .cfg
            .setpoint
            .message(v, w, self.cfg.limits, self.target(), 0);
        format!("{} {m:?}", m.message_name())
    }

    fn counters(&self) -> WireCounters {
        WireCounters {
            bytes_out: 0,
            bytes_in: 0,
            garbage: self.bad.load(Ordering::Relaxed),
            retries: 0,
        }
    }
}
