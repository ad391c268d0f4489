//! Every constant of the model in one serde struct, with documented defaults.
//!
//! The paper publishes no parameter values. Each default below says where it
//! comes from: the paper's text, the independent prototype reported in the
//! simulator issue, or our own tuning (the `operant experiment sweep` run).
//! Every departure from the printed equations is an option here, with the
//! paper's literal form still selectable.

use crate::Error;
use serde::{Deserialize, Serialize};

/// Which step teaches the angular-velocity map (eq 7 for fear, eq 11 for pleasure).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum MapLearning {
    /// Only on steps where the drive's UCS is present (a collision onset, a light
    /// reward). The prototype found this necessary: secondary learning smears the map.
    UcsOnly,
    /// On every step the drive wins (f(y) = 1), as eqs 7 and 11 are printed.
    DriveFiring,
}

/// Which node of the angular-velocity map eqs 7 and 11 credit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Credit {
    /// G(t), the peak of the desired Gaussian, as printed.
    Desired,
    /// J(t-1), the node whose command was executing when the UCS arrived.
    Executed,
    /// Both: the learning target is the larger of the two credit profiles.
    Both,
}

/// Where the STM trace of x1 is used (with `stm_trace` > 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum TraceRole {
    /// Everywhere: drives (eq 2), polyvalent cells and the map (eqs 3, 9) and
    /// learning (eqs 5, 7, 11), as the prototype did.
    All,
    /// Learning only (an eligibility trace): eqs 5, 7 and 11 see the trace,
    /// while the drives and the map act on the present x1. A drive then stops
    /// firing as soon as the obstacle is out of view.
    Learning,
}

/// When eq 5's decay L acts on the CS-to-drive weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum DriveDecay {
    /// Every step, as eq 5 is printed: what is learned fades with robot time,
    /// so a robot whose collisions are far apart (a Pioneer in a room) forgets
    /// between them.
    Always,
    /// Only on steps the drive fires (f(y) = 1), a gated learning law:
    /// z <- z + f(y) ((L - 1) z + P x). The weights then depend on what the
    /// drive met, not on how long the robot took to meet it.
    Firing,
}

/// The gated-dipole hunger cycle of section 4.3 (Figs 7-9).
///
/// Food dipole (nonlinear, transmitter depleted by S^2): tonic input
/// `food_tonic`, phasic input `eat_rate` while eating. Hunger dipole (linear):
/// on-channel `hunger_tonic + hunger_need`, off-channel `hunger_tonic +
/// satiety_gain * [-food]+`. Defaults were found by a grid search so that
/// fullness lasts about 150 time units after a small meal and about 250 after a
/// full one (Fig 9), strictly increasing in meal size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(default, deny_unknown_fields)]
pub struct HungerParams {
    /// Tonic arousal of both food-dipole channels.
    /// Dimensionless.
    pub food_tonic: f64,
    /// Phasic input to the food dipole's on-channel while eating.
    /// Dimensionless.
    pub eat_rate: f64,
    /// Transmitter recovery rate of the food dipole (per time unit).
    /// Dimensionless (a rate per dipole time unit).
    pub food_recovery: f64,
    /// Transmitter depletion rate of the food dipole (times S^2).
    /// Dimensionless (a rate per dipole time unit).
    pub food_depletion: f64,
    /// Tonic arousal of both hunger-dipole channels.
    /// Dimensionless.
    pub hunger_tonic: f64,
    /// Constant need added to the hunger on-channel: hunger returns when fullness fades.
    /// Dimensionless.
    pub hunger_need: f64,
    /// Gain from the food dipole's rebound (satiety) to the hunger off-channel.
    /// Dimensionless.
    pub satiety_gain: f64,
    /// Transmitter recovery rate of the hunger dipole.
    /// Dimensionless (a rate per dipole time unit).
    pub hunger_recovery: f64,
    /// Transmitter depletion rate of the hunger dipole (times S).
    /// Dimensionless (a rate per dipole time unit).
    pub hunger_depletion: f64,
    /// Normalised brightness (0..1) of the brightest light CS at which food is present.
    /// Dimensionless.
    pub food_level: f64,
    /// Time units per controller step for the dipoles' Euler integration.
    /// Dimensionless.
    pub dt: f64,
}

