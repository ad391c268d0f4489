//! Forward speed and turn rate to the MAVLink messages that carry them to a
//! rover (docs/protocols.md section 3). Our angular velocity is counter-clockwise
//! positive (the paper's, seen from above); MAVLink's body frame is
//! forward-right-down, so its yaw rate is clockwise positive: yaw_rate = -omega.

use mavlink::dialects::common::{
    AttitudeTargetTypemask, MANUAL_CONTROL_DATA, MavFrame, MavMessage, PositionTargetTypemask,
    RC_CHANNELS_OVERRIDE_DATA, SET_ATTITUDE_TARGET_DATA, SET_POSITION_TARGET_LOCAL_NED_DATA,
};

/// SET_POSITION_TARGET_LOCAL_NED's type_mask for vx and yaw_rate only: 0x05E7.
pub const VX_YAW_RATE_MASK: u16 = 0x05E7;

/// Which message carries the command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setpoint {
    /// SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_BODY_NED, type_mask 0x05E7 (the default).
    LocalNed,
    /// SET_ATTITUDE_TARGET: thrust = v / max speed, body_yaw_rate.
    Attitude,
    /// MANUAL_CONTROL: x = throttle, r = yaw, each -1000..1000 of the limits.
    Manual,
    /// RC_CHANNELS_OVERRIDE: channel 1 steering, channel 3 throttle, PWM.
    RcOverride {
        /// PWM at full reverse and full left.
        min: u16,
        /// PWM at rest.
        trim: u16,
        /// PWM at full forward and full right.
        max: u16,
    },
}

/// The rover's limits, for the normalised forms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest forward speed, m/s.
    pub speed: f64,
    /// Largest turn rate, rad/s.
    pub turn: f64,
}

/// Who the command is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Target {
    /// Vehicle system id.
    pub system: u8,
    /// Vehicle component id.
    pub component: u8,
}

fn norm(v: f64, max: f64) -> f64 {
    if v.is_finite() && max > 0.0 {
        (v / max).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

impl Setpoint {
    /// The message for forward speed `v` (m/s) and angular velocity `omega`
    /// (rad/s, counter-clockwise positive) at `time_boot_ms`.
    pub fn message(
        &self,
        v: f64,
        omega: f64,
        lim: Limits,
        t: Target,
        time_boot_ms: u32,
    ) -> MavMessage {
        let v = norm(v, lim.speed) * lim.speed;
        let yaw_rate = -norm(omega, lim.turn) * lim.turn;
        match *self {
            Setpoint::LocalNed => {
                MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
                    time_boot_ms,
                    target_system: t.system,
                    target_component: t.component,
                    // Frame 8, as ArduPilot Rover takes it (docs/protocols.md); MAVLink
                    // lists BODY_FRD (12), same axes, as its successor.
                    #[allow(deprecated)]
                    coordinate_frame: MavFrame::MAV_FRAME_BODY_NED,
                    type_mask: PositionTargetTypemask::from_bits_truncate(VX_YAW_RATE_MASK),
                    vx: v as f32,
                    yaw_rate: yaw_rate as f32,
                    ..Default::default()
                })
            }
            Setpoint::Attitude => MavMessage::SET_ATTITUDE_TARGET(SET_ATTITUDE_TARGET_DATA {
                time_boot_ms,
                target_system: t.system,
                target_component: t.component,
                // Ignore roll and pitch rates and the attitude: yaw rate and thrust only.
                type_mask: AttitudeTargetTypemask::ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE
                    | AttitudeTargetTypemask::ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE
                    | AttitudeTargetTypemask::ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE,
                q: [1.0, 0.0, 0.0, 0.0],
                body_yaw_rate: yaw_rate as f32,
                thrust: norm(v, lim.speed) as f32,
                ..Default::default()
            }),
            Setpoint::Manual => MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
                target: t.system,
                x: (norm(v, lim.speed) * 1000.0).round() as i16,
                y: 0,
                z: 500,
                r: (norm(yaw_rate, lim.turn) * 1000.0).round() as i16,
                buttons: 0,
            }),
            Setpoint::RcOverride { min, trim, max } => {
                let pwm = |x: f64| {
                    let span = if x >= 0.0 {
                        f64::from(max) - f64::from(trim)
                    } else {
                        f64::from(trim) - f64::from(min)
                    };
                    (f64::from(trim) + x * span).round() as u16
                };
                MavMessage::RC_CHANNELS_OVERRIDE(RC_CHANNELS_OVERRIDE_DATA {
                    target_system: t.system,
                    target_component: t.component,
                    chan1_raw: pwm(norm(yaw_rate, lim.turn)),
                    chan3_raw: pwm(norm(v, lim.speed)),
                    // UINT16_MAX: leave the other channels alone.
                    chan2_raw: u16::MAX,
                    chan4_raw: u16::MAX,
                    chan5_raw: u16::MAX,
                    chan6_raw: u16::MAX,
                    chan7_raw: u16::MAX,
                    chan8_raw: u16::MAX,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: Limits = Limits {
        speed: 1.0,
        turn: 2.0,
    };
    const T: Target = Target {
        system: 1,
        component: 1,
    };

    #[test]
    #[allow(deprecated)]
    fn local_ned_carries_vx_and_a_clockwise_yaw_rate_in_the_body_frame() {
        let MavMessage::SET_POSITION_TARGET_LOCAL_NED(d) =
            Setpoint::LocalNed.message(0.5, -0.3, LIM, T, 7)
        else {
            panic!()
        };
        assert_eq!(d.coordinate_frame, MavFrame::MAV_FRAME_BODY_NED);
        assert_eq!(d.type_mask.bits(), 0x05E7);
        assert_eq!(
            (d.vx, d.vy, d.yaw_rate),
            (0.5, 0.0, 0.3),
            "a right turn is a positive yaw rate"
        );
        assert_eq!(
            (d.target_system, d.target_component, d.time_boot_ms),
            (1, 1, 7)
        );
    }

    #[test]
    fn the_limits_clamp_and_nan_is_a_stop() {
        let MavMessage::SET_POSITION_TARGET_LOCAL_NED(d) =
            Setpoint::LocalNed.message(5.0, f64::NAN, LIM, T, 0)
        else {
            panic!()
        };
        assert_eq!((d.vx, d.yaw_rate), (1.0, 0.0));
    }

    #[test]
    fn the_normalised_forms_scale_to_their_ranges() {
        let MavMessage::MANUAL_CONTROL(m) = Setpoint::Manual.message(0.5, 1.0, LIM, T, 0) else {
            panic!()
        };
        assert_eq!((m.x, m.r), (500, -500));
        let rc = Setpoint::RcOverride {
            min: 1000,
            trim: 1500,
            max: 2000,
        };
        let MavMessage::RC_CHANNELS_OVERRIDE(r) = rc.message(-1.0, -2.0, LIM, T, 0) else {
            panic!()
        };
        assert_eq!(
            (r.chan3_raw, r.chan1_raw, r.chan2_raw),
            (1000, 2000, u16::MAX)
        );
        let MavMessage::SET_ATTITUDE_TARGET(a) = Setpoint::Attitude.message(0.25, 0.0, LIM, T, 0)
        else {
            panic!()
        };
        assert_eq!((a.thrust, a.body_yaw_rate), (0.25, 0.0));
    }
}
