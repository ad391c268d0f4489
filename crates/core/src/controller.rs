//! The multi-drive controller (sections 4.1-4.3): one `SensorFrame` in, one
//! `MotorCommand` out, learning as it goes. No allocation per step.

use crate::equations::{self as eq, GaussianKernel, MapGeometry};
use crate::{
    Credit, DriveDecay, Error, MapLearning, MotorCommand, Params, SNAPSHOT_FORMAT, STATE_VERSION,
    SensorFrame, SensorLayout, Snapshot, State, TraceRole, Wheels,
};

/// The drive that won the sensory-drive heterarchy (section 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// Fear: survival signal always on, UCS = collision, population P-, eq 7.
    Fear,
    /// Pleasure: gated by hunger, UCS = light reward, population P+, eq 11.
    Pleasure,
}

/// What happened inside the last step, for experiments and figures.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diagnostics {
    /// The collision UCS of eq 2 fired.
    pub collision_ucs: bool,
    /// The light reward UCS fired.
    pub reward: bool,
    /// The drive that released incentive motivation, if any.
    pub winner_drive: Option<Drive>,
    /// Fractional desired node n_d (eq 6).
    pub desired_node: f64,
    /// G, peak of the desired Gaussian.
    pub g: usize,
    /// J, the executed node.
    pub j: usize,
    /// The map learned (eq 7 or eq 11) this step.
    pub map_learned: bool,
    /// Food intake this step (hunger cycle).
    pub eating: f64,
    /// The food dipole's output (Fig 9's Eat/Fast).
    pub food: f64,
}

/// The conditioning network for one robot.
#[derive(Debug, Clone)]
pub struct Controller {
    params: Params,
    layout: SensorLayout,
    wheels: Wheels,
    geometry: MapGeometry,
    kernel: GaussianKernel,
    /// Eq 9's excitatory Gaussian when `sigma_desired` sets its own width.
    kernel_desired: Option<GaussianKernel>,
    /// Each CS's (gain, offset): I = clamp(offset + gain * reading, 0, 1).
    affine: Vec<(f64, f64)>,
    state: State,
    learning: bool,
    last: Diagnostics,
    // Scratch, sized once: no allocation in `step`.
    input: Vec<f64>,
    x: Vec<f64>,
    xl: Vec<f64>,
    gx: Vec<f64>,
    /// Eq 9's excitatory Gaussian (with `sigma_desired`).
    gx_desired: Vec<f64>,
    /// x2 times `conditioned_gain`.
    x2: Vec<f64>,
    gx_key: Option<u64>,
    /// G, argmax of the cached gx.
    g: usize,
    xm: Vec<f64>,
    /// Eq 10 for every node, computed once (a table, not a division per step).
    omega: Vec<f64>,
    /// Eq 6's constant (`MapGeometry::eq6_scale`).
    eq6_scale: f64,
    target: Vec<f64>,
    target2: Vec<f64>,
}

impl Controller {
    /// A controller with zero weights, learning on.
    pub fn new(params: Params, layout: SensorLayout, wheels: Wheels) -> Result<Self, Error> {
        params.validate()?;
        layout.validate()?;
        wheels.validate()?;
        let state = State::new(&params, layout.len());
        Ok(Self::assemble(params, layout, wheels, state))
    }

    /// A controller that continues from a saved state.
    pub fn from_state(
        params: Params,
        layout: SensorLayout,
        wheels: Wheels,
        state: State,
    ) -> Result<Self, Error> {
        params.validate()?;
        layout.validate()?;
        wheels.validate()?;
        state.check(layout.len(), params.nodes)?;
        Ok(Self::assemble(params, layout, wheels, state))
    }

    /// A controller from a whole saved document.
    pub fn from_snapshot(s: Snapshot) -> Result<Self, Error> {
        if s.format != SNAPSHOT_FORMAT {
            return Err(Error::State(format!(
                "format is {:?}, expected {SNAPSHOT_FORMAT:?}",
                s.format
            )));
        }
        if s.version != STATE_VERSION {
            return Err(Error::State(format!(
                "snapshot version {} is not the supported version {STATE_VERSION}",
                s.version
            )));
        }
        Self::from_state(s.params, s.layout, s.wheels, s.state)
    }

