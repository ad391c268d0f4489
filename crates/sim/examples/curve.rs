//! Print a Fig 11 learning curve with coverage and Fig 12 selectivity:
//! `cargo run --release -p operant-sim --example curve [khepera|pioneer] [trials] [params.toml]`.
use operant_sim::{Body, Scenario, fig12, learning_curve};
fn main() {
    let robot = std::env::args().nth(1).unwrap_or_else(|| "khepera".into());
    let trials = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let params: operant_core::Params = std::env::args()
        .nth(3)
        .map(|s| toml::from_str(&s).expect("params TOML"))
        .unwrap_or_default();
    let (body, sc) = match robot.as_str() {
        "pioneer" => (Body::pioneer(), Scenario::builtin("pioneer_lab").unwrap()),
        _ => (
            Body::khepera(),
            Scenario::builtin("khepera_cluttered").unwrap(),
        ),
    };
    let cfg = learning_curve::Config {
        trials,
        forced: std::env::var("UNFORCED").is_err(),
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let (c, tr) = learning_curve::run(&params, &body, &sc, &cfg);
    let line: Vec<String> = c
        .points
        .iter()
        .map(|p| {
            format!(
                "{}:{}/{}/c{}",
                p.training_collisions, p.median, p.max, p.cells
            )
        })
        .collect();
    println!("{}", line.join(" "));
    let h = body.used_headings();
    let sel: Vec<String> = tr
        .iter()
        .map(|t| format!("{:.2}", fig12::selectivity(t.controller.state(), &h)))
        .collect();
    let all = tr
        .iter()
        .filter(|t| fig12::every_side_cs_selective(t.controller.state(), &h))
        .count();
    println!("selectivity {} all-side {all}/{}", sel.join(" "), tr.len());
    eprintln!("{:?}", t.elapsed());
}
