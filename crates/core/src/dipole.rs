//! Gated dipoles and the hunger activation cycle (section 4.3, Figs 7-9).
//!
//! A gated dipole has an on- and an off-channel, each a signal S times a
//! habituating transmitter gate z (Grossberg 1972):
//!
//! ```text
//! out = S z,   y = out_on - out_off,   dz/dt = a (1 - z) - b phi(S) z
//! ```
//!
//! with phi(S) = S for a linear dipole and phi(S) = S^2 for a nonlinear one.
//! The nonlinear food dipole's sustained on-response collapses below the
//! off-channel under a long meal (a transient on-response followed by
//! off-activation before stimulus offset), which ends the meal; its rebound
//! after eating, larger after a bigger meal, feeds the linear hunger dipole's
//! off-channel as fullness.

use crate::HungerParams;
use serde::{Deserialize, Serialize};

/// How a dipole's transmitter is depleted by its signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depletion {
    /// phi(S) = S.
    Linear,
    /// phi(S) = S^2.
    Quadratic,
}

/// The two transmitter gates of one gated dipole.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct GatedDipole {
    /// On-channel transmitter level, in [0, 1].
    pub on: f64,
    /// Off-channel transmitter level, in [0, 1].
    pub off: f64,
}

/// Rates of one dipole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DipoleRates {
    /// Recovery rate a.
    pub recovery: f64,
    /// Depletion rate b.
    pub depletion: f64,
    /// phi.
    pub law: Depletion,
}

impl DipoleRates {
    fn phi(&self, s: f64) -> f64 {
        match self.law {
            Depletion::Linear => s,
            Depletion::Quadratic => s * s,
        }
    }

    /// The gate's resting level under a steady signal s.
    pub fn equilibrium(&self, s: f64) -> f64 {
        let d = self.recovery + self.depletion * self.phi(s);
        if d > 0.0 { self.recovery / d } else { 1.0 }
    }
}

impl GatedDipole {
    /// Both gates at rest under the tonic input.
    pub fn at_rest(rates: &DipoleRates, tonic: f64) -> Self {
        let z = rates.equilibrium(tonic);
        Self { on: z, off: z }
    }

    /// Net on-channel output S_on z_on - S_off z_off for the current gates.
    #[inline]
    pub fn output(&self, s_on: f64, s_off: f64) -> f64 {
        s_on * self.on - s_off * self.off
    }

    /// Output for these signals, then one Euler step of both gates (kept in [0, 1]).
    #[inline]
    pub fn step(&mut self, s_on: f64, s_off: f64, rates: &DipoleRates, dt: f64) -> f64 {
        let y = self.output(s_on, s_off);
        let gate = |z: f64, s: f64| {
            (z + dt * (rates.recovery * (1.0 - z) - rates.depletion * rates.phi(s) * z))
                .clamp(0.0, 1.0)
        };
        self.on = gate(self.on, s_on);
        self.off = gate(self.off, s_off);
        y
    }
}

/// The two coupled dipoles of Fig 8: food (nonlinear) feeding hunger (linear).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct HungerCycle {
    /// The food dipole: positive output while eating, negative rebound after.
    pub food: GatedDipole,
    /// The hunger dipole: positive output = hunger, negative = fullness.
    pub hunger: GatedDipole,
    /// The food dipole's last net output (the "Eat/Fast" curve of Fig 9).
    pub food_y: f64,
}

/// What one step of the hunger cycle reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HungerStep {
    /// The hunger dipole's net output: positive = the hunger signal is on.
    pub hunger: f64,
    /// Food intake this step (0 when not eating).
    pub eating: f64,
    /// The food dipole's net output after this step's intake.
    pub food: f64,
}

fn food_rates(p: &HungerParams) -> DipoleRates {
    DipoleRates {
        recovery: p.food_recovery,
        depletion: p.food_depletion,
        law: Depletion::Quadratic,
    }
}

fn hunger_rates(p: &HungerParams) -> DipoleRates {
    DipoleRates {
        recovery: p.hunger_recovery,
        depletion: p.hunger_depletion,
        law: Depletion::Linear,
    }
}

impl HungerCycle {
    /// Both dipoles at rest, not eating: the cycle starts hungry.
    pub fn new(p: &HungerParams) -> Self {
        let hr = hunger_rates(p);
        Self {
            food: GatedDipole::at_rest(&food_rates(p), p.food_tonic),
            hunger: GatedDipole {
                on: hr.equilibrium(p.hunger_tonic + p.hunger_need),
                off: hr.equilibrium(p.hunger_tonic),
            },
            food_y: 0.0,
        }
    }

    /// The hunger signal before this step's intake.
    #[inline]
    pub fn hunger_signal(&self, p: &HungerParams) -> f64 {
        self.hunger.output(
            p.hunger_tonic + p.hunger_need,
            p.hunger_tonic + self.satiety(p),
        )
    }

    #[inline]
    fn satiety(&self, p: &HungerParams) -> f64 {
        p.satiety_gain * (-self.food_y).max(0.0)
    }

    /// One step: eat only when hungry and food is present, then advance both dipoles.
    pub fn step(&mut self, food_present: bool, p: &HungerParams) -> HungerStep {
        let hunger = self.hunger_signal(p);
        let eating = if food_present && hunger > 0.0 {
            p.eat_rate
        } else {
            0.0
        };
        self.food_y = self
            .food
            .step(p.food_tonic + eating, p.food_tonic, &food_rates(p), p.dt);
        self.hunger.step(
            p.hunger_tonic + p.hunger_need,
            p.hunger_tonic + self.satiety(p),
            &hunger_rates(p),
            p.dt,
        );
        HungerStep {
            hunger,
            eating,
            food: self.food_y,
        }
    }
}
