//! Trace a light-trained Khepera following the moving light (Fig 15), step by step:
//! `cargo run --release -p operant-sim --example follow_trace [seed] [steps] [params TOML]`.
use operant_sim::training::Driver;
use operant_sim::{Body, Scenario, World, approach};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let steps: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(300);
    let params: operant_core::Params = a
        .get(3)
        .map(|s| toml::from_str(s).expect("params TOML"))
        .unwrap_or_default();
    let body = Body::khepera();
    let still = Scenario::builtin("khepera_light").unwrap();
    let moving = Scenario::builtin("khepera_moving_light").unwrap();
    if std::env::var("SUMMARY").is_ok() {
        // reproduce's numbers: seeds seed..seed+5.
        let f: Vec<(f64, usize)> = operant_sim::par::map(5, |t| {
            let s = seed + t as u64;
            let (ctl, _) = approach::train(&params, &body, &still, approach::TRAIN_STEPS, s);
            let t = approach::tests(&ctl, &body, &still, &moving, s);
            (t.follow, t.reach.reached)
        });
        let mut m: Vec<f64> = f.iter().map(|x| x.0).collect();
        m.sort_by(f64::total_cmp);
        println!("follow median {:.3} per trial {:?}", m[2], f);
        return;
    }
    let (ctl, rewards) = approach::train(&params, &body, &still, approach::TRAIN_STEPS, seed);
    let st = ctl.state();
    let n = params.nodes;
    let np = ctl.layout().proximity.len();
    println!("rewards {rewards}");
    for i in 0..st.z_pleasure.len() {
        let col: Vec<String> = st.zm_pleasure.as_slice()[i * n..(i + 1) * n]
            .iter()
            .map(|v| format!("{v:+.2}"))
            .collect();
        println!(
            "cs{i} z_pl {:.2} z_fear {:.2} zm {}",
            st.z_pleasure[i],
            st.z_fear[i],
            col.join(" ")
        );
    }
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), &moving, seed + 7);
    let mut d = Driver::default();
    let mut sum = 0.0;
    for k in 0..steps {
        let (cmd, col) = d.step(&mut c, &mut world, 0.0);
        let l = world.light_positions()[0];
        let (dx, dy) = (l.x - world.pose.x, l.y - world.pose.y);
        let bearing = (dy.atan2(dx) - world.pose.theta).to_degrees();
        let bearing = (bearing + 540.0).rem_euclid(360.0) - 180.0;
        let dist = approach::light_distance(&world);
        sum += dist;
        let x: Vec<String> = c.stm()[np..].iter().map(|v| format!("{v:.2}")).collect();
        println!(
            "{k:4} d {dist:.3} brg {bearing:+4.0} xl [{}] pl {:+.3} fear {:+.3} j {} om {:+.2} col {col}",
            x.join(" "),
            cmd.pleasure,
            cmd.fear,
            cmd.winner,
            cmd.omega
        );
    }
    println!("mean distance {:.3}", sum / steps as f64);
}
