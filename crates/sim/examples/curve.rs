//! Print a Fig 11 learning curve with coverage and Fig 12 selectivity:
//! `cargo run --release -p operant-sim --example curve [khepera|pioneer|epuck] [trials] [params TOML text]`.
//! Environment: `SEED` (first seed, 1), `NODE_LIMIT` (steps per node, 0: 1 s),
//! `DESIRED` (training only desires the node; the default executes it), `LIGHTS` (keep the Khepera's light
//! CSs), `ALL` (every sensor of the body), `EXPLORE` (the links' explore
//! protocol, `Config::explore`), `BLIND` (the blind get-free manoeuvre), `SUMMARY` (a one-line count of trials meeting the bars, Fig 11's
//! bars over the first five, and at 60 training collisions the Fig 13
//! numbers), `WANDER` (with `SUMMARY`: Fig 13 as a user runs it, the get-free
//! manoeuvre on contact, against the Braitenberg avoider), `AT=K` (each
//! trial's collision steps at K training collisions), `LEVEL` (the median
//! learned `a_adapt` level over trials).
use operant_sim::{fig12, learning_curve};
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
    let (body, sc) = learning_curve::robot(&robot).expect("the robot: khepera, pioneer or epuck");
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
        forced: std::env::var("DESIRED").is_err(),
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
    if std::env::var("LEVEL").is_ok() {
        let mut l: Vec<f64> = tr.iter().map(|t| t.controller.state().lead_level).collect();
        l.sort_by(f64::total_cmp);
        println!(
            "lead_level median {:.3} range {:.3}-{:.3}",
            l[l.len() / 2],
            l[0],
            l[l.len() - 1]
        );
    }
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
    if std::env::var("CHECK").is_ok() {
        // Issue bars at every checkpoint from 50: trials at most 25, the
        // worst, the median, and the median ratio of cells to the avoider's.
        for k in (50..=80).step_by(5) {
            let at: Vec<learning_curve::Eval> = c
                .trials
                .iter()
                .filter_map(|t| t.get(k / cfg.eval_every).copied())
                .collect();
            let mut cs: Vec<f64> = at.iter().map(|e| e.collision_steps as f64).collect();
            cs.sort_by(f64::total_cmp);
            let mut r: Vec<f64> = at
                .iter()
                .map(|e| e.cells as f64 / e.avoider_cells.max(1) as f64)
                .collect();
            r.sort_by(f64::total_cmp);
            let ok = cs.iter().filter(|&&v| v <= 25.0).count();
            print!(
                "{k}: {ok}/{} max {} med {} cov {:.2} | ",
                cs.len(),
                cs[cs.len() - 1],
                learning_curve::median(&cs),
                learning_curve::median(&r)
            );
        }
        println!();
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
        // At 60 training collisions (the Fig 13 bar): collision steps, cells
        // against a Braitenberg avoider from the same starts, the Fig 12 sign
        // pattern of the mean weights (the contrast is linear in the weights).
        let k60 = 60 / cfg.eval_every;
        let mut c60: Vec<usize> = at(k60);
        c60.sort();
        let brait: Vec<learning_curve::Eval> = (0..c.trials.len())
            .map(|t| {
                operant_sim::braitenberg::evaluate(
                    &body,
                    &sc,
                    cfg.eval_steps,
                    learning_curve::eval_seed(cfg.seed + t as u64, 60),
                )
            })
            .collect();
        let mut ratio: Vec<f64> = c
            .trials
            .iter()
            .zip(&brait)
            .map(|(tr, b)| tr.get(k60).map_or(0.0, |e| e.cells as f64) / b.cells.max(1) as f64)
            .collect();
        ratio.sort_by(f64::total_cmp);
        let mut bc: Vec<usize> = brait.iter().map(|b| b.cells).collect();
        let mut bk: Vec<usize> = brait.iter().map(|b| b.collision_steps).collect();
        bc.sort();
        bk.sort();
        println!(
            "BRAITENBERG cells median {} collision-steps median {}",
            bc[bc.len() / 2],
            bk[bk.len() / 2]
        );
        let (l, r) = tr.iter().fold((0.0, 0.0), |(l, r), t| {
            let (a, b) = fig12::side_groups(t.controller.state(), &h);
            (l + a, r + b)
        });
        println!(
            "AT60 collision-steps median {} coverage/braitenberg median {:.2} mean-weights fig12 {} (left {:.3} right {:.3})",
            c60[c60.len() / 2],
            ratio[ratio.len() / 2],
            l > 0.0 && r > 0.0,
            l / tr.len() as f64,
            r / tr.len() as f64
        );
        // Fig 11's bars as `reproduce` judges them: the first five trials.
        let five = learning_curve::summarise(&c.trials[..c.trials.len().min(5)], cfg.eval_every);
        let first = five
            .iter()
            .find(|p| p.median <= 10.0 && p.training_collisions > 0)
            .map_or("never".to_string(), |p| p.training_collisions.to_string());
        let worst80 = five
            .iter()
            .find(|p| p.training_collisions == 80)
            .map_or(usize::MAX, |p| p.max);
        println!(
            "FIG11x5 untrained {} first<=10 at {first} worst@80 {worst80}",
            five[0].median
        );
        // Fig 13 as a user runs it: wander with the get-free manoeuvre, the
        // network trained to 60 collisions against Braitenberg, same starts.
        if std::env::var("WANDER").is_ok() {
            use operant_sim::wander::{Pilot, evaluate};
            let starts = |t: usize| learning_curve::eval_seed(cfg.seed + t as u64, 60);
            let nets: Vec<learning_curve::Eval> = tr
                .iter()
                .enumerate()
                .map(|(t, x)| {
                    let c = x.kept.as_ref().unwrap_or(&x.controller);
                    evaluate(
                        c,
                        Pilot::Network,
                        &body,
                        &sc,
                        cfg.eval_steps,
                        starts(t),
                        true,
                    )
                })
                .collect();
            let brs: Vec<learning_curve::Eval> = tr
                .iter()
                .enumerate()
                .map(|(t, x)| {
                    evaluate(
                        &x.controller,
                        Pilot::Braitenberg,
                        &body,
                        &sc,
                        cfg.eval_steps,
                        starts(t),
                        true,
                    )
                })
                .collect();
            let med = |mut v: Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            println!(
                "WANDER net coll {} cells {} | braitenberg coll {} cells {} | coverage ratio median {:.2}",
                med(nets.iter().map(|e| e.collision_steps as f64).collect()),
                med(nets.iter().map(|e| e.cells as f64).collect()),
                med(brs.iter().map(|e| e.collision_steps as f64).collect()),
                med(brs.iter().map(|e| e.cells as f64).collect()),
                med(nets
                    .iter()
                    .zip(&brs)
                    .map(|(n, b)| n.cells as f64 / b.cells.max(1) as f64)
                    .collect()),
            );
        }
        println!(
            "SUMMARY <=10@50 {ok50}/{n} <=25@80 {ok80}/{n} sel>0 {pos}/{n} all-side {all}/{n} cells@80 median {}",
            cells[cells.len() / 2],
            n = tr.len()
        );
    }
    eprintln!("{:?}", t.elapsed());
}
