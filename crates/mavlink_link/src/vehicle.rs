//! What the link knows of the vehicle, sans-IO: messages and the time in,
//! state out. The vehicle's ids from its heartbeat (or flags), the link's
//! health from the heartbeat's age, range CSs from DISTANCE_SENSOR (one CS
//! per id and orientation) or OBSTACLE_DISTANCE (sectors binned), speed from
//! LOCAL_POSITION_NED or VFR_HUD, pose from LOCAL_POSITION_NED and ATTITUDE,
//! and what the autopilot says of itself: its mode and arming (HEARTBEAT),
//! its answers to commands (COMMAND_ACK) and its words (STATUSTEXT).

use mavlink::MavHeader;
use mavlink::dialects::common::{
    MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavResult, MavType,
};
use operant_link::Pose;
use std::collections::VecDeque;

/// How many of the autopilot's latest STATUSTEXTs are kept for messages.
const TEXTS: usize = 4;

/// One range CS: a DISTANCE_SENSOR's id and orientation (MAV_SENSOR_ROTATION).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct RangeKey {
    /// Sensor id.
    pub id: u8,
    /// MAV_SENSOR_ROTATION (0 forward, 1 forward-right 45°, 2 right, ..., 7 forward-left).
    pub orientation: u8,
}

impl std::str::FromStr for RangeKey {
    type Err = String;
    /// `ID:ORIENTATION`, e.g. `3:0`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, o) = s
            .split_once(':')
            .ok_or_else(|| format!("range sensor {s:?}: ID:ORIENTATION, e.g. 3:0"))?;
        let p = |v: &str| {
            v.trim()
                .parse::<u8>()
                .map_err(|_| format!("range sensor {s:?}: {v:?} is not 0 to 255"))
        };
        Ok(RangeKey {
            id: p(i)?,
            orientation: p(o)?,
        })
    }
}

/// Where the range CSs come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Ranges {
    /// DISTANCE_SENSOR, these CSs in this order.
    Distance(Vec<RangeKey>),
    /// OBSTACLE_DISTANCE, its sectors binned into this many CSs clockwise
    /// from the message's angle offset (each CS the nearest in its bin).
    Obstacle(usize),
}

/// The vehicle's state.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// Its ids, once known.
    pub target: Option<(u8, u8)>,
    last_heartbeat: Option<f64>,
    ranges: Ranges,
    /// Latest range per CS, m, and when it came.
    values: Vec<Option<(f64, f64)>>,
    /// Readings since the last `take`.
    fresh: Vec<bool>,
    /// Ground speed, m/s, and when (VFR_HUD's, unsigned).
    pub speed: Option<(f64, f64)>,
    /// Velocity north and east, m/s (LOCAL_POSITION_NED).
    velocity: Option<(f64, f64)>,
    /// LOCAL_POSITION_NED's time_boot_ms, s: the vehicle's own clock.
    velocity_time: Option<f64>,
    north_east: Option<(f64, f64)>,
    yaw: Option<f64>,
    origin: Option<(f64, f64, f64)>,
    /// The autopilot's kind, custom mode and armed flag from its heartbeat.
    pub autopilot: Option<MavAutopilot>,
    /// Its custom mode.
    pub custom_mode: Option<u32>,
    /// Armed (HEARTBEAT base_mode SAFETY_ARMED).
    pub armed: Option<bool>,
    /// The latest COMMAND_ACK per command, with when it came.
    acks: Vec<(MavCmd, MavResult, f64)>,
    /// The autopilot's latest STATUSTEXTs.
    texts: VecDeque<String>,
    /// Messages seen.
    pub messages: u64,
}

impl Vehicle {
    /// A vehicle whose range CSs are `ranges`; `target`: ids given by flags.
    pub fn new(ranges: Ranges, target: Option<(u8, u8)>) -> Self {
        let n = match &ranges {
            Ranges::Distance(k) => k.len(),
            Ranges::Obstacle(n) => *n,
        };
        Self {
            target,
            last_heartbeat: None,
            ranges,
            values: vec![None; n],
            fresh: vec![false; n],
            speed: None,
            velocity: None,
            velocity_time: None,
            north_east: None,
            yaw: None,
            origin: None,
            autopilot: None,
            custom_mode: None,
            armed: None,
            acks: Vec::new(),
            texts: VecDeque::new(),
            messages: 0,
        }
    }