impl Default for HungerParams {
    fn default() -> Self {
        Self {
            food_tonic: 0.5,
            eat_rate: 1.0,
            food_recovery: 0.006,
            food_depletion: 0.01,
            hunger_tonic: 0.5,
            hunger_need: 0.05,
            satiety_gain: 4.0,
            hunger_recovery: 0.005,
            hunger_depletion: 0.005,
            food_level: 0.8,
            dt: 1.0,
        }
    }
}

/// All constants of the network (eqs 1-11, sections 4.2 and 4.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// N, nodes in the angular-velocity map (Fig 3). The paper used 11; the
    /// prototype needed few nodes (7) for the map to turn the robot at all.
    /// Dimensionless (a count).
    pub nodes: usize,
    /// sigma of the map's Gaussian (eq 8), in nodes. Prototype: 20, broad
    /// against the node spacing, so that the learned inhibition picks the node.
    /// Dimensionless (node spacings).
    pub sigma: f64,
    /// sigma of eq 9's excitatory component alone (eq 8 centred on the desired
    /// node n_d), in nodes; 0 uses `sigma`, as printed. The default 2 (with
    /// `conditioned_gain` 15): a faint obstacle leaves the robot on its
    /// course and a near one turns it, so the trained robot wanders; with the
    /// printed flat Gaussian any fear picks the least-inhibited node, an outer
    /// one, and it turns in place (Fig 13: 0.11 of a Braitenberg avoider's
    /// cells against 1.05; docs/findings.md).
    /// Dimensionless (node spacings).
    pub sigma_desired: f64,
    /// Use `sigma_desired` also when the pleasure drive wins. Off (the
    /// default): approach uses eq 8's `sigma` as printed, so the learned
    /// light weights (eq 11) alone pick the turn and a robot that has passed
    /// the light turns back to it; the narrow Gaussian is for avoidance, where
    /// a faint obstacle should leave the robot on its course. Measured
    /// (`reproduce`, 5 trials): the mean distance to the moving light (Fig 15)
    /// 0.171 m with it on, 0.096 off (untrained 0.316); multi-drive's steps
    /// near a light 148 on, 265 off; static light reached 20 of 20 either way.
    pub desired_in_approach: bool,
    /// Gain of eq 9's conditioned component (sum_i x2_i zm_ij) against the
    /// excitatory Gaussian's height 1; 1 is eq 9 as printed. Default 15: the
    /// sweep's best for the Khepera and the Pioneer (20 trials each). With A
    /// fixed at 1, Enki's e-puck, whose IR reads a twentieth of full scale
    /// 3 cm out, wanted 20-30; `a_adapt` gives it its own A instead.
    /// Dimensionless.
    pub conditioned_gain: f64,
    /// At a collision (the frame's UCS) with fear winning, the least-inhibited
    /// node of the map wins, whatever the desired one: "the robot makes wide
    /// and fast turns when it gets very close" (section 5). A trained robot
    /// that touches then turns away instead of pushing on (an untrained one,
    /// whose inhibition is flat, still pushes: Fig 11's first trial). Off:
    /// eq 10's argmax of eq 9 as printed. Measured (20 trials, seeds 1-20,
    /// Fig 11's evaluation at 80 training collisions): trials at most 25
    /// collision steps per 500 go from 14 to 17 (Khepera) and 2 to 17 (the
    /// simulator's e-puck), Pioneer 14 either way, Fig 13's coverage
    /// unchanged. Escaping whenever no node is active, not only at contact,
    /// spins the Khepera in place (0.40 of the avoider's cells).
    pub escape: bool,
    /// With `escape`: at a contact the escape reads the fear population's
    /// learned map on the STM trace (the pattern before contact, held while
    /// it lasts), takes the side of the map whose summed inhibition is least
    /// (Fig 12's contrast, not the near-tie between the map's two ends), and
    /// while the contact lasts steps through that side's nodes in order of
    /// least inhibition, each forward then backing, then the other side's:
    /// a command that did not free the robot is not repeated. Off: `escape`
    /// picks the least-inhibited node on every contact step. Measured (seeds
    /// 1-20, Fig 11's evaluation, docs/findings.md): the trained Khepera,
    /// flipping between the map's two ends 46 degrees a step against a box,
    /// and the octagon Pioneer, turning into a wall it cannot turn against,
    /// no longer stay stuck.
    pub escape_persist: bool,
    /// With `escape_persist`: control steps each of the escape's commands is
    /// held before the next is tried. 1 (the default): a command that did
    /// not free the robot in one step is not repeated, right for a robot
    /// whose wheels answer within a step. A vehicle whose speed lags (0.3 s
    /// at 10 Hz: a forward step of 0.1 s before a backing one moves it
    /// nowhere) needs about 1.5 time constants' worth of steps (5 at 10 Hz
    /// for 0.3 s, docs/findings.md). Dimensionless (control steps).
    pub escape_hold: u32,
    /// Head start, while fear wins, of the side of the map (the nodes turning
    /// the same way) that the last winner was on, as a fraction of the mean
    /// size of eq 9's conditioned input: a robot facing an obstacle keeps
    /// turning one way instead of flipping between the map's two ends, and
    /// none when nothing is near. 0 (the default): eq 10 as printed. At 0.2
    /// the Pioneer meets Fig 11's 20-trial count, but Fig 13's Khepera covers
    /// 0.64 of the avoider's cells and section 5's goals fall to 13 of 20
    /// (docs/findings.md). Dimensionless.
    pub side_hysteresis: f64,
    /// a_w, slope of the map's sigmoid (eqs 6, 10).
    /// Dimensionless.
    pub a_w: f64,
    /// w_m, the maximum angular velocity constant (eqs 6, 10), rad/s. The outer
    /// node turns at w_m / (2 a_w); prototype: 8 rad/s.
    /// Unit: rad/s.
    pub w_m: f64,
    /// A, the shunting constant of sensory STM: x_i = I_i / (A + sum_j I_j).
    /// A = 0 is eq 1 as printed, which is scale-invariant (a faint far obstacle
    /// gives the same pattern as a near one); A > 0 lets x grow with proximity.
    /// Inputs are normalised to 0..1 by each CS's full scale, so A is
    /// dimensionless. Prototype: 1000 for 0..1023 readings, about 1.0 here.
    /// With `a_adapt` the proximity CSs use it only until the first collision.
    /// Dimensionless.
    pub a: f64,
    /// A learned from collisions (eq 1 for the proximity CSs; light CSs keep
    /// `a`): after the first collision UCS, A is this times the mean, over
    /// collision UCSs, of a trace of the largest proximity input before
    /// contact. 0: A stays `a`. A robot's sensors tell how near "about to
    /// touch" is only by what they read just before it touches, and that
    /// differs across robots (the trace at contact: Khepera IR 0.72, the
    /// octagon Pioneer's sonars 0.55, the e-puck's IR 0.29), so one fixed A
    /// suits one robot (best fixed A, Fig 13's coverage against the
    /// Braitenberg avoider: Khepera 1, Pioneer 1-1.5, e-puck 0.25-0.5).
    /// Default 1.7 (docs/findings.md): coverage 1.09, 0.83 and 0.94 on the
    /// three simulated robots (Khepera, Pioneer, e-puck) and 0.79-0.94 in
    /// Enki at 1-1.5 contact steps per 500 (A fixed at 1: 1.05, 0.76, 0.75
    /// and 0.74-0.77 at 10); 1.6 to 1.9 meet the simulated robots' bars,
    /// 1.4 drops the Pioneer to 0.70.
    /// Dimensionless.
    pub a_adapt: f64,
    /// Decay per step of `a_adapt`'s trace of the largest proximity input
    /// (held while in contact, as `trace_freeze_on_collision` holds x1's).
    /// 0.9: about the last 10 steps before contact; at 0.8 the trace is
    /// nearly the reading at contact and tells the robots less apart.
    /// Dimensionless (a factor per step).
    pub a_adapt_decay: f64,
    /// T_y, the drive threshold (eq 2). Prototype: 0.02.
    /// Dimensionless.
    pub t_y: f64,
    /// Gamma, the threshold of each proximity CS node's output signal,
    /// [x1 - Gamma]+ (Grossberg's threshold-linear signal function), applied
    /// after eq 1 and before everything that reads x1; 0 (the default) is eq 1
    /// as printed. Sensor noise stays below it, so grown drive weights (eq 5)
    /// cannot fire fear on noise alone.
    /// Dimensionless.
    pub cs_threshold: f64,
    /// L, decay of CS-to-drive weights per step (eq 5).
    /// Dimensionless.
    pub l: f64,
    /// When L acts (eq 5).
    pub drive_decay: DriveDecay,
    /// P, learning rate of CS-to-drive weights (eq 5).
    /// Dimensionless.
    pub p: f64,
    /// M, learning rate of polyvalent-cell-to-map weights (eqs 7, 11); at most 1
    /// so that the weights stay in [-1, 0] and [0, 1]. Sweep: 0.2 (0.5 learns
    /// as fast with a weaker Fig 12 pattern; 0.1 is slower).
    /// Dimensionless.
    pub m: f64,
    /// Reward UCS: a rise of summed normalised light input above this in one step.
    /// Dimensionless.
    pub reward_threshold: f64,
    /// The reward UCS also needs the summed light input (eq 1 over the light
    /// CSs) at or above this: a rise in the dark is sensor noise. 0 drops the
    /// condition. Measured: with 0, a Khepera's 8 light CSs in a dark arena
    /// fire the reward on 7.6% of steps, and the pleasure drive then learns
    /// the proximity CSs (eq 5) and beats fear with an unlearned map; with 0.1
    /// (the default), none. With the brief protocol in every door, the 8 + 8
    /// Khepera link learns by 80 training collisions only with it (median
    /// collision steps per 500: 0 of 5 trials at most 10 without, 4 with).
    /// Dimensionless.
    pub reward_floor: f64,
    /// Gain from the target angle (rad) to the desired angular velocity alpha (rad/s):
    /// "the angular velocity is proportional to the angle between the robot's
    /// heading and the target" (section 4.1). Default 0.25: a gentle pull, so
    /// the learned avoidance deviates the robot around obstacles (section 5's
    /// goals: 19 of 20 reached in the cluttered arena, 16 at 0.5, 14 at 0.75,
    /// 12 at 1). Training is unaffected: a node's target angle scales with it.
    /// Unit: 1/s.
    pub target_gain: f64,
    /// Decay of the STM trace of x1 (0 gives eq 1 exactly). With d > 0 the
    /// network uses x~(t) = d x~(t-1) + (1-d) x1(t), so that the pattern just
    /// before a collision is what the UCS meets.
    /// Dimensionless (a factor per step).
    pub stm_trace: f64,
    /// Where the trace is used. Default `Learning`: the drives and the map act
    /// on the present x1, so fear ends as soon as the obstacle is out of view
    /// (with `All` the trace keeps a spin going past the free heading).
    pub trace_role: TraceRole,
    /// With `stm_trace` > 0: hold the trace while in collision, so the UCS meets
    /// the pattern of the step before contact.
    pub trace_freeze_on_collision: bool,
    /// UCS of eq 2 only at a collision's onset (one learning step per collision
    /// event) rather than on every step spent in contact.
    pub ucs_onset_only: bool,
    /// When eqs 7 and 11 learn.
    pub map_learning: MapLearning,
    /// Which node eqs 7 and 11 credit. Default G (desired), as printed: the node
    /// the Fig 11 protocol turned on (sweep: crediting J does much worse).
    pub credit: Credit,
    /// Run the gated-dipole hunger cycle (section 4.3). Off: hunger is always
    /// on, the simplification of section 4.2.
    pub hunger_cycle: bool,
    /// Constants of the hunger cycle.
    pub hunger: HungerParams,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            nodes: 7,
            sigma: 20.0,
            sigma_desired: 2.0,
            conditioned_gain: 15.0,
            escape: true,
            escape_persist: true,
            escape_hold: 1,
            side_hysteresis: 0.0,
            desired_in_approach: false,
            a_w: 0.5,
            w_m: 8.0,
            a: 1.0,
            a_adapt: 1.7,
            a_adapt_decay: 0.9,
            t_y: 0.02,
            cs_threshold: 0.0,
            l: 0.999,
            drive_decay: DriveDecay::Always,
            p: 0.2,
            m: 0.2,
            reward_threshold: 0.02,
            reward_floor: 0.1,
            target_gain: 0.25,
            stm_trace: 0.8,
            trace_role: TraceRole::Learning,
            trace_freeze_on_collision: true,
            ucs_onset_only: true,
            map_learning: MapLearning::UcsOnly,
            credit: Credit::Desired,
            hunger_cycle: false,
            hunger: HungerParams::default(),
        }
    }
}

