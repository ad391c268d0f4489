//! Print a Fig 11 learning curve with coverage and Fig 12 selectivity:
//! `cargo run --release -p operant-sim --example curve [khepera|pioneer] [trials] [params TOML text]`.
//! Environment: `SEED` (first seed, 1), `NODE_LIMIT` (steps per node, 0: 1 s),
//! `FORCED` (training executes the node), `LIGHTS` (keep the Khepera's light
//! CSs), `ALL` (every sensor of the body), `EXPLORE` (the links' explore
//! protocol, `Config::explore`), `BLIND` (the blind get-free manoeuvre), `SUMMARY` (a one-line count of trials meeting the bars), `AT=K` (each
//! trial's collision steps at K training collisions).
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
    let body = if std::env::var("ALL").is_ok() {
        body.all_sensors()
    } else {
        body
    };
    let body = if std::env::var("LIGHTS").is_ok() {
        body
    } else {
        body.proximity_only()
    };
    let cfg = learning_curve::Config {
        trials,
        forced: std::env::var("FORCED").is_ok(),
        seed: std::env::var("SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1),
        node_time_limit: std::env::var("NODE_LIMIT")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0),
        manoeuvre: if std::env::var("BLIND").is_ok() {
            operant_sim::training::Manoeuvre::Blind
        } else {
            operant_sim::training::Manoeuvre::Sensed
        },
        ..Default::default()
    };
    let cfg = if std::env::var("EXPLORE").is_ok() {
        cfg.explore(&body, &sc)
    } else {
        cfg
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
    if let Ok(k) = std::env::var("AT") {
        // AT=K: each trial's collision steps per 500 at K training collisions.
        let k: usize = k.parse().expect("AT=training collisions");
        let at: Vec<String> = c
            .trials
            .iter()
            .map(|t| {
                t.get(k / cfg.eval_every)
                    .map_or("-".into(), |e| e.collision_steps.to_string())
            })
            .collect();
        println!("at {k}: {}", at.join(" "));
    }
    if std::env::var("SUMMARY").is_ok() {
        let at = |k: usize| -> Vec<usize> {
            c.trials
                .iter()
                .map(|t| t.get(k).map_or(500, |e| e.collision_steps))
                .collect()
        };
        let (a50, a80) = (at(50 / cfg.eval_every), at(80 / cfg.eval_every));
        let ok50 = a50.iter().filter(|&&v| v <= 10).count();
        let ok80 = a80.iter().filter(|&&v| v <= 25).count();
        let pos = tr
            .iter()
            .filter(|t| fig12::selectivity(t.controller.state(), &h) > 0.0)
            .count();
        let mut cells: Vec<usize> = c
            .trials
            .iter()
            .map(|t| t.last().map_or(0, |e| e.cells))
            .collect();
        cells.sort();
        println!(
            "SUMMARY <=10@50 {ok50}/{n} <=25@80 {ok80}/{n} sel>0 {pos}/{n} all-side {all}/{n} cells@80 median {}",
            cells[cells.len() / 2],
            n = tr.len()
        );
    }
    eprintln!("{:?}", t.elapsed());
}
