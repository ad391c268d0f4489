//! The whole network on scripted frames: peak shift away from punished turns
//! (Fig 4, eqs 7 and 9), toward rewarded ones (Fig 5, eq 11), evaluation mode.

mod common;
use common::*;
use operant_core::{Controller, Drive, Params, SensorLayout, Wheels};

fn khepera(params: Params) -> Controller {
    Controller::new(params, SensorLayout::khepera(), Wheels::khepera()).unwrap()
}

/// Collide `times` times with `pattern` while the map's desired node is `node`.
fn punish(c: &mut Controller, pattern: [f64; 8], node: usize, times: usize) {
    let angle = c.target_angle_for_node(node);
    for _ in 0..times {
        for _ in 0..5 {
            c.step(&khepera_frame(pattern, false, angle)).unwrap();
        }
        c.step(&khepera_frame(pattern, true, angle)).unwrap();
        assert!(c.diagnostics().collision_ucs);
        for _ in 0..3 {
            c.step(&khepera_frame(CLEAR, false, 0.0)).unwrap();
        }
    }
}

fn khepera_frame(prox: [f64; 8], collision: bool, angle: f64) -> operant_core::SensorFrame {
    common::khepera(prox, DARK, collision, angle)
}

fn settle(c: &mut Controller, pattern: [f64; 8]) -> operant_core::MotorCommand {
    let mut cmd = Default::default();
    for _ in 0..10 {
        cmd = c.step(&khepera_frame(pattern, false, 0.0)).unwrap();
    }
    cmd
}

#[test]
fn untrained_robot_goes_straight_past_an_obstacle() {
    let mut c = khepera(Params::default());
    let cmd = settle(&mut c, RIGHT);
    assert_eq!(cmd.omega, 0.0);
    assert!(cmd.fear < 0.0, "no drive without learning: {}", cmd.fear);
    assert_eq!(cmd.wheel_left, cmd.wheel_right);
}

#[test]
fn eq7_punished_right_turn_shifts_the_peak_left_fig4() {
    let mut c = khepera(Params::default());
    let right_turn = 1; // of 7 nodes: clockwise
    punish(&mut c, RIGHT, right_turn, 8);
    c.set_learning(false);
    let cmd = settle(&mut c, RIGHT);
    assert!(
        cmd.fear > 0.0,
        "the CSs alone now fire the fear drive (eq 2)"
    );
    assert_eq!(c.diagnostics().winner_drive, Some(Drive::Fear));
    assert!(
        cmd.omega > 0.0,
        "turns left, away from the obstacle: omega = {}",
        cmd.omega
    );
    assert!(cmd.wheel_right > cmd.wheel_left);
    // With the obstacle gone and the STM trace faded, straight on again.
    settle(&mut c, CLEAR);
    settle(&mut c, CLEAR);
    assert_eq!(settle(&mut c, CLEAR).omega, 0.0);
}

#[test]
fn eq7_punished_left_turn_shifts_the_peak_right() {
    let mut c = khepera(Params::default());
    punish(&mut c, LEFT, 5, 8);
    c.set_learning(false);
    assert!(settle(&mut c, LEFT).omega < 0.0);
}

#[test]
fn literal_params_learn_on_every_firing_and_still_bound_weights() {
    let mut c = khepera(Params::literal());
    punish(&mut c, RIGHT, 2, 8);
    let zm = &c.state().zm_fear;
    assert!(zm.iter().any(|&z| z < 0.0));
    assert!(zm.iter().all(|&z| (-1.0..=0.0).contains(&z)));
}