impl Params {
    /// The paper's equations exactly as printed: eq 1 (A = 0 fixed, no trace), eq 7 on
    /// every drive firing, credit to G, a UCS on every step in contact, N = 11.
    pub fn literal() -> Self {
        Self {
            nodes: 11,
            sigma: 1.0,
            sigma_desired: 0.0,
            conditioned_gain: 1.0,
            escape: false,
            escape_persist: false,
            escape_hold: 1,
            side_hysteresis: 0.0,
            desired_in_approach: false,
            a: 0.0,
            a_adapt: 0.0,
            stm_trace: 0.0,
            trace_role: TraceRole::All,
            trace_freeze_on_collision: false,
            ucs_onset_only: false,
            map_learning: MapLearning::DriveFiring,
            credit: Credit::Desired,
            ..Self::default()
        }
    }

    /// Check every constant; the controller refuses parameters that fail.
    pub fn validate(&self) -> Result<(), Error> {
        fn check(name: &'static str, value: f64, ok: bool, why: &'static str) -> Result<(), Error> {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(Error::Param { name, value, why })
            }
        }
        let h = &self.hunger;
        check(
            "nodes",
            self.nodes as f64,
            (2..=4096).contains(&self.nodes),
            "must be 2..=4096",
        )?;
        check("sigma", self.sigma, self.sigma > 0.0, "must be > 0")?;
        check(
            "escape_hold",
            f64::from(self.escape_hold),
            (1..=1000).contains(&self.escape_hold),
            "must be 1..=1000 steps",
        )?;
        check(
            "sigma_desired",
            self.sigma_desired,
            self.sigma_desired >= 0.0,
            "must be >= 0 (0: sigma)",
        )?;
        check(
            "conditioned_gain",
            self.conditioned_gain,
            self.conditioned_gain > 0.0,
            "must be > 0",
        )?;
        check(
            "side_hysteresis",
            self.side_hysteresis,
            self.side_hysteresis >= 0.0,
            "must be >= 0",
        )?;
        check("a_w", self.a_w, self.a_w > 0.0, "must be > 0")?;
        check("w_m", self.w_m, self.w_m > 0.0, "must be > 0")?;
        check("a", self.a, self.a >= 0.0, "must be >= 0")?;
        check(
            "a_adapt",
            self.a_adapt,
            self.a_adapt >= 0.0,
            "must be >= 0 (0: A fixed)",
        )?;
        check(
            "a_adapt_decay",
            self.a_adapt_decay,
            (0.0..1.0).contains(&self.a_adapt_decay),
            "must be in [0, 1)",
        )?;
        check("t_y", self.t_y, true, "must be finite")?;
        check(
            "cs_threshold",
            self.cs_threshold,
            (0.0..1.0).contains(&self.cs_threshold),
            "must be in [0, 1)",
        )?;
        check(
            "l",
            self.l,
            (0.0..=1.0).contains(&self.l),
            "must be in [0, 1]",
        )?;
        check("p", self.p, self.p >= 0.0, "must be >= 0")?;
        check(
            "m",
            self.m,
            (0.0..=1.0).contains(&self.m),
            "must be in [0, 1]",
        )?;
        check(
            "reward_threshold",
            self.reward_threshold,
            true,
            "must be finite",
        )?;
        check(
            "reward_floor",
            self.reward_floor,
            self.reward_floor >= 0.0,
            "must be >= 0",
        )?;
        check("target_gain", self.target_gain, true, "must be finite")?;
        check(
            "stm_trace",
            self.stm_trace,
            (0.0..1.0).contains(&self.stm_trace),
            "must be in [0, 1)",
        )?;
        for (name, v) in [
            ("hunger.food_tonic", h.food_tonic),
            ("hunger.eat_rate", h.eat_rate),
            ("hunger.food_recovery", h.food_recovery),
            ("hunger.food_depletion", h.food_depletion),
            ("hunger.hunger_tonic", h.hunger_tonic),
            ("hunger.hunger_need", h.hunger_need),
            ("hunger.satiety_gain", h.satiety_gain),
            ("hunger.hunger_recovery", h.hunger_recovery),
            ("hunger.hunger_depletion", h.hunger_depletion),
            ("hunger.dt", h.dt),
        ] {
            check(name, v, v >= 0.0, "must be >= 0")?;
        }
        check(
            "hunger.food_level",
            h.food_level,
            (0.0..=1.0).contains(&h.food_level),
            "must be in [0, 1]",
        )?;
        Ok(())
    }
}
