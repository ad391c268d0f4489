//! Collisions and coverage of the hand-wired Braitenberg avoider over 10 starts:
//! `cargo run --release -p operant-sim --example braitenberg [khepera|pioneer]`.
use operant_sim::{Body, Scenario, braitenberg};
fn main() {
    let robot = std::env::args().nth(1).unwrap_or_else(|| "khepera".into());
    let (body, sc) = match robot.as_str() {
        "pioneer" => (Body::pioneer(), Scenario::builtin("pioneer_lab").unwrap()),
        _ => (
            Body::khepera(),
            Scenario::builtin("khepera_cluttered").unwrap(),
        ),
    };
    for seed in 1..=10u64 {
        let e = braitenberg::evaluate(&body, &sc, 500, seed);
        println!(
            "seed {seed}: collision steps {} cells {}",
            e.collision_steps, e.cells
        );
    }
}