/// Rewarded ten times for turning on `node` as the light appears at the
/// left (darkness, then light: a rise), then shown that light with
/// learning off; the command after ten such steps.
fn reward_turn_then_show_light(c: &mut Controller, node: usize) -> operant_core::MotorCommand {
    let angle = c.target_angle_for_node(node);
    for _ in 0..10 {
        for _ in 0..3 {
            c.step(&common::khepera(CLEAR, DARK, false, angle)).unwrap();
        }
        c.step(&common::khepera(CLEAR, LIGHT_LEFT, false, angle))
            .unwrap();
        assert!(c.diagnostics().reward);
        assert_eq!(c.diagnostics().winner_drive, Some(Drive::Pleasure));
    }
    c.set_learning(false);
    let mut cmd = Default::default();
    for _ in 0..10 {
        cmd = c
            .step(&common::khepera(CLEAR, LIGHT_LEFT, false, 0.0))
            .unwrap();
        assert_eq!(c.diagnostics().winner_drive, Some(Drive::Pleasure));
    }
    cmd
}

#[test]
fn eq11_rewarded_left_turn_toward_light_fig5() {
    let mut c = khepera(Params::default());
    let cmd = reward_turn_then_show_light(&mut c, 5);
    assert!(
        c.state()
            .zm_pleasure
            .iter()
            .all(|&z| (0.0..=1.0).contains(&z))
    );
    assert!(cmd.pleasure > 0.0);
    assert!(cmd.omega > 0.0, "turns toward the light: {}", cmd.omega);
}

/// Rewarded for the hardest left turn with the light at the left, then
/// shown that light with learning off.
fn approach_after_reward(params: Params) -> operant_core::MotorCommand {
    let mut c = khepera(params);
    let hard_left = c.params().nodes - 1;
    reward_turn_then_show_light(&mut c, hard_left)
}

/// In approach eq 9's excitatory Gaussian is eq 8's, as printed (Fig 5): the
/// learned light weights pick the turn; `sigma_desired`'s narrow Gaussian,
/// for avoidance, would hold the robot nearer its course (seen at
/// `conditioned_gain` 1, where the two components of eq 9 are comparable).
#[test]
fn approach_turns_as_learned_under_eq8s_gaussian_fig5() {
    let base = Params {
        conditioned_gain: 1.0,
        ..Params::default()
    };
    let printed = approach_after_reward(base.clone());
    let narrow = approach_after_reward(Params {
        desired_in_approach: true,
        ..base
    });
    let geometry = *khepera(Params::default()).geometry();
    let hardest = geometry.eq10_angular_velocity(Params::default().nodes - 1);
    assert_eq!(printed.omega, hardest, "{printed:?}");
    assert!(narrow.omega < printed.omega, "{narrow:?}");
}

/// With `reward_floor`, the reward UCS is a rise of light where there is
/// light: a rise within the dark, sensor noise, is none; with 0 it is one.
#[test]
fn a_rise_of_light_in_the_dark_is_no_reward_above_the_floor_it_is() {
    let dim = |level: f64| -> [f64; 8] { [500.0 - level; 8] };
    for (floor, rewarded) in [(0.1, false), (0.0, true)] {
        let mut c = khepera(Params {
            reward_floor: floor,
            ..Params::default()
        });
        // Eq 1 over the 8 light CSs (A = 1): sum I = 8 * 3/500 -> 8 * 6/500, so
        // the STM sum goes 0.046 -> 0.088: a rise of 0.042 (> 0.02), below 0.1.
        c.step(&common::khepera(CLEAR, dim(3.0), false, 0.0))
            .unwrap();
        c.step(&common::khepera(CLEAR, dim(6.0), false, 0.0))
            .unwrap();
        assert_eq!(c.diagnostics().reward, rewarded, "floor {floor}");
    }
    let mut c = khepera(Params {
        reward_floor: 0.1,
        ..Params::default()
    });
    c.step(&common::khepera(CLEAR, DARK, false, 0.0)).unwrap();
    c.step(&common::khepera(CLEAR, LIGHT_LEFT, false, 0.0))
        .unwrap();
    assert!(c.diagnostics().reward, "a lamp coming into view is one");
}

