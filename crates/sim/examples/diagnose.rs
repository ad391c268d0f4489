//! Why trained robots stay in contact in Fig 11's evaluation:
//! `cargo run --release -p operant-sim --example diagnose [khepera|pioneer|epuck] [trials] [params TOML]`.
//! Environment: `SEED` (first seed, 1), `FROM` (first checkpoint, 50),
//! `OVER` (collision steps per 500 that count as a wedge, 25). One line per
//! evaluation over `OVER`: where the longest contact was, the CSs, which
//! nodes won, the fear drive, the conditioned input per node, how far the
//! robot got, and the map weights' change since the checkpoint before.
use operant_sim::diagnose::{self, Kind};
use operant_sim::learning_curve;

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let robot = a.get(1).map_or("khepera", String::as_str);
    let trials = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let params: operant_core::Params = a
        .get(3)
        .map(|s| toml::from_str(s).expect("params TOML"))
        .unwrap_or_default();
    let (body, sc) = learning_curve::robot(robot).expect("the robot: khepera, pioneer or epuck");
    let body = body.proximity_only();
    let cfg = learning_curve::Config {
        trials,
        seed: env("SEED", 1),
        ..Default::default()
    };
    let from = env("FROM", 50) as usize;
    let f = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:+.2}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut kinds = std::collections::BTreeMap::new();
    let all = diagnose::wedges(&params, &body, &sc, &cfg, env("OVER", 25) as usize);
    for w in all.iter().filter(|w| w.training_collisions >= from) {
        *kinds.entry(format!("{:?}", w.kind)).or_insert(0) += 1;
        println!(
            "seed {} at {}: {} steps in {} contacts, longest {} from step {} at ({:.3}, {:.3}, {:.0} deg), {:?}: moved {:.3} m, fear {:.2}, flips {}\n  x [{}]\n  winners {:?}\n  conditioned [{}]\n  |dzm| since the checkpoint before [{}]",
            w.seed,
            w.training_collisions,
            w.collision_steps,
            w.contacts,
            w.longest,
            w.start,
            w.pose.x,
            w.pose.y,
            w.pose.theta.to_degrees(),
            w.kind,
            w.moved,
            w.fear,
            w.flips,
            f(&w.sensors),
            w.winners,
            f(&w.inhibition),
            f(&w.weight_change),
        );
    }
    let _ = Kind::Other;
    println!(
        "{robot}: {} evaluations over the threshold from {from} training collisions: {kinds:?}",
        all.iter().filter(|w| w.training_collisions >= from).count()
    );
}
