//! Profile helper: N Khepera controller steps on a fixed frame stream.
use operant_core::{Controller, Params, SensorFrame, SensorLayout, Wheels};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let mut c = Controller::new(
        Params::default(),
        SensorLayout::khepera(),
        Wheels::khepera(),
    )
    .unwrap();
    let frames: Vec<SensorFrame> = (0..400)
        .map(|t| {
            let near = (t % 40) as f64 / 40.0;
            let side = (t / 40) % 8;
            SensorFrame {
                proximity: (0..8)
                    .map(|i| {
                        if i == side {
                            1023.0 * near
                        } else {
                            (i * 7 % 5) as f64 * 10.0
                        }
                    })
                    .collect(),
                light: (0..8)
                    .map(|i| 450.0 - (t as f64 * 0.1 + i as f64).sin() * 40.0)
                    .collect(),
                collision: t % 40 == 39,
                target_angle: if std::env::var("GOAL").is_ok() {
                    (t as f64 * 0.37).sin()
                } else {
                    0.0
                },
            }
        })
        .collect();
    let mut acc = 0.0;
    for k in 0..n {
        acc += c.step(&frames[k % frames.len()]).unwrap().omega;
    }
    println!("{acc}");
}
