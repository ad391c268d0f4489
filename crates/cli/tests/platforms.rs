//! One description per platform: `bodies/*.toml`. Edits nothing; asserts
//! that every door's facts for the built-in robots are the body file's:
//! the FMU variants' sensor inputs, the zenoh layout presets, the links'
//! defaults (control period and the explore protocol's `[door]`), and
//! core's layout constructors (which the model's tests and benches use).

use operant_core::{Polarity, SensorLayout, Wheels};
use operant_fmu::vars::Value;
use operant_link::Defaults;
use operant_sim::Body;
use std::time::Duration;

/// The layout a door gets for `body` with every sensor in use.
fn full(body: &Body) -> (SensorLayout, Wheels) {
    body.clone().all_sensors().layout()
}

#[test]
fn core_s_layouts_are_the_body_files() {
    assert_eq!(
        full(&Body::khepera()),
        (SensorLayout::khepera(), Wheels::khepera())
    );
    assert_eq!(
        full(&Body::pioneer()),
        (SensorLayout::pioneer(), Wheels::pioneer())
    );
}

#[test]
fn the_zenoh_presets_are_the_body_files() {
    use operant_zenoh::service::preset;
    assert_eq!(preset("khepera"), Some(full(&Body::khepera())));
    assert_eq!(preset("pioneer"), Some(full(&Body::pioneer())));
    // The paper's six front sensors: the body file's `used_*`.
    assert_eq!(preset("khepera6"), Some(Body::khepera().layout()));
}

#[test]
fn the_link_defaults_are_the_body_files() {
    for (d, body) in [
        (Defaults::khepera("k"), Body::khepera()),
        (Defaults::pioneer("p"), Body::pioneer()),
    ] {
        let door = body.door.expect("a built-in body has a [door]");
        assert_eq!(d.period, Duration::from_secs_f64(body.dt), "{}", body.name);
        assert_eq!(
            (d.escape_back, d.node_time, d.turn_speed),
            (door.escape_back, door.node_time, door.turn_speed),
            "{}",
            body.name
        );
    }
    let p = operant_link::platform::pioneer();
    let b = Body::pioneer();
    assert_eq!(
        (p.wheel_base, p.cruise_speed, p.max_wheel_speed),
        (b.wheel_base, b.cruise_speed, b.max_wheel_speed)
    );
    // The links' sonar flags (--max-range, --min-range): the CS full scale.
    let (layout, _) = full(&b);
    assert_eq!(
        layout.proximity[0],
        Polarity::Range {
            max: p.range_full_scale_mm()
        }
    );
}

#[test]
fn the_fmu_variants_inputs_are_the_body_files() {
    let variants = operant_fmu::controller::descriptions();
    for (id, body) in operant_fmu::controller::VARIANTS {
        let b = operant_fmu::controller::body(body);
        let (layout, _) = full(&b);
        let d = variants
            .iter()
            .find(|d| d.header.model_identifier == id)
            .expect("a description per variant");
        let inputs = |group: &str| -> Vec<f64> {
            d.vars
                .iter()
                .filter(|v| v.name.starts_with(&format!("{group}[")))
                .map(|v| match v.start {
                    Value::Real(x) => x,
                    _ => f64::NAN,
                })
                .collect()
        };
        // A range CS starts at its full scale (nothing near), an IR at 0;
        // a light CS at its dark reading.
        let start = |p: &Polarity| match p {
            Polarity::Range { max } => *max,
            Polarity::Proximity { .. } => 0.0,
        };
        let expect_prox: Vec<f64> = layout.proximity.iter().map(start).collect();
        let expect_light: Vec<f64> = layout.light.iter().map(start).collect();
        assert_eq!(inputs("proximity"), expect_prox, "{id}");
        assert_eq!(inputs("light"), expect_light, "{id}");
    }
}
