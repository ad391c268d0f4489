//! The model's own inputs from files and the wire: Params (TOML, JSON) and
//! controller snapshots, each followed by controller steps.

use crate::bytes::Bytes;
use operant_core::{Controller, Params, SensorFrame, SensorLayout, Snapshot, Wheels};

/// Params from TOML (first byte even) or JSON (odd): what validates must
/// make a controller that steps.
pub fn params(data: &[u8]) {
    let Some((&sel, text)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(text) else {
        return;
    };
    let p: Result<Params, String> = if sel % 2 == 0 {
        toml::from_str(text).map_err(|e| e.to_string())
    } else {
        serde_json::from_str(text).map_err(|e| e.to_string())
    };
    let Ok(p) = p else { return };
    if p.validate().is_err() {
        return;
    }
    let mut c = Controller::new(p, SensorLayout::khepera(), Wheels::khepera())
        .expect("validated Params make a controller");
    drive(&mut c, &mut Bytes(&[]), 20);
}

/// A controller snapshot (JSON, as the store, the FMU state and the zenoh
/// service's state files hold it): what restores must step and snapshot
/// again to a state that restores.
pub fn snapshot(data: &[u8]) {
    let Ok(s) = serde_json::from_slice::<Snapshot>(data) else {
        return;
    };
    let Ok(mut c) = Controller::from_snapshot(s) else {
        return;
    };
    drive(&mut c, &mut Bytes(data), 10);
    Controller::from_snapshot(c.snapshot()).expect("a stepped controller's snapshot restores");
}

/// `n` steps of `c` with readings from `b` (or a sweep when it runs out).
pub fn drive(c: &mut Controller, b: &mut Bytes, n: usize) {
    let (np, nl) = (c.layout().proximity.len(), c.layout().light.len());
    for k in 0..n {
        let f = SensorFrame {
            proximity: (0..np)
                .map(|i| f64::from(b.u16() % 1100) + ((k + i) % 7) as f64 * 50.0)
                .collect(),
            light: (0..nl).map(|_| f64::from(b.u16() % 600)).collect(),
            collision: k % 5 == 4 || b.u8().is_multiple_of(9),
            target_angle: f64::from(b.u8()) / 40.0 - 3.2,
        };
        let _ = c.step(&f);
    }
}
