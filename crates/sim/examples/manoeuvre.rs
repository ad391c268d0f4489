//! Contacts during section 5's get-free manoeuvre, the sensed one against the
//! blind one (back a body diameter whatever the sensors say), in the same run:
//! `cargo run --release -p operant-sim --example manoeuvre [ROBOT] [TRIALS] [COLLISIONS]`.
//! Each trial trains from zero weights with the Fig 11 protocol until its
//! training collisions; printed per manoeuvre: training cycles, manoeuvre
//! cycles, contacts during the manoeuvre (and their share of the training
//! cycles), and the median collision steps per 500 of the last evaluation.
use operant_core::Params;
use operant_sim::learning_curve::{self, Config};
use operant_sim::training::Manoeuvre;
use operant_sim::{Body, Scenario};

fn main() {
    let mut a = std::env::args().skip(1);
    let robot = a.next().unwrap_or_else(|| "khepera".into());
    let trials: usize = a.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let collisions: usize = a.next().and_then(|s| s.parse().ok()).unwrap_or(80);
    let (body, scenario) = match robot.as_str() {
        "pioneer" => (Body::pioneer(), "pioneer_lab"),
        _ => (Body::khepera().proximity_only(), "khepera_cluttered"),
    };
    let sc = Scenario::builtin(scenario).expect("shipped scenario");
    println!("{robot} in {scenario}, {trials} trials of {collisions} training collisions");
    for m in [Manoeuvre::Blind, Manoeuvre::Sensed] {
        let cfg = Config {
            trials,
            max_collisions: collisions,
            manoeuvre: m,
            ..Config::default()
        };
        let (curve, runs) = learning_curve::run(&Params::default(), &body, &sc, &cfg);
        let sum = |f: fn(&operant_core::TrainCounts) -> u64| -> u64 {
            runs.iter().map(|t| f(&t.counts)).sum()
        };
        let (cycles, man, contacts) = (
            sum(|c| c.cycles),
            sum(|c| c.manoeuvre_cycles),
            sum(|c| c.manoeuvre_contacts),
        );
        let last = curve.points.last().expect("points");
        println!(
            "{m:?}: {cycles} training cycles, {man} manoeuvre cycles, {contacts} in contact \
             ({:.1}% of training cycles); collision steps per 500 at {}: median {}, cells {}",
            100.0 * contacts as f64 / cycles.max(1) as f64,
            last.training_collisions,
            last.median,
            last.cells
        );
    }
}