#[test]
fn evaluation_mode_leaves_weights_untouched() {
    let mut c = khepera(Params::default());
    punish(&mut c, RIGHT, 1, 3);
    let before = c.state().clone();
    c.set_learning(false);
    punish(&mut c, LEFT, 5, 3);
    let after = c.state();
    assert_eq!(before.zm_fear, after.zm_fear);
    assert_eq!(before.z_fear, after.z_fear);
    assert_eq!(before.zm_pleasure, after.zm_pleasure);
    c.set_learning(true);
    punish(&mut c, LEFT, 5, 1);
    assert_ne!(before.zm_fear, c.state().zm_fear);
}

#[test]
fn one_learning_step_per_collision_event() {
    let mut c = khepera(Params::default());
    for _ in 0..5 {
        c.step(&khepera_frame(RIGHT, false, 0.0)).unwrap();
    }
    let mut ucs = 0;
    for _ in 0..10 {
        c.step(&khepera_frame(RIGHT, true, 0.0)).unwrap();
        ucs += c.diagnostics().collision_ucs as usize;
    }
    assert_eq!(ucs, 1, "a robot stuck in contact is one collision");
    let mut c = khepera(Params {
        ucs_onset_only: false,
        ..Params::default()
    });
    let mut ucs = 0;
    for _ in 0..10 {
        c.step(&khepera_frame(RIGHT, true, 0.0)).unwrap();
        ucs += c.diagnostics().collision_ucs as usize;
    }
    assert_eq!(ucs, 10, "the literal UCS fires on every step in contact");
}

#[test]
fn target_angle_steers_through_the_map_section5() {
    let mut c = khepera(Params::default());
    for k in 0..7 {
        let cmd = c
            .step(&khepera_frame(CLEAR, false, c.target_angle_for_node(k)))
            .unwrap();
        assert_eq!(cmd.winner as usize, k);
        assert_eq!(cmd.omega, c.geometry().eq10_angular_velocity(k));
    }
    // A target to the left (eq 6 through `target_gain`) turns left.
    let left = c.step(&khepera_frame(CLEAR, false, 1.2)).unwrap();
    assert!(left.omega > 0.0);
}

#[test]
fn bad_frames_are_typed_errors_and_change_nothing() {
    use operant_core::Error;
    let mut c = khepera(Params::default());
    let ok = khepera_frame(RIGHT, false, 0.0);
    c.step(&ok).unwrap();
    let before = c.state().clone();
    let mut f = ok.clone();
    f.proximity.pop();
    assert_eq!(
        c.step(&f),
        Err(Error::Length {
            field: "proximity",
            expected: 8,
            got: 7
        })
    );
    let mut f = ok.clone();
    f.light[3] = f64::NAN;
    assert!(matches!(
        c.step(&f),
        Err(Error::NonFinite {
            field: "light",
            index: 3,
            ..
        })
    ));
    let mut f = ok.clone();
    f.target_angle = f64::INFINITY;
    assert!(matches!(
        c.step(&f),
        Err(Error::NonFinite {
            field: "target_angle",
            ..
        })
    ));
    assert_eq!(&before, c.state());
    let msg = Error::Length {
        field: "proximity",
        expected: 8,
        got: 7,
    }
    .to_string();
    assert!(
        msg.contains("proximity") && msg.contains('8') && msg.contains('7'),
        "{msg}"
    );
}

#[test]
fn bad_params_and_layouts_are_refused() {
    use operant_core::{Error, Polarity};
    let bad = Params {
        m: 1.5,
        ..Params::default()
    };
    assert!(matches!(
        Controller::new(bad, SensorLayout::khepera(), Wheels::khepera()),
        Err(Error::Param { name: "m", .. })
    ));
    let bad = Params {
        sigma: f64::NAN,
        ..Params::default()
    };
    assert!(bad.validate().is_err());
    for bad in [
        Params {
            sigma_desired: -1.0,
            ..Params::default()
        },
        Params {
            conditioned_gain: 0.0,
            ..Params::default()
        },
    ] {
        assert!(bad.validate().is_err());
    }
    let layout = SensorLayout {
        proximity: vec![Polarity::Range { max: 0.0 }],
        light: vec![],
    };
    assert!(matches!(
        Controller::new(Params::default(), layout, Wheels::khepera()),
        Err(Error::Layout(_))
    ));
    let empty = SensorLayout {
        proximity: vec![],
        light: vec![],
    };
    assert!(Controller::new(Params::default(), empty, Wheels::khepera()).is_err());
}

