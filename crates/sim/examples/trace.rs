//! Every step of one Fig 11 evaluation, to see a contact as the controller
//! saw it: `cargo run --release -p operant-sim --example trace ROBOT SEED AT
//! [FROM TO] [params TOML]` (ROBOT khepera, pioneer or epuck; the trial of
//! `SEED` evaluated after `AT` training collisions, steps `FROM..TO`, all
//! by default). One line per step: pose (m, m, degrees), winner, fear,
//! wheels (m/s), the frame's collision UCS, the contact after the move, the
//! CSs' x and the raw ranges; first the fear population's learned columns
//! (zm, one line per CS) and the drive weights z.
use operant_sim::training::Driver;
use operant_sim::{World, learning_curve};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: usize| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let robot = a.get(1).map_or("khepera", String::as_str);
    let (seed, at) = (arg(2, 1) as u64, arg(3, 50));
    let (from, to) = (arg(4, 0), arg(5, usize::MAX));
    let params: operant_core::Params = a
        .get(6)
        .map(|s| toml::from_str(s).expect("params TOML"))
        .unwrap_or_default();
    let (body, sc) = learning_curve::robot(robot).expect("the robot: khepera, pioneer or epuck");
    let body = body.proximity_only();
    let cfg = learning_curve::Config {
        trials: 1,
        seed,
        keep_checkpoints: true,
        ..Default::default()
    };
    let t = learning_curve::trial(&params, &body, &sc, &cfg, seed);
    let Some(ctl) = t.checkpoints.get(at / cfg.eval_every) else {
        eprintln!("trace: no checkpoint at {at} training collisions");
        std::process::exit(2);
    };
    let mut c = ctl.clone();
    c.set_learning(false);
    let np = c.layout().proximity.len();
    let nodes = c.params().nodes;
    let f = |v: &[f64], p: usize| {
        v.iter()
            .map(|x| format!("{x:.p$}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for (i, col) in c
        .state()
        .zm_fear
        .as_slice()
        .chunks(nodes)
        .take(np)
        .enumerate()
    {
        println!("zm cs{i}: {}", f(col, 2));
    }
    println!("z_fear: {}", f(&c.state().z_fear.as_slice()[..np], 2));
    let mut world = World::new(body.clone(), &sc, learning_curve::eval_seed(seed, at));
    let mut d = Driver::default();
    let mut steps = 0;
    for i in 0..cfg.eval_steps {
        let p = world.pose;
        // The raw ranges from a copy of the world, so the run's noise is untouched.
        let mut raw = operant_core::SensorFrame::default();
        world.clone().sense(&mut raw);
        let (cmd, contact) = d.step(&mut c, &mut world, 0.0);
        steps += usize::from(contact);
        if (from..to).contains(&i) {
            println!(
                "{i:3} ({:.3}, {:.3}, {:5.0}) w{} fear {:.2} v({:+.3}, {:+.3}) ucs {} contact {} x [{}] raw [{}]",
                p.x,
                p.y,
                p.theta.to_degrees(),
                cmd.winner,
                cmd.fear,
                cmd.wheel_left,
                cmd.wheel_right,
                u8::from(c.state().last_collision),
                u8::from(contact),
                f(&c.cs_activity()[..np], 2),
                f(&raw.proximity, 0)
            );
        }
    }
    println!("collision steps {steps}");
}