    /// Replace the range CSs (after discovering them), keeping the rest.
    pub fn set_ranges(&mut self, ranges: Ranges) {
        let n = match &ranges {
            Ranges::Distance(k) => k.len(),
            Ranges::Obstacle(n) => *n,
        };
        self.ranges = ranges;
        self.values = vec![None; n];
        self.fresh = vec![false; n];
    }

    /// Range CSs.
    pub fn cs(&self) -> usize {
        self.values.len()
    }

    /// Seconds since the vehicle's last heartbeat (None: never heard).
    pub fn heartbeat_age(&self, now: f64) -> Option<f64> {
        self.last_heartbeat.map(|t| now - t)
    }

    /// When the vehicle's last heartbeat came (None: never).
    pub fn heartbeat_at(&self) -> Option<f64> {
        self.last_heartbeat
    }

    /// One message from the link.
    pub fn on_message(&mut self, h: &MavHeader, m: &MavMessage, now: f64) {
        self.messages += 1;
        match m {
            MavMessage::HEARTBEAT(hb) => {
                // The autopilot's own heartbeat, not a GCS's or another companion's.
                let vehicle = hb.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID
                    && !matches!(
                        hb.mavtype,
                        MavType::MAV_TYPE_GCS | MavType::MAV_TYPE_ONBOARD_CONTROLLER
                    );
                let ours = match self.target {
                    Some((s, c)) => u32::from(s) == h.system_id && c == h.component_id,
                    None => vehicle,
                };
                if ours {
                    self.target
                        .get_or_insert((h.system_id as u8, h.component_id));
                    self.last_heartbeat = Some(now);
                    self.autopilot = Some(hb.autopilot);
                    self.custom_mode = Some(hb.custom_mode);
                    self.armed = Some(
                        hb.base_mode
                            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
                    );
                }
            }
            MavMessage::COMMAND_ACK(a) if self.sent_by_vehicle(h) => {
                self.acks.retain(|(c, _, _)| *c != a.command);
                self.acks.push((a.command, a.result, now));
            }
            MavMessage::STATUSTEXT(t) if self.sent_by_vehicle(h) => {
                let text = t
                    .text
                    .to_str()
                    .unwrap_or_default()
                    .trim_end_matches('\0')
                    .trim()
                    .to_string();
                if !text.is_empty() {
                    if self.texts.len() == TEXTS {
                        self.texts.pop_front();
                    }
                    self.texts.push_back(text);
                }
            }
            MavMessage::DISTANCE_SENSOR(d) => {
                if let Ranges::Distance(keys) = &self.ranges {
                    let key = RangeKey {
                        id: d.id,
                        orientation: d.orientation as u8,
                    };
                    if let Some(i) = keys.iter().position(|k| *k == key) {
                        let max = f64::from(d.max_distance.max(1)) / 100.0;
                        let r = (f64::from(d.current_distance) / 100.0).min(max);
                        self.values[i] = Some((r, now));
                        self.fresh[i] = true;
                    }
                }
            }
            MavMessage::OBSTACLE_DISTANCE(o) => {
                if let Ranges::Obstacle(n) = self.ranges {
                    let max = f64::from(o.max_distance) / 100.0;
                    let mut bins = vec![f64::INFINITY; n];
                    let inc = if o.increment == 0 {
                        5.0
                    } else {
                        f64::from(o.increment)
                    };
                    for (k, &d) in o.distances.iter().enumerate() {
                        if d == u16::MAX {
                            continue;
                        }
                        let angle = (k as f64 * inc).rem_euclid(360.0);
                        let b = ((angle / 360.0 * n as f64) as usize).min(n - 1);
                        let r = if d > o.max_distance {
                            max
                        } else {
                            f64::from(d) / 100.0
                        };
                        bins[b] = bins[b].min(r);
                    }
                    for (i, b) in bins.into_iter().enumerate() {
                        if b.is_finite() {
                            self.values[i] = Some((b, now));
                            self.fresh[i] = true;
                        }
                    }
                }
            }
            MavMessage::LOCAL_POSITION_NED(p) => {
                self.speed = Some((f64::from(p.vx).hypot(f64::from(p.vy)), now));
                self.velocity = Some((f64::from(p.vx), f64::from(p.vy)));
                self.velocity_time = Some(f64::from(p.time_boot_ms) / 1000.0);
                self.north_east = Some((f64::from(p.x), f64::from(p.y)));
            }
            MavMessage::VFR_HUD(v) => self.speed = Some((f64::from(v.groundspeed.abs()), now)),
            MavMessage::ATTITUDE(a) => self.yaw = Some(f64::from(a.yaw)),
            _ => {}
        }
    }

