//! Fig 9: the gated-dipole hunger cycle of section 4.3, driven by a food
//! schedule. Fullness is the time the hunger signal stays off after a meal.

use operant_core::{HungerCycle, HungerParams};
use serde::Serialize;

/// One time unit of the cycle (Fig 9's traces).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Sample {
    /// Time unit.
    pub t: usize,
    /// Food available.
    pub food_present: bool,
    /// The hunger dipole's output (positive: hungry).
    pub hunger: f64,
    /// The food dipole's output (Fig 9's Eat/Fast curve).
    pub food: f64,
    /// Intake this step.
    pub eating: f64,
}

/// Run the cycle for `steps` time units with food present where `food(t)`.
pub fn trace(p: &HungerParams, steps: usize, food: impl Fn(usize) -> bool) -> Vec<Sample> {
    let mut h = HungerCycle::new(p);
    (0..steps)
        .map(|t| {
            let present = food(t);
            let s = h.step(present, p);
            Sample {
                t,
                food_present: present,
                hunger: s.hunger,
                food: s.food,
                eating: s.eating,
            }
        })
        .collect()
}

/// One meal's size and the fullness that followed it.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Meal {
    /// Time units food was offered.
    pub offered: usize,
    /// Time units the robot ate (a long meal ends by itself).
    pub eaten: usize,
    /// Time units the hunger signal stayed off after the meal.
    pub fullness: usize,
}

/// After a fast, offer food for `offered` time units from t = 100 and measure
/// the first meal and the fullness after it.
pub fn meal(p: &HungerParams, offered: usize) -> Meal {
    let tr = trace(p, 100 + offered + 2000, |t| {
        (100..100 + offered).contains(&t)
    });
    let start = tr.iter().position(|s| s.eating > 0.0).unwrap_or(tr.len());
    let eaten = tr[start..].iter().take_while(|s| s.eating > 0.0).count();
    let after = &tr[start + eaten..];
    let delay = after.iter().take_while(|s| s.hunger > 0.0).count();
    let fullness = after[delay..]
        .iter()
        .take_while(|s| s.hunger <= 0.0)
        .count();
    Meal {
        offered,
        eaten,
        fullness,
    }
}
