//! Run N Braitenberg robot-steps in the cluttered arena (for profiling):
//! `cargo run --release -p operant-sim --example steps [N]`.
use operant_core::SensorFrame;
use operant_sim::{Body, Scenario, World, braitenberg};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let body = Body::khepera();
    let sc = Scenario::builtin("khepera_cluttered").unwrap();
    let (layout, _) = body.layout();
    let h = body.used_headings();
    let mut w = World::new(body.clone(), &sc, 1);
    let mut f = SensorFrame::default();
    let mut p = Vec::new();
    let t = std::time::Instant::now();
    let mut hits = 0;
    for _ in 0..n {
        w.sense(&mut f);
        braitenberg::normalised(&f, &layout, &mut p);
        let (l, r) = braitenberg::wheels(&p, &h, body.cruise_speed);
        if w.drive(l, r) {
            hits += 1;
            w.free();
        }
    }
    let s = t.elapsed().as_secs_f64();
    println!(
        "{n} steps in {s:.3} s: {:.0} steps/s ({hits} collisions)",
        n as f64 / s
    );
}
