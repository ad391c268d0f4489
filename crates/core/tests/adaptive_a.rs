//! Eq 1's A learned from collisions (`Params::a_adapt`): a trace of the
//! largest proximity input before contact, averaged over collision UCSs,
//! sets the proximity CSs' A; the light CSs keep `a`.

mod common;
use common::*;
use operant_core::{Controller, Params, SensorLayout, Snapshot, Wheels};

/// A Khepera controller with no STM trace, so `stm()` is eq 1's x itself.
fn controller(a_adapt: f64) -> Controller {
    let params = Params {
        a_adapt,
        stm_trace: 0.0,
        ..Params::default()
    };
    Controller::new(params, SensorLayout::khepera(), Wheels::khepera()).unwrap()
}

/// Sensor 2 (straight ahead) at `reading` of 1023, the others clear.
fn ahead(reading: f64) -> [f64; 8] {
    let mut p = CLEAR;
    p[2] = reading;
    p
}

fn step(c: &mut Controller, reading: f64, collision: bool) {
    c.step(&khepera(ahead(reading), DARK, collision, 0.0))
        .unwrap();
}

/// Eq 1 for one CS alone in view: x = I / (A + I).
fn eq1_alone(i: f64, a: f64) -> f64 {
    i / (a + i)
}

#[test]
fn a_is_a_until_the_first_collision_then_a_adapt_times_the_trace_before_it() {
    let mut c = controller(1.7);
    let d = c.params().a_adapt_decay;
    // An approach: the reading rises over 10 steps, no contact yet.
    let mut lead = 0.0;
    for k in 1..=10 {
        let r = 100.0 * k as f64;
        step(&mut c, r, false);
        let i = r / 1023.0;
        lead = d * lead + (1.0 - d) * i;
        // Before any collision eq 1 uses `a` (1).
        assert!((c.stm()[2] - eq1_alone(i, 1.0)).abs() < 1e-12);
    }
    assert!((c.state().lead - lead).abs() < 1e-12);
    // Contact: the UCS takes the level from the trace before it, and the
    // trace holds while in contact.
    step(&mut c, 1023.0, true);
    assert!(c.diagnostics().collision_ucs);
    assert_eq!(c.state().lead_count, 1);
    assert!((c.state().lead_level - lead).abs() < 1e-12);
    step(&mut c, 1023.0, true);
    assert!((c.state().lead - lead).abs() < 1e-12, "held in contact");
    // Free again: eq 1's A is now 1.7 times the level.
    step(&mut c, 300.0, false);
    let a = 1.7 * lead;
    assert!((c.stm()[2] - eq1_alone(300.0 / 1023.0, a)).abs() < 1e-12);
}

#[test]
fn the_level_is_the_mean_over_collisions() {
    let mut c = controller(1.7);
    let mut traces = Vec::new();
    for reading in [200.0, 800.0, 500.0] {
        for _ in 0..20 {
            step(&mut c, reading, false);
        }
        traces.push(c.state().lead);
        step(&mut c, 1023.0, true);
        step(&mut c, 0.0, false);
        // The step after contact decays the trace toward the clear reading.
    }
    let mean = traces.iter().sum::<f64>() / 3.0;
    assert_eq!(c.state().lead_count, 3);
    assert!((c.state().lead_level - mean).abs() < 1e-12);
}

#[test]
fn learning_off_or_a_adapt_zero_keep_a_fixed() {
    for (a_adapt, learning) in [(1.7, false), (0.0, true)] {
        let mut c = controller(a_adapt);
        c.set_learning(learning);
        for _ in 0..3 {
            for _ in 0..10 {
                step(&mut c, 400.0, false);
            }
            step(&mut c, 1023.0, true);
        }
        step(&mut c, 300.0, false);
        assert_eq!(
            c.state().lead_count,
            0,
            "a_adapt {a_adapt}, learning {learning}"
        );
        assert!((c.stm()[2] - eq1_alone(300.0 / 1023.0, 1.0)).abs() < 1e-12);
    }
}

#[test]
fn the_light_css_keep_a() {
    let mut c = controller(1.7);
    for _ in 0..10 {
        step(&mut c, 500.0, false);
    }
    step(&mut c, 1023.0, true);
    // One bright light CS (0 of 500 is the brightest): x = I / (a + I).
    let mut light = DARK;
    light[3] = 0.0;
    c.step(&khepera(CLEAR, light, false, 0.0)).unwrap();
    assert!((c.stm()[8 + 3] - eq1_alone(1.0, 1.0)).abs() < 1e-12);
}

#[test]
fn a_snapshot_from_before_a_adapt_loads_with_a_until_its_next_collision() {
    let mut c = controller(1.7);
    for _ in 0..10 {
        step(&mut c, 500.0, false);
    }
    step(&mut c, 1023.0, true);
    let mut v = serde_json::to_value(c.snapshot()).unwrap();
    let state = v["state"].as_object_mut().unwrap();
    for k in ["lead", "lead_level", "lead_count"] {
        assert!(state.remove(k).is_some(), "{k} is saved");
    }
    let snap: Snapshot = serde_json::from_value(v).unwrap();
    let mut old = Controller::from_snapshot(snap).unwrap();
    assert_eq!(old.state().lead_count, 0);
    step(&mut old, 300.0, false);
    assert!((old.stm()[2] - eq1_alone(300.0 / 1023.0, 1.0)).abs() < 1e-12);
}

#[test]
fn a_adapt_is_checked() {
    for (a_adapt, decay) in [(-1.0, 0.9), (f64::NAN, 0.9), (1.7, 1.0), (1.7, -0.1)] {
        let p = Params {
            a_adapt,
            a_adapt_decay: decay,
            ..Params::default()
        };
        assert!(p.validate().is_err(), "{a_adapt} {decay}");
    }
}

#[test]
fn a_state_whose_lead_is_outside_0_to_1_is_refused() {
    let mut c = controller(1.7);
    step(&mut c, 500.0, false);
    for (field, bad) in [("lead", -0.5), ("lead_level", 3.0)] {
        let mut v = serde_json::to_value(c.snapshot()).unwrap();
        v["state"][field] = serde_json::json!(bad);
        let snap: Snapshot = serde_json::from_value(v).unwrap();
        let e = Controller::from_snapshot(snap).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