#[test]
fn same_inputs_give_bit_identical_runs() {
    let run = || {
        let mut c = khepera(Params::default());
        let mut g = Xorshift(7);
        (0..3000)
            .map(|t| c.step(&g.khepera_frame(t)).unwrap())
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(), run());
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.omega.to_bits() == y.omega.to_bits()
                && x.fear.to_bits() == y.fear.to_bits()
                && x.winner == y.winner)
    );
}

/// Eq 9 as printed (one wide Gaussian, the conditioned part at gain 1) with
/// the trace in the map too: the setting before the defaults wandered.
fn printed_eq9() -> Params {
    Params {
        sigma_desired: 0.0,
        conditioned_gain: 1.0,
        escape: false,
        trace_role: operant_core::TraceRole::All,
        ..Params::default()
    }
}

/// `pattern` scaled by `k`.
fn scaled(pattern: [f64; 8], k: f64) -> [f64; 8] {
    pattern.map(|v| v * k)
}

#[test]
fn eq9_narrow_desired_gaussian_keeps_straight_on_a_faint_fear_and_turns_on_a_near_one() {
    // (fear, omega) for the obstacle at a tenth of its strength and at full.
    let responses = |params: Params| {
        let mut c = khepera(params);
        punish(&mut c, RIGHT, 1, 8);
        c.set_learning(false);
        let faint = settle(&mut c, scaled(RIGHT, 0.1));
        let near = settle(&mut c, RIGHT);
        ((faint.fear, faint.omega), (near.fear, near.omega))
    };
    // The defaults: eq 9's excitatory Gaussian narrow (sigma_desired 2), its
    // conditioned part at gain 15.
    let ((fear, faint), (_, near)) = responses(Params::default());
    assert!(fear > 0.0, "the faint obstacle fires fear: {fear}");
    assert_eq!(
        faint, 0.0,
        "but the excitatory Gaussian keeps the robot straight"
    );
    assert!(near > 0.0, "the near one turns it left, away: {near}");
    // The printed eq 9, one flat Gaussian at gain 1: the faint fear turns too.
    let ((fear, faint), _) = responses(printed_eq9());
    assert!(fear > 0.0 && faint > 0.0, "{fear} {faint}");
}

#[test]
fn sigma_desired_at_sigma_and_unit_gain_are_eq9_as_printed() {
    let run = |params: Params| {
        let mut c = khepera(params);
        let mut g = Xorshift(11);
        (0..3000)
            .map(|t| c.step(&g.khepera_frame(t)).unwrap())
            .map(|m| (m.omega.to_bits(), m.fear.to_bits(), m.winner))
            .collect::<Vec<_>>()
    };
    let printed = printed_eq9();
    let same = Params {
        sigma_desired: printed.sigma,
        ..printed.clone()
    };
    assert_eq!(run(printed.clone()), run(same));
    let other = Params {
        conditioned_gain: 0.01,
        ..printed.clone()
    };
    assert_ne!(run(printed), run(other), "the gain reaches eq 9");
}

/// A robot that collided once each with an obstacle on its right while going
/// straight and turning right, now touching it again with learning off.
fn touching_after_training(params: Params) -> (operant_core::MotorCommand, Controller) {
    let mut c = khepera(params);
    for node in [1, 2, 3] {
        punish(&mut c, RIGHT, node, 1);
    }
    c.set_learning(false);
    settle(&mut c, CLEAR);
    let cmd = c.step(&khepera_frame(RIGHT, true, 0.0)).unwrap();
    (cmd, c)
}