    /// A message from the vehicle's ids (any, while they are not known).
    fn sent_by_vehicle(&self, h: &MavHeader) -> bool {
        self.target.is_none_or(|(s, _)| u32::from(s) == h.system_id)
    }

    /// The speed along the vehicle's heading, m/s, signed (reversing is
    /// negative): LOCAL_POSITION_NED's velocity on ATTITUDE's yaw; without
    /// them, VFR_HUD's ground speed (a magnitude).
    pub fn forward_speed(&self) -> Option<f64> {
        match (self.velocity, self.yaw) {
            (Some((vn, ve)), Some(yaw)) => Some(vn * yaw.cos() + ve * yaw.sin()),
            _ => self.speed.map(|(s, _)| s),
        }
    }

    /// When, by the vehicle's clock (s since its boot), the latest velocity was measured.
    pub fn velocity_time(&self) -> Option<f64> {
        self.velocity_time
    }

    /// The autopilot's latest COMMAND_ACK for `cmd` after time `since`.
    pub fn ack(&self, cmd: MavCmd, since: f64) -> Option<MavResult> {
        self.acks
            .iter()
            .find(|(c, _, t)| *c == cmd && *t >= since)
            .map(|(_, r, _)| *r)
    }

    /// The autopilot's latest words, oldest first, `; `-joined ("" if none).
    pub fn texts(&self) -> String {
        self.texts.iter().cloned().collect::<Vec<_>>().join("; ")
    }

    /// True when every CS has a reading since the last `take`.
    pub fn all_fresh(&self) -> bool {
        self.fresh.iter().all(|&f| f)
    }

    /// Seconds since the last reading of the CS silent longest, among those
    /// heard at all (0 if none was): a CS not heard yet is still starting, as
    /// after `set_ranges` or while the requested message rate takes effect.
    pub fn silent_for(&self, now: f64) -> f64 {
        self.values
            .iter()
            .flatten()
            .map(|&(_, t)| now - t)
            .fold(0.0, f64::max)
    }

    /// True when every CS has had a reading.
    pub fn complete(&self) -> bool {
        self.values.iter().all(Option::is_some)
    }

