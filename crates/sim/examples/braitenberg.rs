//! Collisions and coverage of the hand-wired Braitenberg avoider over 20
//! starts, those of trials 1-20's evaluation at 80 training collisions:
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
    for trial in 1..=20u64 {
        let seed = operant_sim::learning_curve::eval_seed(trial, 80);
        let e = braitenberg::evaluate(&body, &sc, 500, seed);
        println!(
            "trial {trial}: collision steps {} cells {}",
            e.collision_steps, e.cells
        );
    }
}