    fn assemble(params: Params, layout: SensorLayout, wheels: Wheels, state: State) -> Self {
        let (cs, n) = (layout.len(), params.nodes);
        let geometry = MapGeometry {
            nodes: n,
            a_w: params.a_w,
            w_m: params.w_m,
        };
        let kernel = GaussianKernel::new(params.sigma);
        let kernel_desired = (params.sigma_desired > 0.0 && params.sigma_desired != params.sigma)
            .then(|| GaussianKernel::new(params.sigma_desired));
        let affine = layout
            .proximity
            .iter()
            .chain(&layout.light)
            .map(|p| p.affine())
            .collect();
        Self {
            params,
            layout,
            wheels,
            geometry,
            kernel,
            kernel_desired,
            gx_desired: vec![0.0; n],
            x2: vec![0.0; cs],
            affine,
            state,
            learning: true,
            last: Diagnostics::default(),
            input: vec![0.0; cs],
            x: vec![0.0; cs],
            xl: vec![0.0; cs],
            gx: vec![0.0; n],
            gx_key: None,
            g: 0,
            xm: vec![0.0; n],
            omega: (0..n).map(|j| geometry.eq10_angular_velocity(j)).collect(),
            eq6_scale: geometry.eq6_scale(),
            target: vec![0.0; n],
            target2: vec![0.0; n],
        }
    }

