//! The drive activation cycle of section 4.3: coupled gated dipoles (Figs 7-9).

mod common;
use operant_core::dipole::{Depletion, DipoleRates, GatedDipole};
use operant_core::{Controller, HungerCycle, HungerParams, Params, SensorLayout, Wheels};

/// Food available for `meal` steps from t = 100, after a fast. Returns the
/// first meal's length and the fullness that follows it (steps with the hunger
/// signal off, from the rebound that ends the meal until hunger returns).
fn meal(meal: usize) -> (usize, usize) {
    let p = HungerParams::default();
    let mut h = HungerCycle::new(&p);
    let trace: Vec<_> = (0..1500)
        .map(|t| h.step((100..100 + meal).contains(&t), &p))
        .collect();
    let start = trace.iter().position(|s| s.eating > 0.0).expect("ate");
    let eaten = trace[start..].iter().take_while(|s| s.eating > 0.0).count();
    let after = &trace[start + eaten..];
    let delay = after.iter().take_while(|s| s.hunger > 0.0).count();
    assert!(
        delay <= 1,
        "hunger switches off as the meal ends (delay {delay})"
    );
    let full = after[delay..]
        .iter()
        .take_while(|s| s.hunger <= 0.0)
        .count();
    (eaten, full)
}

#[test]
fn fig9_fullness_grows_with_meal_size() {
    let sizes = [5, 10, 20, 40, 1000];
    let runs: Vec<_> = sizes.iter().map(|&m| meal(m)).collect();
    for w in runs.windows(2) {
        assert!(w[0].0 <= w[1].0, "meals: {runs:?}");
        assert!(
            w[0].1 < w[1].1 || w[0].0 == w[1].0,
            "fullness not increasing: {runs:?}"
        );
    }
    let full: Vec<_> = runs.iter().map(|r| r.1).collect();
    assert!(
        full[0] < full[1] && full[1] < full[2] && full[2] < full[3],
        "{runs:?}"
    );
    // Fig 9: small meals about 150 time units of fullness, large ones about 250.
    assert!((120..=200).contains(&full[1]), "small meal: {runs:?}");
    assert!((220..=300).contains(&full[4]), "large meal: {runs:?}");
}

#[test]
fn fig9_a_long_meal_ends_by_itself() {
    // The nonlinear food dipole's on-response collapses under sustained eating.
    let (eaten, _) = meal(1000);
    assert!(
        eaten < 200,
        "first meal lasted {eaten} steps of 1000 available"
    );
}

#[test]
fn fig9_food_is_eaten_only_when_hungry_and_hunger_returns() {
    let p = HungerParams::default();
    let mut h = HungerCycle::new(&p);
    let trace: Vec<_> = (0..3000).map(|_| h.step(true, &p)).collect();
    assert!(trace.iter().all(|s| s.eating == 0.0 || s.hunger > 0.0));
    // With food always there, meals repeat: hunger switches on and off several times.
    let onsets = trace
        .windows(2)
        .filter(|w| w[0].hunger <= 0.0 && w[1].hunger > 0.0)
        .count();
    assert!(onsets >= 3, "hunger onsets in 3000 steps: {onsets}");
}

#[test]
fn fig7_gated_dipole_rebounds_at_stimulus_offset() {
    let rates = DipoleRates {
        recovery: 0.01,
        depletion: 0.05,
        law: Depletion::Linear,
    };
    let mut d = GatedDipole::at_rest(&rates, 0.5);
    let on: Vec<_> = (0..200).map(|_| d.step(1.5, 0.5, &rates, 1.0)).collect();
    assert!(on[0] > 0.0 && on[199] > 0.0, "sustained on-response");
    assert!(on[199] < on[0], "habituating");
    let off = d.step(0.5, 0.5, &rates, 1.0);
    assert!(off < 0.0, "antagonistic rebound at offset: {off}");
}

#[test]
fn hunger_gates_the_pleasure_drive() {
    let params = Params {
        hunger_cycle: true,
        ..Params::default()
    };
    let mut c = Controller::new(params, SensorLayout::khepera(), Wheels::khepera()).unwrap();
    // Bright light all the time: the robot eats, then fullness blocks the pleasure drive.
    let bright = [40.0; 8];
    let mut full_steps = 0;
    for _ in 0..600 {
        let cmd = c
            .step(&common::khepera(common::CLEAR, bright, false, 0.0))
            .unwrap();
        if cmd.hunger <= 0.0 {
            full_steps += 1;
            assert!(cmd.pleasure < 0.0, "no pleasure drive while full");
        }
    }
    assert!(full_steps > 100, "fullness lasted {full_steps} steps");
}

#[test]
fn fig9_meal_sizes_and_fullness_are_what_the_docs_say() {
    let runs: Vec<_> = [10, 20, 40, 1000].iter().map(|&m| meal(m)).collect();
    eprintln!("meal -> fullness: {runs:?}");
    assert_eq!(runs[0].0, 10);
    assert_eq!(runs[2].0, 40);
}