#[test]
fn escape_at_a_collision_the_trained_robot_turns_hard_away_section5() {
    let (cmd, c) = touching_after_training(Params::default());
    assert_eq!(c.diagnostics().winner_drive, Some(Drive::Fear));
    // The least-inhibited node is the hardest left turn: "wide and fast turns".
    let nodes = c.params().nodes;
    assert_eq!(cmd.winner as usize, nodes - 1, "{cmd:?}");
    assert_eq!(cmd.omega, c.geometry().eq10_angular_velocity(nodes - 1));
    // Without it, eq 9's argmax under the narrow excitatory Gaussian turns less.
    let (printed, _) = touching_after_training(Params {
        escape: false,
        ..Params::default()
    });
    assert!(
        printed.omega < cmd.omega,
        "{} vs {}",
        printed.omega,
        cmd.omega
    );
}

#[test]
fn escape_leaves_an_untrained_robot_pushing_on_fig11_first_trial() {
    let mut c = khepera(Params::default());
    c.set_learning(false);
    let cmd = c.step(&khepera_frame(RIGHT, true, 0.0)).unwrap();
    assert_eq!(c.diagnostics().winner_drive, Some(Drive::Fear));
    assert_eq!(cmd.omega, 0.0, "nothing learned: straight on, stuck");
}

/// A Khepera whose fear map was taught by hand: CS `cs` inhibits each node
/// `j` by `inhibition[j]` (eq 7's weights, learning off from here).
fn taught(params: Params, cs: usize, inhibition: [f64; 7]) -> Controller {
    let (layout, wheels) = (SensorLayout::khepera(), Wheels::khepera());
    let mut state = operant_core::State::new(&params, layout.len());
    for (j, &z) in inhibition.iter().enumerate() {
        state.zm_fear[(j, cs)] = z;
    }
    state.z_fear[cs] = 1.0;
    let mut c = Controller::from_state(params, layout, wheels, state).unwrap();
    c.set_learning(false);
    c
}

/// Only CS 4 (right front) sees something: a wall at the right front.
const WALL: [f64; 8] = [0.0, 0.0, 0.0, 0.0, 900.0, 0.0, 0.0, 0.0];

#[test]
fn a_lasting_contact_never_repeats_an_escape_that_failed_fig11_no_wedge() {
    // Both ends of the map nearly tied (the boundary effect of eq 7's
    // credit), the left side less inhibited overall (Fig 12's contrast).
    let inhibition = [-0.10, -0.30, -0.35, -0.40, -0.20, -0.15, -0.11];
    let mut c = taught(Params::default(), 4, inhibition);
    settle(&mut c, WALL);
    let nodes = c.params().nodes;
    let mut seen = Vec::new();
    for _ in 0..6 {
        let cmd = c.step(&khepera_frame(WALL, true, 0.0)).unwrap();
        let backing = cmd.wheel_left + cmd.wheel_right < 0.0;
        seen.push((cmd.winner as usize, backing));
    }
    // The left side first (least summed inhibition), though node 0 alone
    // is the least inhibited; its nodes in order, each forward then backing.
    assert_eq!(
        seen,
        [
            (6, false),
            (6, true),
            (5, false),
            (5, true),
            (4, false),
            (4, true)
        ],
        "{seen:?}"
    );
    // Then the right side's, least inhibited first.
    let cmd = c.step(&khepera_frame(WALL, true, 0.0)).unwrap();
    assert_eq!(cmd.winner, 0);
    assert!(cmd.winner as usize != nodes / 2);
    // A free step ends the contact: the next one starts over.
    c.step(&khepera_frame(WALL, false, 0.0)).unwrap();
    let cmd = c.step(&khepera_frame(WALL, true, 0.0)).unwrap();
    assert_eq!(
        (cmd.winner, cmd.wheel_left + cmd.wheel_right < 0.0),
        (6, false)
    );
}