    /// The whole controller as one saveable document.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            format: SNAPSHOT_FORMAT.into(),
            version: STATE_VERSION,
            params: self.params.clone(),
            layout: self.layout.clone(),
            wheels: self.wheels,
            state: self.state.clone(),
        }
    }

    /// The learned state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The constants.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The sensor layout.
    pub fn layout(&self) -> &SensorLayout {
        &self.layout
    }

    /// The wheel geometry.
    pub fn wheels(&self) -> &Wheels {
        &self.wheels
    }

    /// The angular-velocity map's geometry (eqs 6, 10).
    pub fn geometry(&self) -> &MapGeometry {
        &self.geometry
    }

    /// Is learning on? Off is evaluation mode: the weights are left untouched.
    pub fn learning(&self) -> bool {
        self.learning
    }

    /// Switch learning on or off without touching the weights.
    pub fn set_learning(&mut self, on: bool) {
        self.learning = on;
    }

    /// Forget everything learned: zero weights, dipoles at rest.
    pub fn reset(&mut self) {
        self.state = State::new(&self.params, self.layout.len());
        self.gx_key = None;
        self.last = Diagnostics::default();
    }

    /// What happened inside the last step.
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.last
    }

    /// The STM activities x1 (after the trace) the last step learned from:
    /// proximity CSs first, then light CSs.
    pub fn stm(&self) -> &[f64] {
        &self.xl
    }

    /// The CS activities x1 (eq 1) the drives and the map acted on in the
    /// last step: proximity CSs first, then light CSs.
    pub fn cs_activity(&self) -> &[f64] {
        &self.x
    }

    /// The angular-velocity map's activation xm (eq 9) in the last step;
    /// its argmax is eq 10's J (unless `escape` chose the least-inhibited node).
    pub fn map_activity(&self) -> &[f64] {
        &self.xm
    }

    /// Eq 9's excitatory component in the last step (eq 8 on the desired
    /// node; `sigma_desired` wide unless pleasure won): `map_activity` less
    /// this is the conditioned input.
    pub fn excitatory(&self) -> &[f64] {
        let p = &self.params;
        let narrow = p.desired_in_approach || self.last.winner_drive != Some(Drive::Pleasure);
        if self.kernel_desired.is_some() && narrow {
            &self.gx_desired
        } else {
            &self.gx
        }
    }

    /// The target angle that makes node `k` the desired node: how the training
    /// protocol of section 5 "turns on" one node of the map.
    pub fn target_angle_for_node(&self, k: usize) -> f64 {
        let k = k.min(self.params.nodes - 1);
        let alpha = self.geometry.eq10_angular_velocity(k);
        if self.params.target_gain != 0.0 {
            alpha / self.params.target_gain
        } else {
            0.0
        }
    }

    fn check_frame(&self, f: &SensorFrame) -> Result<(), Error> {
        let groups = [
            ("proximity", &f.proximity, self.layout.proximity.len()),
            ("light", &f.light, self.layout.light.len()),
        ];
        for (field, v, expected) in groups {
            if v.len() != expected {
                return Err(Error::Length {
                    field,
                    expected,
                    got: v.len(),
                });
            }
            // A branch-free scan first (it vectorises); the index only when needed.
            if v.iter().fold(false, |bad, r| bad | !r.is_finite())
                && let Some((index, &value)) = v.iter().enumerate().find(|(_, r)| !r.is_finite())
            {
                return Err(Error::NonFinite {
                    field,
                    index,
                    value,
                });
            }
        }
        if !f.target_angle.is_finite() {
            return Err(Error::NonFinite {
                field: "target_angle",
                index: 0,
                value: f.target_angle,
            });
        }
        Ok(())
    }

    /// One cycle of the network: sense, drive competition, map, learning, wheels.
    pub fn step(&mut self, frame: &SensorFrame) -> Result<MotorCommand, Error> {
        self.cycle(frame, frame.target_angle)
    }

    /// One cycle of section 5's training protocol with node `node` "turned on":
    /// it is the desired node (its target angle replaces the frame's), and the
    /// returned wheel speeds execute its angular velocity (eq 10) at cruise
    /// speed, so eq 7 credits the node that actually moved. `omega` stays the map's.
    pub fn step_node(&mut self, frame: &SensorFrame, node: usize) -> Result<MotorCommand, Error> {
        let nodes = self.params.nodes;
        if node >= nodes {
            return Err(Error::Node { node, nodes });
        }
        let mut cmd = self.cycle(frame, self.target_angle_for_node(node))?;
        let w = self.geometry.eq10_angular_velocity(node);
        (cmd.wheel_left, cmd.wheel_right) = self.wheels.decompose(self.wheels.cruise_speed, w);
        Ok(cmd)
    }

    /// One cycle of section 5's training protocol with node `node` "turned
    /// on" as the desired node only: its target angle replaces the frame's
    /// and the map steers (eq 7 credits G, the desired node, as printed).
    pub fn step_toward_node(
        &mut self,
        frame: &SensorFrame,
        node: usize,
    ) -> Result<MotorCommand, Error> {
        let nodes = self.params.nodes;
        if node >= nodes {
            return Err(Error::Node { node, nodes });
        }
        self.cycle(frame, self.target_angle_for_node(node))
    }

    /// A frame the controller does not act on (the training protocol's
    /// get-free manoeuvre): only its contact state is kept, so that the next
    /// collision UCS (eq 2) is an onset after it.
    pub fn observe_contact(&mut self, collision: bool) {
        self.state.last_collision = collision;
    }

    fn cycle(&mut self, frame: &SensorFrame, target_angle: f64) -> Result<MotorCommand, Error> {
        self.check_frame(frame)?;
        let p = &self.params;
        // Eqs 6 and 8 first: the desired Gaussian depends on the target alone,
        // so its chain of multiplications overlaps the sensory work below
        // (cached while n_d is unchanged).
        let n_d = self
            .geometry
            .eq6_node_scaled(p.target_gain * target_angle, self.eq6_scale);
        if self.gx_key != Some(n_d.to_bits()) {
            self.g = self.kernel.map(n_d, &mut self.gx);
            if let Some(k) = &self.kernel_desired {
                k.map(n_d, &mut self.gx_desired);
            }
            self.gx_key = Some(n_d.to_bits());
        }
        let g = self.g;
        let np = self.layout.proximity.len();
        let st = &mut self.state;

        // Eq 1 per modality: proximity CSs compete among themselves, light CSs likewise.
        normalise(&frame.proximity, &self.affine[..np], &mut self.input[..np]);
        normalise(&frame.light, &self.affine[np..], &mut self.input[np..]);
        let a_prox = if p.a_adapt > 0.0 && st.lead_count > 0 {
            p.a_adapt * st.lead_level
        } else {
            p.a
        };
        eq::eq1_stm(&self.input[..np], a_prox, &mut self.x[..np]);
        if p.cs_threshold > 0.0 {
            eq::threshold_signal(&mut self.x[..np], p.cs_threshold);
        }
        let brightness = eq::eq1_stm(&self.input[np..], p.a, &mut self.x[np..]);

        // The STM trace of x1 (d = 0: eq 1 exactly). `xl` is what learning
        // sees; `x` is what the drives and the map act on.
        let d = p.stm_trace;
        let trace = st.trace.as_mut_slice();
        if d > 0.0 {
            // One pass: the trace, and its copies where it is read.
            let all = p.trace_role == TraceRole::All;
            let frozen = p.trace_freeze_on_collision && frame.collision;
            let n = trace.len().min(self.x.len()).min(self.xl.len());
            let (trace, x, xl) = (&mut trace[..n], &mut self.x[..n], &mut self.xl[..n]);
            match (frozen, all) {
                (false, true) => {
                    for i in 0..n {
                        let t = d * trace[i] + (1.0 - d) * x[i];
                        (trace[i], xl[i], x[i]) = (t, t, t);
                    }
                }
                (false, false) => {
                    for i in 0..n {
                        let t = d * trace[i] + (1.0 - d) * x[i];
                        (trace[i], xl[i]) = (t, t);
                    }
                }
                (true, all) => {
                    xl.copy_from_slice(trace);
                    if all {
                        x.copy_from_slice(trace);
                    }
                }
            }
        } else {
            trace.copy_from_slice(&self.x);
            self.xl.copy_from_slice(&self.x);
        }

        // The two UCSs: a collision (onset), a rise in light.
        let collision_ucs = frame.collision && !(p.ucs_onset_only && st.last_collision);
        if p.a_adapt > 0.0 {
            if collision_ucs && self.learning {
                st.lead_count = st.lead_count.saturating_add(1);
                let n = st.lead_count.min(LEAD_MEAN) as f64;
                st.lead_level = (st.lead_level + (st.lead - st.lead_level) / n).min(1.0);
            }
            // The trace serves only `a_adapt`'s learning: learning off leaves it.
            if !frame.collision && self.learning {
                // The inputs are clamped to 0..1 (no NaN): a plain compare.
                let near = self.input[..np]
                    .iter()
                    .fold(0.0f64, |m, &v| if v > m { v } else { m });
                let d = p.a_adapt_decay;
                // At most 1 whatever the rounding: a state's check holds it there.
                st.lead = (d * st.lead + (1.0 - d) * near).min(1.0);
            }
        }
        let light = &self.input[np..];
        let reward = !light.is_empty()
            && st
                .last_brightness
                .is_some_and(|b| brightness - b > p.reward_threshold)
            && brightness >= p.reward_floor;

        // Hunger homeostatic signal (section 4.3), or always on (section 4.2).
        let (hunger, hungry, eating, food) = if p.hunger_cycle {
            let food_present = light.iter().any(|&i| i >= p.hunger.food_level);
            let s = st.hunger.step(food_present, &p.hunger);
            (s.hunger, s.hunger > 0.0, s.eating, s.food)
        } else {
            (1.0, true, 0.0, 0.0)
        };

        // Eq 2 for both drives; the heterarchy lets the stronger one win.
        let fear = eq::eq2_drive(
            &self.x,
            st.z_fear.as_slice(),
            p.t_y,
            f64::from(collision_ucs),
        );
        let pleasure = if hungry {
            eq::eq2_drive(&self.x, st.z_pleasure.as_slice(), p.t_y, f64::from(reward))
        } else {
            -p.t_y
        };
        let winner_drive = if fear > 0.0 && fear >= pleasure {
            Some(Drive::Fear)
        } else if pleasure > 0.0 {
            Some(Drive::Pleasure)
        } else {
            None
        };

        // Eqs 3 and 9: the winner's polyvalent cells add their learned Gaussian.
        let zm = match winner_drive {
            Some(Drive::Fear) => Some(&st.zm_fear),
            Some(Drive::Pleasure) => Some(&st.zm_pleasure),
            None => None,
        };
        // Eq 9's excitatory component: its own width with `sigma_desired`
        // (in approach only with `desired_in_approach`).
        let narrow = p.desired_in_approach || winner_drive != Some(Drive::Pleasure);
        let excitatory = if self.kernel_desired.is_some() && narrow {
            &self.gx_desired
        } else {
            &self.gx
        };
        match &zm {
            // Eq 3 with f(y) = 1 for the winner: x2 = x1, so x1 is used as is
            // (the loser's x2 is 0 and its population adds nothing), scaled
            // by a `conditioned_gain` other than 1.
            Some(zm) => {
                let x2 = if p.conditioned_gain == 1.0 {
                    &self.x
                } else {
                    for (o, &v) in self.x2.iter_mut().zip(&self.x) {
                        *o = v * p.conditioned_gain;
                    }
                    &self.x2
                };
                eq::eq9_map(excitatory, x2, zm.as_slice(), &mut self.xm)
            }
            None => self.xm.copy_from_slice(excitatory),
        }
        let n = self.params.nodes;
        let (right, left) = sides(n);
        // Eq 10's winner with a head start for the side of the map the last
        // winner was on (`side_hysteresis`), in proportion to the conditioned
        // input: a robot facing an obstacle keeps turning one way.
        if p.side_hysteresis > 0.0
            && winner_drive == Some(Drive::Fear)
            && let Some(w) = st.last_winner
        {
            let w = w as usize;
            let side = if right.contains(&w) {
                right.clone()
            } else if left.contains(&w) {
                left.clone()
            } else {
                0..0
            };
            let size = self
                .xm
                .iter()
                .zip(excitatory)
                .map(|(&x, &g)| (x - g).abs())
                .sum::<f64>()
                / n as f64;
            let bonus = p.side_hysteresis * size;
            self.xm[side].iter_mut().for_each(|v| *v += bonus);
        }
        // Eq 10: the winning node; with `escape`, at a contact the
        // least-inhibited node instead, unless the learned inhibition is flat
        // (an untrained robot pushes on, Fig 11's first point).
        let mut j = eq::argmax(&self.xm);
        let mut reverse = false;
        let mut escape_steps = 0;
        if p.escape && frame.collision {
            if p.escape_persist && winner_drive != Some(Drive::Pleasure) {
                // The fear population's map on the STM trace (held since the
                // contact began), whatever the present CSs read.
                fear_map(&self.xl[..np], st.zm_fear.as_slice(), &mut self.target2);
                let f = self.target2[0];
                if self.target2.iter().any(|&v| v != f) {
                    let k = if st.last_collision {
                        st.escape_steps
                    } else {
                        0
                    };
                    escape_steps = k.saturating_add(1);
                    (j, reverse) = persistent_escape(&self.target2, k / p.escape_hold.max(1));
                }
            } else if winner_drive == Some(Drive::Fear) {
                j = eq::least_inhibited(&self.xm, excitatory, &mut self.target2).unwrap_or(j);
            }
        }
        st.escape_steps = escape_steps;
        let omega = self.omega[j];

        // Learning: eq 5 for each drive, eq 7 or 11 for the winner's population.
        let mut map_learned = false;
        if self.learning {
            for (z, y) in [(&mut st.z_fear, fear), (&mut st.z_pleasure, pleasure)] {
                let fy = eq::eq4_f(y);
                // Gated decay: a drive that does not fire leaves its weights alone.
                if p.drive_decay == DriveDecay::Always || fy > 0.0 {
                    eq::eq5_drive_learning(z.as_mut_slice(), &self.xl, p.l, p.p, fy);
                }
            }
            let zm = match winner_drive {
                Some(Drive::Fear) => Some(&mut st.zm_fear),
                Some(Drive::Pleasure) => Some(&mut st.zm_pleasure),
                None => None,
            };
            if let (Some(drive), Some(zm)) = (winner_drive, zm) {
                let ucs = match drive {
                    Drive::Fear => collision_ucs,
                    Drive::Pleasure => reward,
                };
                if ucs || p.map_learning == MapLearning::DriveFiring {
                    let executed = st.last_winner.map_or(j, |w| w as usize);
                    match p.credit {
                        Credit::Desired => eq::credit_profile(&self.gx, g, &mut self.target),
                        Credit::Executed | Credit::Both => {
                            self.kernel.map(executed as f64, &mut self.target2);
                            eq::credit_profile(&self.target2, executed, &mut self.target);
                            if p.credit == Credit::Both {
                                eq::credit_profile(&self.gx, g, &mut self.target2);
                                for (t, &t2) in self.target.iter_mut().zip(&self.target2) {
                                    *t = t.max(t2);
                                }
                            }
                        }
                    }
                    match drive {
                        Drive::Fear => {
                            eq::eq7_inhibitory(zm.as_mut_slice(), &self.xl, &self.target, p.m)
                        }
                        Drive::Pleasure => {
                            eq::eq11_excitatory(zm.as_mut_slice(), &self.xl, &self.target, p.m)
                        }
                    }
                    map_learned = true;
                }
            }
        }

        st.last_collision = frame.collision;
        st.last_brightness = Some(brightness);
        st.last_winner = Some(j as u32);
        st.steps += 1;
        self.last = Diagnostics {
            collision_ucs,
            reward,
            winner_drive,
            desired_node: n_d,
            g,
            j,
            map_learned,
            eating,
            food,
        };

        let v = if reverse {
            -self.wheels.cruise_speed
        } else {
            self.wheels.cruise_speed
        };
        let (wheel_left, wheel_right) = self.wheels.decompose(v, omega);
        Ok(MotorCommand {
            omega,
            wheel_left,
            wheel_right,
            winner: j as u32,
            fear,
            pleasure,
            hunger,
        })
    }
}

