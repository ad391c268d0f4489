//! Trace a trained Khepera's evaluation run step by step (diagnostics for Fig 13):
//! `cargo run --release -p operant-sim --example wander_trace [seed] [steps] [params TOML]`.
use operant_sim::training::Driver;
use operant_sim::{Body, Scenario, World, learning_curve};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let steps: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let params: operant_core::Params = a
        .get(3)
        .map(|s| toml::from_str(s).expect("params TOML"))
        .unwrap_or_default();
    let body = Body::khepera().proximity_only();
    let sc = Scenario::builtin("khepera_cluttered").unwrap();
    let cfg = learning_curve::Config {
        trials: 1,
        seed,
        ..Default::default()
    };
    let tr = learning_curve::trial(&params, &body, &sc, &cfg, seed);
    let st = tr.controller.state();
    let n = params.nodes;
    println!(
        "omega per node: {:?}",
        (0..n)
            .map(|j| (tr.controller.geometry().eq10_angular_velocity(j) * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    for i in 0..6 {
        let col: Vec<String> = st.zm_fear.as_slice()[i * n..(i + 1) * n]
            .iter()
            .map(|v| format!("{v:+.2}"))
            .collect();
        println!(
            "cs{i} z_fear {:.2} zm {}",
            st.z_fear.as_slice()[i],
            col.join(" ")
        );
    }
    let mut c = tr.controller.clone();
    c.set_learning(false);
    let mut world = World::new(
        body.clone(),
        &sc,
        seed.wrapping_mul(1_000_003).wrapping_add(80),
    );
    let mut d = Driver::default();
    let mut cells = std::collections::BTreeSet::new();
    for k in 0..steps {
        let (cmd, col) = d.step(&mut c, &mut world, 0.0);
        let x: Vec<String> = c.stm()[..6].iter().map(|v| format!("{v:.3}")).collect();
        cells.insert((
            (world.pose.x / 0.07).floor() as i64,
            (world.pose.y / 0.07).floor() as i64,
        ));
        println!(
            "{k:4} ({:.3},{:.3},{:+4.0}) x [{}] fear {:+.3} j {} om {:+.2} col {}",
            world.pose.x,
            world.pose.y,
            world.pose.theta.to_degrees(),
            x.join(" "),
            cmd.fear,
            cmd.winner,
            cmd.omega,
            col as u8
        );
    }
    println!("cells {}", cells.len());
}