#[test]
fn the_escape_as_it_was_repeats_one_command_against_a_lasting_contact() {
    // The mechanism the diagnosis found (docs/findings.md): the same frame,
    // the same command, for as long as the contact lasts.
    let inhibition = [-0.10, -0.30, -0.35, -0.40, -0.20, -0.15, -0.11];
    let mut c = taught(
        Params {
            escape_persist: false,
            ..Params::default()
        },
        4,
        inhibition,
    );
    settle(&mut c, WALL);
    let first = c.step(&khepera_frame(WALL, true, 0.0)).unwrap();
    assert_eq!(first.winner, 0, "the least-inhibited node alone");
    for _ in 0..5 {
        let cmd = c.step(&khepera_frame(WALL, true, 0.0)).unwrap();
        assert_eq!(
            (cmd.winner, cmd.wheel_left),
            (first.winner, first.wheel_left)
        );
    }
}

#[test]
fn side_hysteresis_keeps_a_robot_facing_a_wall_turning_one_way() {
    // A wall straight ahead seen by the two front CSs, each leaning a little
    // its own way (Fig 12): which end of the map is least inhibited follows
    // the sensor noise, and eq 10 flips between them; with the head start
    // the robot keeps the side it took.
    let ahead = [0.0, 0.0, 600.0, 600.0, 0.0, 0.0, 0.0, 0.0];
    let run = |h: f64| {
        let params = Params {
            side_hysteresis: h,
            ..Params::default()
        };
        let (layout, wheels) = (SensorLayout::khepera(), Wheels::khepera());
        let mut state = operant_core::State::new(&params, layout.len());
        let lean = [-0.20, -0.5, -0.7, -0.8, -0.7, -0.5, -0.25];
        for (cs, flip) in [(2, false), (3, true)] {
            for j in 0..7 {
                state.zm_fear[(j, cs)] = lean[if flip { 6 - j } else { j }];
            }
            state.z_fear[cs] = 1.0;
        }
        let mut c = Controller::from_state(params, layout, wheels, state).unwrap();
        c.set_learning(false);
        let mut noise = common::Xorshift(7);
        let mut sides = Vec::new();
        for _ in 0..40 {
            let mut p = ahead;
            p[2] += 60.0 * (noise.next_f64() - 0.5);
            p[3] += 60.0 * (noise.next_f64() - 0.5);
            let cmd = c.step(&khepera_frame(p, false, 0.0)).unwrap();
            sides.push(cmd.omega.signum());
        }
        sides.windows(2).filter(|w| w[0] != w[1]).count()
    };
    let (flat, held) = (run(0.0), run(0.2));
    assert!(flat >= 5, "eq 10 alone flips on noise: {flat}");
    assert_eq!(held, 0, "with the head start: {held} flips");
}

#[test]
fn learning_off_leaves_everything_learning_owns() {
    // Train a little, then evaluate with collisions: the weights of both
    // drives, both maps, and `a_adapt`'s trace and level stay bit for bit.
    let mut c = khepera(Params::default());
    punish(&mut c, RIGHT, 1, 3);
    let before = c.state().clone();
    c.set_learning(false);
    for t in 0..200 {
        let prox = if t % 7 == 0 { RIGHT } else { LEFT };
        c.step(&khepera_frame(prox, t % 5 == 0, 0.3)).unwrap();
    }
    let after = c.state();
    assert_eq!(after.z_fear, before.z_fear);
    assert_eq!(after.z_pleasure, before.z_pleasure);
    assert_eq!(after.zm_fear, before.zm_fear);
    assert_eq!(after.zm_pleasure, before.zm_pleasure);
    assert_eq!(
        (
            after.lead.to_bits(),
            after.lead_level.to_bits(),
            after.lead_count
        ),
        (
            before.lead.to_bits(),
            before.lead_level.to_bits(),
            before.lead_count
        )
    );
}
