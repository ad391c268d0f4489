//! Quick look at approach: `cargo run --release -p operant-sim --example approach [steps] [params]`.
use operant_sim::{Body, Scenario, approach};
fn main() {
    let steps = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let params: operant_core::Params = std::env::args()
        .nth(2)
        .map(|s| toml::from_str(&s).expect("params TOML"))
        .unwrap_or_default();
    let body = Body::khepera();
    let sc = Scenario::builtin("khepera_light").unwrap();
    let mv = Scenario::builtin("khepera_moving_light").unwrap();
    for seed in 1..4 {
        let (ctl, rewards) = approach::train(&params, &body, &sc, steps, seed);
        let untrained = approach::train(&params, &body, &sc, 0, seed).0;
        let r = approach::reach(&ctl, &body, &sc, 20, 3000, 0.05, 100);
        let r0 = approach::reach(&untrained, &body, &sc, 20, 3000, 0.05, 100);
        let (f, _) = approach::follow(&ctl, &body, &mv, 500, 3000, 7);
        let (f0, _) = approach::follow(&untrained, &body, &mv, 500, 3000, 7);
        let zp = &ctl.state().zm_pleasure;
        println!("seed {seed} rewards {rewards} reach {}/{} (untrained {}) follow {f:.3} (untrained {f0:.3})", r.reached, r.starts, r0.reached);
        for j in 0..zp.nrows() {
            let row: Vec<String> = (0..zp.ncols()).map(|i| format!("{:5.2}", zp[(j, i)])).collect();
            println!("  {j} {}", row.join(" "));
        }
    }
}
