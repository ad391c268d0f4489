//! Fig 11: collision steps per 500 against training collisions.

use super::{Ctx, Robot};
use crate::plot::{Band, Figure, Path2, Series};
use crate::report::{Claim, Plot, Report, csv};
use operant_core::Params;
use operant_sim::learning_curve::{self, Config, Curve, Point, Trial};
use operant_sim::{Body, Scenario};
use std::sync::{Arc, Mutex};

type Trained = Arc<(Curve, Vec<Trial>)>;

/// `learning_curve::run`, remembered for the life of the process: `reproduce`
/// trains each robot once for Figs 11 and 12 (and the target run), not three
/// times. Keyed by everything that determines the result; the same inputs give
/// the same trials bit for bit, so a remembered run is the run.
pub fn trained(ctx: &Ctx, body: &Body, scenario: &Scenario, cfg: &Config) -> Trained {
    trained_with(&ctx.params, body, scenario, cfg)
}

/// `trained` with `params` in place of the context's (the sweep's rows).
pub fn trained_with(params: &Params, body: &Body, scenario: &Scenario, cfg: &Config) -> Trained {
    static RUNS: Mutex<Vec<(String, Trained)>> = Mutex::new(Vec::new());
    let key = serde_json::to_string(&(params, body, scenario, cfg)).unwrap_or_default();
    let known = |runs: &Vec<(String, Trained)>| {
        runs.iter().find(|(k, _)| *k == key).map(|(_, t)| t.clone())
    };
    if let Some(t) = RUNS.lock().ok().and_then(|r| known(&r)) {
        return t;
    }
    let t = Arc::new(learning_curve::run(params, body, scenario, cfg));
    if let Ok(mut runs) = RUNS.lock() {
        runs.push((key, t.clone()));
    }
    t
}

/// The first evaluation point whose median is at most `bar`, if any.
pub fn first_at_most(points: &[Point], bar: f64) -> Option<usize> {
    points
        .iter()
        .find(|p| p.median <= bar && p.training_collisions > 0)
        .map(|p| p.training_collisions)
}

