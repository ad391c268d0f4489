//! A MAVLink rover behind a `mavlink` crate connection: a reader thread
//! feeds the sans-IO `Vehicle`; `read` waits for a fresh set of range
//! readings, `drive` streams setpoints; a 1 Hz companion heartbeat and the
//! last setpoint are kept going while the loop idles; the vehicle's
//! heartbeat missing for 3 s is a lost link.
//!
//! The order at start: heartbeat, sensor rates, the range sensors heard,
//! and only then the mode and arming, each answered by a COMMAND_ACK. The
//! stop on every way out (the loop's end, a failed start, a drop or a panic
//! unwinding): zero setpoints and HOLD, resent until the vehicle's heartbeat
//! shows HOLD (and, with `disarm_on_exit`, the disarm is acknowledged), for
//! at most `stop_wait`, before the connection closes: a TCP peer may drop
//! what arrives after the close.

use crate::mode::{self, Mode};
use crate::setpoint::{Limits, Setpoint, Target};
use crate::vehicle::{RangeKey, Ranges, Vehicle};
use mavlink::dialects::common::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavResult,
    MavState, MavType,
};
use mavlink::{MAVLinkMessageRaw, MavConnection, MavHeader, MavlinkVersion, Message};
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::stall::{Stall, StallSpec};
use operant_link::{LinkError, Reading, Robot, WireCounters};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Everything the link is told.
#[derive(Debug, Clone)]
pub struct Config {
    /// Range CSs; `Distance(empty)`: discover the DISTANCE_SENSORs at start.
    pub ranges: Ranges,
    /// Range that maps to "nothing near", m (the CSs' full scale).
    pub max_range: f64,
    /// A range at or below this is a collision, m.
    pub collision_range: f64,
    /// The stalled-wheels UCS (forward speed against the vehicle's response).
    pub stall: StallSpec,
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
    /// Switch to GUIDED at start.
    pub set_guided: bool,
    /// Arm at start.
    pub arm: bool,
    /// Seconds to go on asking to arm while the autopilot refuses (0: once).
    pub wait_arm: f64,
    /// Disarm on the way out (after HOLD).
    pub disarm_on_exit: bool,
    /// Seconds a command waits for its COMMAND_ACK.
    pub ack_timeout: f64,
    /// Seconds the stop waits for the vehicle to show it.
    pub stop_wait: f64,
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
            stall: StallSpec::default(),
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
            wait_arm: 0.0,
            disarm_on_exit: false,
            ack_timeout: 3.0,
            stop_wait: 1.5,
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
    stall: Stall,
    /// The vehicle's clock at the speed measurement the stall last judged.
    speed_stamp: Option<f64>,
    mode_set: bool,
    armed_by_us: bool,
    stopped: bool,
    /// Cycles driven while the vehicle was not in the mode that takes setpoints.
    pub not_guided: u64,
    bad: Arc<AtomicU64>,
    bytes_in: Arc<AtomicU64>,
    bytes_out: u64,
    sent: u64,
    ranges: Vec<f64>,
    notes: Vec<String>,
}

