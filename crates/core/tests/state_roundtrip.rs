//! Learned state survives save and load: continuing is bit-identical to never
//! having stopped.

mod common;
use common::Xorshift;
use operant_core::{Controller, Params, SensorLayout, Snapshot, Wheels};

fn bits(c: &operant_core::MotorCommand) -> [u64; 7] {
    [
        c.omega.to_bits(),
        c.wheel_left.to_bits(),
        c.wheel_right.to_bits(),
        c.winner as u64,
        c.fear.to_bits(),
        c.pleasure.to_bits(),
        c.hunger.to_bits(),
    ]
}

#[test]
fn snapshot_mid_learning_then_10000_identical_steps() {
    let params = Params {
        hunger_cycle: true,
        ..Params::default()
    };
    let mut a = Controller::new(params, SensorLayout::khepera(), Wheels::khepera()).unwrap();
    let mut g = Xorshift(42);
    for t in 0..5000 {
        a.step(&g.khepera_frame(t)).unwrap();
    }
    assert!(
        a.state().zm_fear.iter().any(|&z| z < 0.0),
        "learned something"
    );
    let json = serde_json::to_string(&a.snapshot()).unwrap();
    let snap: Snapshot = serde_json::from_str(&json).unwrap();
    let mut b = Controller::from_snapshot(snap).unwrap();
    assert_eq!(a.state(), b.state());
    for t in 5000..15000 {
        let f = g.khepera_frame(t);
        assert_eq!(
            bits(&a.step(&f).unwrap()),
            bits(&b.step(&f).unwrap()),
            "step {t}"
        );
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn params_round_trip_through_toml_and_json() {
    let p = Params {
        hunger_cycle: true,
        nodes: 11,
        ..Params::default()
    };
    let t = toml::to_string(&p).unwrap();
    assert_eq!(toml::from_str::<Params>(&t).unwrap(), p);
    let j = serde_json::to_string(&p).unwrap();
    assert_eq!(serde_json::from_str::<Params>(&j).unwrap(), p);
    // Missing fields take defaults; unknown ones are refused with their name.
    assert_eq!(toml::from_str::<Params>("nodes = 11").unwrap().nodes, 11);
    let err = toml::from_str::<Params>("nodez = 11")
        .unwrap_err()
        .to_string();
    assert!(err.contains("nodez"), "{err}");
}

#[test]
fn mismatched_or_foreign_states_are_refused() {
    let c = Controller::new(
        Params::default(),
        SensorLayout::khepera(),
        Wheels::khepera(),
    )
    .unwrap();
    let state = c.state().clone();
    let e = Controller::from_state(
        Params::default(),
        SensorLayout::pioneer(),
        Wheels::pioneer(),
        state.clone(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("CSs"), "{e}");
    let mut old = c.snapshot();
    old.version = 99;
    assert!(
        Controller::from_snapshot(old)
            .unwrap_err()
            .to_string()
            .contains("version")
    );
    let mut other = c.snapshot();
    other.format = "something-else".into();
    assert!(Controller::from_snapshot(other).is_err());
    let mut nan = state;
    nan.z_fear[0] = f64::NAN;
    assert!(
        Controller::from_state(
            Params::default(),
            SensorLayout::khepera(),
            Wheels::khepera(),
            nan
        )
        .is_err()
    );
}

#[test]
fn reset_forgets_everything() {
    let mut c = Controller::new(
        Params::default(),
        SensorLayout::khepera(),
        Wheels::khepera(),
    )
    .unwrap();
    let fresh = c.state().clone();
    let mut g = Xorshift(3);
    for t in 0..2000 {
        c.step(&g.khepera_frame(t)).unwrap();
    }
    assert_ne!(&fresh, c.state());
    c.reset();
    assert_eq!(&fresh, c.state());
}