/// The map's two sides: the nodes turning clockwise (right) and
/// counter-clockwise (left); the centre node of an odd map is in neither.
fn sides(n: usize) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
    (0..n / 2, n.div_ceil(2)..n)
}

/// sum_i x_i zm_ij over the proximity CSs' columns of the fear population.
fn fear_map(x: &[f64], zm: &[f64], out: &mut [f64]) {
    let n = out.len();
    out.iter_mut().for_each(|v| *v = 0.0);
    for (&xi, col) in x.iter().zip(zm.chunks_exact(n.max(1))) {
        for (o, &z) in out.iter_mut().zip(col) {
            *o += xi * z;
        }
    }
}

/// The `escape_persist` escape on the fear map `c` at the `k`-th step of a
/// contact: the side whose summed inhibition is least first, its nodes in
/// order of least inhibition, each driven forward and then backing (a
/// command that did not free the robot is not repeated), then the other
/// side's. Returns the node and whether it backs.
fn persistent_escape(c: &[f64], k: u32) -> (usize, bool) {
    let (right, left) = sides(c.len());
    let len = right.len().max(1) as u32;
    let mass = |r: &std::ops::Range<usize>| c[r.clone()].iter().sum::<f64>();
    let right_first = mass(&right) >= mass(&left);
    let phase = k % (4 * len);
    let side = if right_first == (phase < 2 * len) {
        right
    } else {
        left
    };
    let idx = phase % (2 * len);
    (
        nth_least_inhibited(c, side, (idx / 2) as usize),
        idx % 2 == 1,
    )
}