/// Run the Fig 11 protocol for one robot.
pub fn run(ctx: &Ctx, robot: Robot) -> Report {
    let (body, scenario) = robot.setup_for(ctx);
    let cfg = robot.protocol(ctx, &body, &scenario);
    let run = trained(ctx, &body, &scenario, &cfg);
    let (curve, trials) = (&run.0, &run.1);
    let pts = &curve.points;
    let untrained = pts.first().map_or(0.0, |p| p.median);
    let last = pts.last().cloned();
    let by = first_at_most(pts, 10.0);
    let mut claims = vec![Claim::bar(
        "untrained median collision steps per 500",
        "close to 500 (stuck against the first obstacle)",
        format!("{untrained}"),
        untrained >= 400.0,
    )];
    let limit = if robot == Robot::Khepera { 50 } else { 60 };
    claims.push(Claim::bar(
        "training collisions until the median is at most 10 per 500",
        if robot == Robot::Khepera {
            "about 50 (Fig 11)"
        } else {
            "about 60 (section 5)"
        },
        by.map_or("never".into(), |b| b.to_string()),
        by.is_some_and(|b| b <= limit),
    ));
    // Fig 11 plots the best and the worst of five trials: its claim is the
    // worst curve, at every checkpoint from `limit` training collisions on.
    let from: Vec<&Point> = pts
        .iter()
        .filter(|p| p.training_collisions >= limit)
        .collect();
    // One claim per statistic: its value at each of those checkpoints, and
    // the bar met at every one.
    let every = |stat: &str, paper: &str, value: &dyn Fn(&Point) -> f64, bar: f64| {
        let ours: Vec<String> = from
            .iter()
            .map(|p| format!("{}: {}", p.training_collisions, value(p)))
            .collect();
        Claim::bar(
            &format!("{stat} at every checkpoint from {limit} training collisions, steps per 500"),
            paper,
            if ours.is_empty() {
                "not reached".into()
            } else {
                ours.join(", ")
            },
            !from.is_empty() && from.iter().all(|p| value(p) <= bar),
        )
    };
    claims.push(every(
        "worst trial",
        "virtually no collisions (Fig 11's Max curve)",
        &|p| p.max as f64,
        25.0,
    ));
    claims.push(every(
        "median",
        "virtually no collisions",
        &|p| p.median,
        10.0,
    ));
    let cells0 = pts.first().map_or(0.0, |p| p.cells);
    // The reference drives from the same starts as the trained robots' last
    // evaluation.
    let last_k = cfg.max_collisions - cfg.max_collisions % cfg.eval_every.max(1);
    let reference: Vec<operant_sim::learning_curve::Eval> = (0..cfg.trials as u64)
        .map(|t| {
            let seed = operant_sim::learning_curve::eval_seed(cfg.seed + t, last_k);
            operant_sim::braitenberg::evaluate(&body, &scenario, cfg.eval_steps, seed)
        })
        .collect();
    let ref_cells = super::median(&reference.iter().map(|e| e.cells as f64).collect::<Vec<_>>());
    let ref_coll = super::median(
        &reference
            .iter()
            .map(|e| e.collision_steps as f64)
            .collect::<Vec<_>>(),
    );
    claims.push(Claim::info(
        "area covered in 500 steps after training (median cells of one body diameter)",
        "the trained robot wanders the arena (Fig 13)",
        format!(
            "{} (untrained {cells0}; a hand-wired Braitenberg avoider {ref_cells} cells with {ref_coll} collision steps); turning in place covers 1-2",
            last.as_ref().map_or(0.0, |p| p.cells)
        ),
    ));
    let stalled = trials.iter().filter(|t| t.stalled).count();
    if stalled > 0 {
        claims.push(Claim::bar(
            "trials that reached max_collisions",
            "all",
            format!("{} of {}", trials.len() - stalled, trials.len()),
            false,
        ));
    }
    let series = vec![Series {
        label: "median over trials".into(),
        points: pts
            .iter()
            .map(|p| (p.training_collisions as f64, p.median))
            .collect(),
        color: 0,
    }];
    let bands = vec![Band {
        label: "min to max".into(),
        points: pts
            .iter()
            .map(|p| (p.training_collisions as f64, p.min as f64, p.max as f64))
            .collect(),
        color: 0,
    }];
    let name = format!("learning_curve_{}", robot.name());
    // Fig 13: where the trained robot goes, beside the hand-wired avoider.
    let mut paths: Vec<Path2> = (0..2u64)
        .map(|s| Path2 {
            label: format!("trained (trial 1), start {}", s + 1),
            points: learning_curve::path(
                &trials[0].controller,
                &body,
                &scenario,
                1000,
                cfg.seed * 31 + s,
            )
            .iter()
            .map(|p| (p[0], p[1]))
            .collect(),
            color: s as usize,
        })
        .collect();
    paths.push(Path2 {
        label: "Braitenberg avoider".into(),
        points: operant_sim::braitenberg::run(&body, &scenario, 1000, cfg.seed * 31)
            .1
            .iter()
            .map(|p| (p[0], p[1]))
            .collect(),
        color: 5,
    });
    let marks = paths
        .iter()
        .filter_map(|p| p.points.first().map(|&(x, y)| (x, y, p.color)))
        .collect();
    let rows = pts.iter().map(|p| {
        vec![
            p.training_collisions.to_string(),
            p.median.to_string(),
            p.min.to_string(),
            p.max.to_string(),
            p.cells.to_string(),
            p.n.to_string(),
        ]
    });
    // One row per trial and checkpoint, beside the avoider's cells from the same start.
    let per_trial = curve.trials.iter().enumerate().flat_map(|(t, evals)| {
        evals.iter().enumerate().map(move |(k, e)| {
            vec![
                (t + 1).to_string(),
                (cfg.seed + t as u64).to_string(),
                (k * cfg.eval_every).to_string(),
                e.collision_steps.to_string(),
                e.cells.to_string(),
                e.avoider_cells.to_string(),
            ]
        })
    });
    Report {
        title: format!("Learning curve, {} (Fig 11)", body.name),
        json: serde_json::json!({
            "experiment": "learning-curve",
            "robot": robot.name(),
            "body": body.name,
            "scenario": scenario.name,
            "config": curve.config,
            "params": ctx.params,
            "points": curve.points,
            "trials": curve.trials,
        }),
        data: vec![
            (
                format!("{name}.csv"),
                csv(
                    &[
                        "training_collisions",
                        "median",
                        "min",
                        "max",
                        "cells",
                        "trials",
                    ],
                    rows,
                ),
            ),
            (
                format!("{name}_trials.csv"),
                csv(
                    &[
                        "trial",
                        "seed",
                        "training_collisions",
                        "collision_steps",
                        "cells",
                        "avoider_cells",
                    ],
                    per_trial,
                ),
            ),
        ],
        plots: vec![Plot {
            stem: name.clone(),
            figure: Figure::Lines {
                title: format!("Fig 11: {} in {}", body.name, scenario.name),
                x_label: "training collisions".into(),
                y_label: format!("collision steps per {}", cfg.eval_steps),
                series,
                bands,
                hlines: vec![(10.0, "10 per 500".into())],
            },
            caption: format!(
                "Collision steps in {} evaluation steps (learning off, new start) against training collisions, {} trials: median line, min-max band.",
                cfg.eval_steps, cfg.trials
            ),
        },
        Plot {
            stem: format!("paths_{}", robot.name()),
            figure: Figure::Arena {
                title: format!("Fig 13: 1000 steps after training, {}", body.name),
                scenario: scenario.clone(),
                paths,
                marks,
            },
            caption: "Paths of the trained robot (learning off) from two starts (crosses), and of a hand-wired Braitenberg avoider for comparison.".into(),
        }],
        claims,
        name,
    }
}
