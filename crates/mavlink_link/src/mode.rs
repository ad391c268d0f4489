//! The modes the link asks for, in each autopilot's numbers: GUIDED and HOLD
//! on ArduPilot Rover (custom modes 15 and 4), OFFBOARD and AUTO.LOITER on
//! PX4 (custom_mode = sub_mode << 24 | main_mode << 16; docs/protocols.md
//! section 3), and what a heartbeat's custom mode says.

use mavlink::dialects::common::MavAutopilot;

/// A mode the link sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Takes the link's setpoints: ArduPilot's GUIDED, PX4's OFFBOARD.
    Guided,
    /// Stands still: ArduPilot's HOLD, PX4's AUTO.LOITER (its hold).
    Hold,
}

/// ArduPilot Rover's custom modes.
pub mod ardupilot {
    /// HOLD.
    pub const HOLD: u32 = 4;
    /// GUIDED.
    pub const GUIDED: u32 = 15;
}

/// PX4's main and sub modes.
pub mod px4 {
    /// Main mode AUTO.
    pub const AUTO: u8 = 4;
    /// AUTO's sub mode LOITER.
    pub const LOITER: u8 = 3;
    /// Main mode OFFBOARD.
    pub const OFFBOARD: u8 = 6;
}

fn is_px4(a: Option<MavAutopilot>) -> bool {
    a == Some(MavAutopilot::MAV_AUTOPILOT_PX4)
}

impl Mode {
    /// DO_SET_MODE's param2 and param3 (param1 is 1, custom mode).
    pub fn params(self, autopilot: Option<MavAutopilot>) -> [f32; 2] {
        match (self, is_px4(autopilot)) {
            (Mode::Guided, false) => [ardupilot::GUIDED as f32, 0.0],
            (Mode::Hold, false) => [ardupilot::HOLD as f32, 0.0],
            (Mode::Guided, true) => [f32::from(px4::OFFBOARD), 0.0],
            (Mode::Hold, true) => [f32::from(px4::AUTO), f32::from(px4::LOITER)],
        }
    }

    /// True when a heartbeat's custom mode is this mode.
    pub fn is(self, autopilot: Option<MavAutopilot>, custom_mode: u32) -> bool {
        if is_px4(autopilot) {
            let (main, sub) = ((custom_mode >> 16) as u8, (custom_mode >> 24) as u8);
            match self {
                Mode::Guided => main == px4::OFFBOARD,
                Mode::Hold => main == px4::AUTO && sub == px4::LOITER,
            }
        } else {
            custom_mode
                == match self {
                    Mode::Guided => ardupilot::GUIDED,
                    Mode::Hold => ardupilot::HOLD,
                }
        }
    }

    /// The mode's name on this autopilot.
    pub fn name(self, autopilot: Option<MavAutopilot>) -> &'static str {
        match (self, is_px4(autopilot)) {
            (Mode::Guided, false) => "GUIDED",
            (Mode::Hold, false) => "HOLD",
            (Mode::Guided, true) => "OFFBOARD",
            (Mode::Hold, true) => "AUTO.LOITER",
        }
    }
}

/// A heartbeat's custom mode in words, for messages.
pub fn describe(autopilot: Option<MavAutopilot>, custom_mode: u32) -> String {
    if is_px4(autopilot) {
        return format!(
            "PX4 main mode {} sub mode {}",
            (custom_mode >> 16) as u8,
            (custom_mode >> 24) as u8
        );
    }
    let name = match custom_mode {
        0 => "MANUAL",
        1 => "ACRO",
        3 => "STEERING",
        4 => "HOLD",
        5 => "LOITER",
        6 => "FOLLOW",
        7 => "SIMPLE",
        10 => "AUTO",
        11 => "RTL",
        12 => "SMART_RTL",
        15 => "GUIDED",
        16 => "INITIALISING",
        _ => "",
    };
    if name.is_empty() {
        format!("mode {custom_mode}")
    } else {
        format!("{name} ({custom_mode})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ardupilot_and_px4_numbers() {
        let ap = Some(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA);
        let px = Some(MavAutopilot::MAV_AUTOPILOT_PX4);
        assert_eq!(Mode::Guided.params(ap), [15.0, 0.0]);
        assert_eq!(Mode::Hold.params(None), [4.0, 0.0]);
        assert!(Mode::Hold.is(ap, 4) && !Mode::Hold.is(ap, 15));
        assert_eq!(Mode::Guided.params(px), [6.0, 0.0]);
        assert_eq!(Mode::Hold.params(px), [4.0, 3.0]);
        // PX4's heartbeat: sub_mode << 24 | main_mode << 16.
        assert!(Mode::Guided.is(px, 6 << 16));
        assert!(Mode::Hold.is(px, (3 << 24) | (4 << 16)));
        assert!(
            !Mode::Hold.is(px, (4 << 24) | (4 << 16)),
            "AUTO.RTL is not a hold"
        );
        assert_eq!(describe(ap, 0), "MANUAL (0)");
        assert_eq!(describe(ap, 99), "mode 99");
        assert_eq!(Mode::Guided.name(px), "OFFBOARD");
    }
}