/// The node of `range` with the `r`-th largest value of `c` (0: the
/// largest; ties to the lower index), without sorting or allocating.
fn nth_least_inhibited(c: &[f64], range: std::ops::Range<usize>, r: usize) -> usize {
    let better = |a: usize, b: usize| c[a] > c[b] || (c[a] == c[b] && a < b);
    let mut last: Option<usize> = None;
    for _ in 0..=r.min(range.len().saturating_sub(1)) {
        last = range
            .clone()
            .filter(|&k| last.is_none_or(|l| better(l, k)))
            .fold(None, |best: Option<usize>, k| match best {
                Some(b) if better(b, k) => Some(b),
                _ => Some(k),
            });
    }
    last.unwrap_or(range.start)
}

/// Collisions over which `a_adapt`'s level is a plain mean; a running mean after.
const LEAD_MEAN: u64 = 100;

/// I = clamp(offset + gain * reading, 0, 1) for one modality's CSs.
#[inline]
fn normalise(readings: &[f64], affine: &[(f64, f64)], out: &mut [f64]) {
    let n = out.len().min(readings.len()).min(affine.len());
    let (readings, affine, out) = (&readings[..n], &affine[..n], &mut out[..n]);
    for i in 0..n {
        let (gain, offset) = affine[i];
        out[i] = (offset + gain * readings[i]).clamp(0.0, 1.0);
    }
}
