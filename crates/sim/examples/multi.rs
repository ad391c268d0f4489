//! Quick look at multi-drive and target reaching.
use operant_sim::{Body, Scenario, learning_curve, multi_drive, target};
fn main() {
    let params = operant_core::Params::default();
    let body = Body::khepera();
    let sc = Scenario::builtin("khepera_lights").unwrap();
    for seed in 1..4 {
        let (cps, _) = multi_drive::run(&params, &body, &sc, &[2000, 5000, 10000, 20000, 40000], 500, seed);
        for c in cps { print!("{}:{}c/{}r col {} near {} | ", c.training_steps, c.training_collisions, c.rewards, c.collision_steps, c.near_light_steps); }
        println!();
    }
    let clut = Scenario::builtin("khepera_cluttered").unwrap();
    let t = learning_curve::trial(&params, &body, &clut, &Default::default(), 1);
    let untrained = learning_curve::trial(&params, &body, &clut, &learning_curve::Config { max_collisions: 0, ..Default::default() }, 1);
    let (mut r, mut r0, mut c, mut c0) = (0, 0, 0, 0);
    for s in 0..20 {
        let g = target::random_goal(&body, &clut, s);
        let a = target::run(&t.controller, &body, &clut, g, 3000, 0.03, s + 50);
        let b = target::run(&untrained.controller, &body, &clut, g, 3000, 0.03, s + 50);
        r += a.steps.is_some() as usize; r0 += b.steps.is_some() as usize;
        c += a.collision_steps; c0 += b.collision_steps;
    }
    println!("target trained {r}/20 collisions {c}; untrained {r0}/20 collisions {c0}");
}
