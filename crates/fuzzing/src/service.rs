//! The zenoh service without the network: sense frames in JSON or CBOR, as
//! any robot may publish them, each answered (a controller step when it
//! parses).

use operant_zenoh::service::{Config, Format, Service};

/// Up to 16 frames separated by NUL bytes, in JSON (first byte even) or CBOR (odd),
/// from two robots, a tenth of a second apart; control operations too.
pub fn zenoh_sense(data: &[u8]) {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    let format = if sel % 2 == 0 {
        Format::Json
    } else {
        Format::Cbor
    };
    let mut s = Service::new(Config {
        max_robots: 2,
        ..Config::default()
    });
    for (k, frame) in rest.split(|&b| b == 0).take(16).enumerate() {
        let robot = if k % 3 == 2 { "b" } else { "a" };
        let now = k as f64 * 0.1;
        let _ = s.on_sense_as(robot, frame, format, now);
        if frame.first() == Some(&b'!') {
            let op = String::from_utf8_lossy(&frame[1..]);
            let _ = s.control(robot, &op);
        }
        let _ = s.watchdog(now);
        let _ = s.status(robot, now);
    }
    let _ = s.snapshots();
    let _ = s.forget(1e6);
}