impl Rover {
    /// Connect (`udpin:`, `udpout:`, `tcpin:`, `tcpout:`, `serial:PATH:BAUD`),
    /// wait for the vehicle's heartbeat, request the sensor rates, find the
    /// range sensors (discovered if none are given), then set GUIDED and
    /// arm if asked, each acknowledged. A start that fails after the mode
    /// was set stops the vehicle (HOLD) before it returns the error.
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
        let bytes_in = Arc::new(AtomicU64::new(0));
        {
            let (conn, bad, bytes_in) =
                (Arc::clone(&conn), Arc::clone(&bad), Arc::clone(&bytes_in));
            std::thread::spawn(move || {
                loop {
                    match conn.recv_raw() {
                        Ok(raw) => {
                            let (len, version) = match &raw {
                                MAVLinkMessageRaw::V1(m) => {
                                    (m.raw_bytes().len(), MavlinkVersion::V1)
                                }
                                MAVLinkMessageRaw::V2(m) => {
                                    (m.raw_bytes().len(), MavlinkVersion::V2)
                                }
                            };
                            bytes_in.fetch_add(len as u64, Ordering::Relaxed);
                            let Ok(m) = MavMessage::parse(version, raw.message_id(), raw.payload())
                            else {
                                bad.fetch_add(1, Ordering::Relaxed);
                                continue;
                            };
                            let h = MavHeader {
                                system_id: raw.system_id(),
                                component_id: raw.component_id(),
                                sequence: raw.sequence(),
                            };
                            if tx.send(Ok((h, m))).is_err() {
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
            stall: Stall::new(cfg.stall),
            speed_stamp: None,
            cfg,
            epoch: Instant::now(),
            last_heartbeat: None,
            last_setpoint: None,
            mode_set: false,
            armed_by_us: false,
            stopped: false,
            not_guided: 0,
            bad,
            bytes_in,
            bytes_out: 0,
            sent: 0,
            ranges: Vec::new(),
            notes: Vec::new(),
        };
        let deadline = Instant::now() + wait;
        while r.vehicle.heartbeat_age(r.now()).is_none() {
            if Instant::now() >= deadline {
                r.stopped = true; // nothing to stop: no vehicle was heard
                return Err(LinkError::Timeout(format!(
                    "{address}: no vehicle heartbeat in {} s",
                    wait.as_secs_f64()
                )));
            }
            r.pump(Duration::from_millis(50))?;
        }
        r.request_rates()?;
        let sensors = if discover {
            r.discover(Duration::from_secs(2))
        } else {
            r.await_sensors(Duration::from_secs_f64(r.cfg.sensor_timeout))
        };
        if let Err(e) = sensors {
            r.stopped = true; // neither mode nor arming was touched
            return Err(e);
        }
        if let Err(e) = r.take_control() {
            let (Ok(stop) | Err(stop)) = r.stop_confirmed();
            return Err(e.then(stop));
        }
        Ok(r)
    }

    /// GUIDED and arming, as asked, each acknowledged.
    fn take_control(&mut self) -> Result<(), LinkError> {
        if self.cfg.set_guided {
            // PX4 takes OFFBOARD only while setpoints stream: stand still meanwhile.
            self.last_setpoint = Some((0.0, 0.0, Instant::now()));
            self.mode_set = true;
            self.set_mode(Mode::Guided)?;
        }
        if self.cfg.arm {
            let until = Instant::now() + Duration::from_secs_f64(self.cfg.wait_arm.max(0.0));
            loop {
                match self.command_acked(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, [1.0, 0.0, 0.0]) {
                    Ok(()) => break,
                    Err(e) if Instant::now() >= until => return Err(e),
                    Err(_) => self.wait_for(Duration::from_millis(500))?,
                }
            }
            self.armed_by_us = true;
        }
        Ok(())
    }

    fn set_mode(&mut self, m: Mode) -> Result<(), LinkError> {
        let ap = self.vehicle.autopilot;
        let [p2, p3] = m.params(ap);
        self.command_acked(MavCmd::MAV_CMD_DO_SET_MODE, [1.0, p2, p3])?;
        // The heartbeat shows it within a second or two.
        let t0 = self.now();
        let until = Instant::now() + Duration::from_secs_f64(self.cfg.ack_timeout);
        loop {
            if self.vehicle.heartbeat_at().is_some_and(|t| t >= t0)
                && self.vehicle.custom_mode.is_some_and(|c| m.is(ap, c))
            {
                return Ok(());
            }
            if Instant::now() >= until {
                return Err(LinkError::Robot(format!(
                    "the vehicle acknowledged {} but its heartbeat shows {} after {} s",
                    m.name(ap),
                    self.vehicle
                        .custom_mode
                        .map_or("no mode".into(), |c| mode::describe(ap, c)),
                    self.cfg.ack_timeout
                )));
            }
            self.pump(Duration::from_millis(20))?;
        }
    }

    /// Send a command and wait for its COMMAND_ACK (resent every second):
    /// anything but ACCEPTED, or none in `ack_timeout`, is an error carrying
    /// the autopilot's latest STATUSTEXTs.
    fn command_acked(&mut self, cmd: MavCmd, p: [f32; 3]) -> Result<(), LinkError> {
        let since = self.now();
        let until = Instant::now() + Duration::from_secs_f64(self.cfg.ack_timeout);
        let mut confirmation = 0u8;
        let mut next_send = Instant::now();
        loop {
            if Instant::now() >= next_send {
                self.command_n(cmd, p, confirmation)?;
                confirmation = confirmation.saturating_add(1);
                next_send = Instant::now() + Duration::from_secs(1);
            }
            match self.vehicle.ack(cmd, since) {
                Some(MavResult::MAV_RESULT_ACCEPTED) => return Ok(()),
                Some(MavResult::MAV_RESULT_IN_PROGRESS) | None => {}
                Some(r) => {
                    // Let a STATUSTEXT sent with the refusal arrive.
                    self.pump(Duration::from_millis(100))?;
                    return Err(LinkError::Robot(format!(
                        "{cmd:?} refused: {r:?} ({}){}",
                        r as u32,
                        self.autopilot_says()
                    )));
                }
            }
            if Instant::now() >= until {
                return Err(LinkError::Timeout(format!(
                    "{cmd:?}: no COMMAND_ACK in {} s{}",
                    self.cfg.ack_timeout,
                    self.autopilot_says()
                )));
            }
            self.pump(Duration::from_millis(20))?;
        }
    }

    fn autopilot_says(&self) -> String {
        let t = self.vehicle.texts();
        if t.is_empty() {
            String::new()
        } else {
            format!("; the autopilot says: {t}")
        }
    }

    fn wait_for(&mut self, d: Duration) -> Result<(), LinkError> {
        let until = Instant::now() + d;
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            self.pump(left.min(Duration::from_millis(50)))?;
        }
        Ok(())
    }

    /// Wait until every given range CS has reported once.
    fn await_sensors(&mut self, for_: Duration) -> Result<(), LinkError> {
        let until = Instant::now() + for_;
        while !self.vehicle.complete() {
            if Instant::now() >= until {
                return Err(LinkError::Timeout(format!(
                    "range sensors not heard in {:.1} s (check --ranges or --obstacle-bins and the rangefinders)",
                    for_.as_secs_f64()
                )));
            }
            self.pump(Duration::from_millis(20))?;
        }
        Ok(())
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
        let n = self
            .conn
            .send(&h, m)
            .map_err(|e| LinkError::Io(format!("sending {}: {e}", m.message_name())))?;
        self.bytes_out += n as u64;
        Ok(())
    }

    fn command_n(&mut self, cmd: MavCmd, p: [f32; 3], confirmation: u8) -> Result<(), LinkError> {
        let t = self.target();
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: cmd,
            target_system: t.system,
            target_component: t.component,
            confirmation,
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
            self.command_n(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, [id, us, 0.0], 0)?;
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
        self.receive(wait)
    }

    /// Whatever arrives within `wait`, into the vehicle's state.
    fn receive(&mut self, wait: Duration) -> Result<(), LinkError> {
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

    /// True when the setpoint message needs GUIDED (OFFBOARD) to be obeyed.
    fn needs_guided(&self) -> bool {
        matches!(self.cfg.setpoint, Setpoint::LocalNed | Setpoint::Attitude)
    }

    /// Say once, and count, a vehicle that will not obey: not in the mode
    /// the setpoints need, or disarmed.
    fn check_obeying(&mut self) {
        let ap = self.vehicle.autopilot;
        let wrong_mode = self.needs_guided()
            && self
                .vehicle
                .custom_mode
                .is_some_and(|c| !Mode::Guided.is(ap, c));
        let disarmed = self.vehicle.armed == Some(false);
        if wrong_mode || disarmed {
            if self.not_guided == 0 {
                let why = match (wrong_mode, self.vehicle.custom_mode) {
                    (true, Some(c)) => format!(
                        "in {}, not {}",
                        mode::describe(ap, c),
                        Mode::Guided.name(ap)
                    ),
                    _ => "disarmed".into(),
                };
                eprintln!(
                    "mavlink-link: the vehicle is {why}: it ignores the setpoints (--set-mode-guided, --arm)"
                );
            }
            self.not_guided += 1;
        }
    }

    /// The stop, shown by the vehicle: zero setpoints and HOLD (when the
    /// link set the mode or the vehicle is in the mode that takes them),
    /// then disarm if asked, resent every 200 ms until the heartbeat shows
    /// HOLD (and the disarm is acknowledged), for at most `stop_wait`.
    /// Ok(what was seen) or Err(what was not).
    fn stop_confirmed(&mut self) -> Result<String, String> {
        self.stopped = true;
        self.stall.command(0.0);
        self.last_setpoint = None;
        let ap = self.vehicle.autopilot;
        let hold = self.mode_set
            || (self.needs_guided()
                && self
                    .vehicle
                    .custom_mode
                    .is_some_and(|c| Mode::Guided.is(ap, c)));
        let disarm =
            self.cfg.disarm_on_exit && (self.armed_by_us || self.vehicle.armed == Some(true));
        let start = Instant::now();
        let t0 = self.now();
        let until = start + Duration::from_secs_f64(self.cfg.stop_wait.max(0.0));
        let [p2, p3] = Mode::Hold.params(ap);
        let mut next = start;
        let mut errors = String::new();
        loop {
            if Instant::now() >= next {
                next = Instant::now() + Duration::from_millis(200);
                // A zero setpoint, twice (UDP may drop one), then HOLD.
                let mut r = self
                    .setpoint(0.0, 0.0)
                    .and_then(|()| self.setpoint(0.0, 0.0));
                self.last_setpoint = None;
                if hold {
                    r = r.and_then(|()| {
                        self.command_n(MavCmd::MAV_CMD_DO_SET_MODE, [1.0, p2, p3], 0)
                    });
                }
                if disarm && hold_seen(&self.vehicle, ap, t0) {
                    r = r.and_then(|()| {
                        self.command_n(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, [0.0, 0.0, 0.0], 0)
                    });
                }
                if let Err(e) = r {
                    errors = format!(" ({e})");
                }
            }
            let held = !hold || hold_seen(&self.vehicle, ap, t0);
            let disarmed = !disarm
                || self.vehicle.ack(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, t0)
                    == Some(MavResult::MAV_RESULT_ACCEPTED);
            if held && disarmed {
                let took = start.elapsed().as_secs_f64();
                return Ok(match (hold, disarm) {
                    (false, _) => {
                        "zero setpoints sent (the link did not set the mode: no HOLD)".into()
                    }
                    (true, false) => {
                        format!("stop confirmed: HOLD seen {took:.2} s after the stop")
                    }
                    (true, true) => format!(
                        "stop confirmed: HOLD and the disarm seen {took:.2} s after the stop"
                    ),
                });
            }
            if Instant::now() >= until {
                let seen = match self.vehicle.custom_mode {
                    _ if self.vehicle.heartbeat_at().is_none_or(|t| t < t0) => {
                        "no heartbeat since".to_string()
                    }
                    Some(c) => format!("the heartbeat shows {}", mode::describe(ap, c)),
                    None => "no mode".into(),
                };
                return Err(format!(
                    "the stop was not confirmed in {:.1} s ({}{seen}){errors}",
                    self.cfg.stop_wait,
                    if held {
                        "HOLD seen, no disarm ack; "
                    } else {
                        ""
                    }
                ));
            }
            if let Err(e) = self.receive(Duration::from_millis(20)) {
                return Err(format!("the stop was not confirmed: {e}"));
            }
        }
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

/// HOLD in a heartbeat heard since `t0`.
fn hold_seen(v: &Vehicle, ap: Option<MavAutopilot>, t0: f64) -> bool {
    v.heartbeat_at().is_some_and(|t| t >= t0) && v.custom_mode.is_some_and(|c| Mode::Hold.is(ap, c))
}

impl Drop for Rover {
    /// The last fail-safe: a rover dropped without its stop (an early
    /// return, a panic unwinding) stops before the connection closes.
    fn drop(&mut self) {
        if !self.stopped {
            let _ = self.stop_confirmed();
        }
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
        // The vehicle's speed against what its response would have reached
        // under the last command, over the time between its last two speed
        // measurements by its own clock (a lockstep simulator's is its
        // simulated time); without a clock, one control period.
        let period = 1.0 / self.cfg.rate.max(0.1);
        let stamp = self.vehicle.velocity_time();
        let dt = match (stamp, self.speed_stamp) {
            (Some(t), Some(l)) if t >= l && t - l <= 2.0 => t - l,
            _ => period,
        };
        self.speed_stamp = stamp;
        let stalled = self.stall.cycle(self.vehicle.forward_speed(), dt);
        r.collision = near || stalled;
        r.pose = self.vehicle.pose();
        self.check_obeying();
        Ok(())
    }

    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError> {
        let (v, w) = self.v_omega(left, right);
        let s = self.cfg.limits.speed;
        self.stall.command(v.clamp(-s, s));
        self.setpoint(v, w)
    }

    fn idle(&mut self) -> Result<(), LinkError> {
        self.pump(Duration::ZERO)
    }

    fn stop(&mut self) -> Result<(), LinkError> {
        if self.not_guided > 0 {
            self.notes.push(format!(
                "{} cycles driven while the vehicle was not in {} or not armed",
                self.not_guided,
                Mode::Guided.name(self.vehicle.autopilot)
            ));
        }
        self.notes.push(format!(
            "the vehicle's response time {:.2} s ({})",
            self.stall.response(),
            if self.cfg.stall.response.is_some() {
                "given"
            } else {
                "learned"
            }
        ));
        match self.stop_confirmed() {
            Ok(s) => {
                self.notes.push(s);
                Ok(())
            }
            Err(e) => Err(LinkError::Timeout(e)),
        }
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
            bytes_out: self.bytes_out,
            bytes_in: self.bytes_in.load(Ordering::Relaxed),
            garbage: self.bad.load(Ordering::Relaxed),
            retries: 0,
        }
    }

    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }
}