    /// The latest ranges (m; a CS never heard reads `unknown`), marking them taken.
    pub fn take(&mut self, unknown: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.values.iter().map(|v| v.map_or(unknown, |(r, _)| r)));
        self.fresh.iter_mut().for_each(|f| *f = false);
    }

    /// The pose in the frame every link's odometry uses: from where the
    /// vehicle was at the first call, x ahead, y to the left, theta counter-
    /// clockwise (NED's yaw is clockwise). None until position and yaw come.
    pub fn pose(&mut self) -> Option<Pose> {
        let ((n, e), yaw) = (self.north_east?, self.yaw?);
        let (n0, e0, yaw0) = *self.origin.get_or_insert((n, e, yaw));
        let (dn, de) = (n - n0, e - e0);
        let (c, s) = (yaw0.cos(), yaw0.sin());
        // Rotate into the start heading: ahead = along yaw0, right = east-ish.
        let ahead = c * dn + s * de;
        let right = -s * dn + c * de;
        let th = -(yaw - yaw0);
        Some(Pose {
            x: ahead,
            y: -right,
            theta: th.sin().atan2(th.cos()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::common::*;

    fn h(system_id: u32, component_id: u8) -> MavHeader {
        MavHeader {
            system_id,
            component_id,
            sequence: 0,
        }
    }

    fn hb(mavtype: MavType, autopilot: MavAutopilot) -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype,
            autopilot,
            ..Default::default()
        })
    }

    fn ds(id: u8, orientation: MavSensorOrientation, cm: u16) -> MavMessage {
        MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
            id,
            orientation,
            current_distance: cm,
            min_distance: 10,
            max_distance: 500,
            ..Default::default()
        })
    }

    #[test]
    fn the_vehicle_is_the_autopilot_that_heartbeats_not_a_gcs() {
        let mut v = Vehicle::new(Ranges::Distance(vec![]), None);
        v.on_message(
            &h(255, 190),
            &hb(MavType::MAV_TYPE_GCS, MavAutopilot::MAV_AUTOPILOT_INVALID),
            0.0,
        );
        assert_eq!(v.target, None);
        v.on_message(
            &h(1, 1),
            &hb(
                MavType::MAV_TYPE_GROUND_ROVER,
                MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            ),
            1.0,
        );
        assert_eq!(v.target, Some((1, 1)));
        assert_eq!(v.heartbeat_age(4.5), Some(3.5));
    }

    #[test]
    fn distance_sensors_fill_their_own_cs_in_metres_and_freshness_is_tracked() {
        let keys = vec![
            RangeKey {
                id: 0,
                orientation: 6,
            },
            RangeKey {
                id: 1,
                orientation: 0,
            },
        ];
        let mut v = Vehicle::new(Ranges::Distance(keys), None);
        v.on_message(
            &h(1, 1),
            &ds(1, MavSensorOrientation::MAV_SENSOR_ROTATION_NONE, 150),
            0.0,
        );
        v.on_message(
            &h(1, 1),
            &ds(9, MavSensorOrientation::MAV_SENSOR_ROTATION_NONE, 20),
            0.0,
        );
        assert!(!v.all_fresh() && !v.complete());
        v.on_message(
            &h(1, 1),
            &ds(0, MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_270, 900),
            0.0,
        );
        assert!(v.all_fresh());
        let mut out = vec![];
        v.take(9.0, &mut out);
        assert_eq!(out, [5.0, 1.5], "clamped to max_distance; cm to m");
        assert!(!v.all_fresh() && v.complete());
        assert_eq!(v.silent_for(2.5), 2.5);
    }

    #[test]
    fn a_cs_not_heard_yet_is_not_silent() {
        let key = |id| RangeKey { id, orientation: 0 };
        let mut v = Vehicle::new(Ranges::Distance(vec![key(0), key(1)]), None);
        assert_eq!(
            v.silent_for(100.0),
            0.0,
            "nothing heard: starting, not lost"
        );
        v.on_message(
            &h(1, 1),
            &ds(0, MavSensorOrientation::MAV_SENSOR_ROTATION_NONE, 150),
            1.0,
        );
        assert_eq!(v.silent_for(1.25), 0.25, "the unheard CS adds nothing");
        v.set_ranges(Ranges::Distance(vec![key(0), key(1), key(2)]));
        assert_eq!(
            v.silent_for(9.0),
            0.0,
            "new CSs after discovery start afresh"
        );
    }

    #[test]
    fn obstacle_distance_sectors_bin_to_the_nearest() {
        let mut v = Vehicle::new(Ranges::Obstacle(4), None);
        let mut d = [u16::MAX; 72];
        d[0] = 300; // 0 degrees
        d[1] = 120; // 5 degrees: same bin, nearer
        d[18] = 501; // 90 degrees: beyond max, nothing there
        d[40] = 80; // 200 degrees
        v.on_message(
            &h(1, 1),
            &MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
                distances: d,
                increment: 5,
                min_distance: 10,
                max_distance: 500,
                ..Default::default()
            }),
            0.0,
        );
        let mut out = vec![];
        v.take(7.0, &mut out);
        assert_eq!(out, [1.2, 5.0, 0.8, 7.0]);
    }

    #[test]
    fn the_pose_starts_at_the_origin_facing_x_and_left_is_positive_y() {
        let mut v = Vehicle::new(Ranges::Distance(vec![]), None);
        let at = |n: f32, e: f32, yaw: f32| {
            [
                MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                    x: n,
                    y: e,
                    ..Default::default()
                }),
                MavMessage::ATTITUDE(ATTITUDE_DATA {
                    yaw,
                    ..Default::default()
                }),
            ]
        };
        // Facing east (yaw 90 degrees) at (10, 20).
        for m in at(10.0, 20.0, std::f32::consts::FRAC_PI_2) {
            v.on_message(&h(1, 1), &m, 0.0);
        }
        let p = v.pose().unwrap();
        assert!(p.x.abs() < 1e-9 && p.y.abs() < 1e-9 && p.theta.abs() < 1e-9);
        // One metre north is one metre to the robot's left; turned to face north.
        for m in at(11.0, 20.0, 0.0) {
            v.on_message(&h(1, 1), &m, 0.1);
        }
        let p = v.pose().unwrap();
        assert!(p.x.abs() < 1e-6 && (p.y - 1.0).abs() < 1e-6, "{p:?}");
        assert!(
            (p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "a left turn is positive: {p:?}"
        );
    }

    #[test]
    fn mode_arming_acks_and_words_from_the_autopilot_only() {
        let mut v = Vehicle::new(Ranges::Distance(vec![]), None);
        let mut hb = HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_GROUND_ROVER,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            custom_mode: 15,
            base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
            ..Default::default()
        };
        v.on_message(&h(1, 1), &MavMessage::HEARTBEAT(hb.clone()), 1.0);
        assert_eq!((v.custom_mode, v.armed), (Some(15), Some(true)));
        hb.base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
        hb.custom_mode = 4;
        v.on_message(&h(1, 1), &MavMessage::HEARTBEAT(hb), 2.0);
        assert_eq!(
            (v.custom_mode, v.armed, v.heartbeat_at()),
            (Some(4), Some(false), Some(2.0))
        );
        let ack = |result| {
            MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                result,
            })
        };
        v.on_message(&h(1, 1), &ack(MavResult::MAV_RESULT_FAILED), 3.0);
        v.on_message(&h(7, 1), &ack(MavResult::MAV_RESULT_ACCEPTED), 3.5);
        assert_eq!(
            v.ack(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 2.5),
            Some(MavResult::MAV_RESULT_FAILED),
            "another system's ack is not the vehicle's"
        );
        assert_eq!(
            v.ack(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 3.1),
            None,
            "older than asked"
        );
        let text = |t: &[u8]| {
            let mut d = [0u8; 50];
            d[..t.len()].copy_from_slice(t);
            MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                text: d.into(),
                ..Default::default()
            })
        };
        for k in 0..6u8 {
            v.on_message(&h(1, 1), &text(&[b'a' + k]), 4.0);
        }
        assert_eq!(v.texts(), "c; d; e; f", "the latest four, oldest first");
    }

    #[test]
    fn the_forward_speed_is_signed_along_the_heading() {
        let mut v = Vehicle::new(Ranges::Distance(vec![]), None);
        // Facing east (yaw 90 degrees), moving west at 0.3 m/s: reversing.
        for m in [
            MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                time_boot_ms: 1500,
                vy: -0.3,
                ..Default::default()
            }),
            MavMessage::ATTITUDE(ATTITUDE_DATA {
                yaw: std::f32::consts::FRAC_PI_2,
                ..Default::default()
            }),
        ] {
            v.on_message(&h(1, 1), &m, 0.0);
        }
        assert!((v.forward_speed().unwrap() + 0.3).abs() < 1e-6);
        assert_eq!(v.velocity_time(), Some(1.5));
    }

    #[test]
    fn range_keys_parse() {
        assert_eq!(
            "3:0".parse(),
            Ok(RangeKey {
                id: 3,
                orientation: 0
            })
        );
        assert!(
            "3".parse::<RangeKey>()
                .unwrap_err()
                .contains("ID:ORIENTATION")
        );
        assert!(
            "3:x"
                .parse::<RangeKey>()
                .unwrap_err()
                .contains("not 0 to 255")
        );
    }
}
