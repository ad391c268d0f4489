//! Approach (Figs 5, 15): learn to turn toward light, reach a static light,
//! follow a moving one.

use super::{Ctx, builtin, median};
use crate::plot::{Figure, Path2};
use crate::report::{Claim, Plot, Report, csv};
use operant_sim::approach::{self, BUDGET, REACH, TRAIN_STEPS};
use operant_sim::{Body, par};

/// Medians over `trials` seeds of the static-light starts reached (of 20)
/// and of the mean distance to the moving light, m: the sweep's approach columns.
pub fn median_approach(params: &operant_core::Params, seed: u64, trials: usize) -> (f64, f64) {
    let body = Body::khepera();
    let still = builtin("khepera_light");
    let moving = builtin("khepera_moving_light");
    let r = par::map(trials, |t| {
        let s = seed + t as u64;
        let (ctl, _) = approach::train(params, &body, &still, TRAIN_STEPS, s);
        let t = approach::tests(&ctl, &body, &still, &moving, s);
        (t.reach.reached as f64, t.follow)
    });
    let (reached, follow): (Vec<f64>, Vec<f64>) = r.into_iter().unzip();
    (median(&reached), median(&follow))
}

/// Run approach training and its tests over `ctx.trials` seeds.
pub fn run(ctx: &Ctx) -> Report {
    let body = Body::khepera();
    let still = builtin("khepera_light");
    let moving = builtin("khepera_moving_light");
    let results = par::map(ctx.trials, |t| {
        let seed = ctx.seed + t as u64;
        let (ctl, rewards) = approach::train(&ctx.params, &body, &still, TRAIN_STEPS, seed);
        let (fresh, _) = approach::train(&ctx.params, &body, &still, 0, seed);
        let t = approach::tests(&ctl, &body, &still, &moving, seed);
        let t0 = approach::tests(&fresh, &body, &still, &moving, seed);
        (
            ctl, rewards, t.reach, t0.reach, t.follow, t0.follow, t.path, t0.path,
        )
    });
    let reached: Vec<f64> = results.iter().map(|r| r.2.reached as f64).collect();
    let reached0: Vec<f64> = results.iter().map(|r| r.3.reached as f64).collect();
    let follow: Vec<f64> = results.iter().map(|r| r.4).collect();
    let follow0: Vec<f64> = results.iter().map(|r| r.5).collect();
    let (mr, mr0, mf, mf0) = (
        median(&reached),
        median(&reached0),
        median(&follow),
        median(&follow0),
    );
    let claims = vec![
        Claim::bar(
            "static light reached from 20 random starts (median trial)",
            "the trained robot turns toward and reaches the light (Fig 15)",
            format!("{mr} of 20 (per trial {reached:?}; untrained {mr0})"),
            mr >= 18.0,
        ),
        Claim::bar(
            "mean distance to a moving light, m (median trial)",
            "the robot follows a moving light",
            format!(
                "{mf:.3} (untrained {mf0:.3}; per trial {:?})",
                follow
                    .iter()
                    .map(|f| (f * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>()
            ),
            mf <= 0.5 * mf0,
        ),
    ];
    // Figures: trial 1's follow run, and a few static-light runs.
    let first = &results[0];
    let mut paths = vec![
        Path2 {
            label: "robot (trained)".into(),
            points: first.6.iter().map(|p| (p[0], p[1])).collect(),
            color: 0,
        },
        Path2 {
            label: "light".into(),
            points: first.6.iter().map(|p| (p[2], p[3])).collect(),
            color: 3,
        },
        Path2 {
            label: "robot (untrained)".into(),
            points: first.7.iter().map(|p| (p[0], p[1])).collect(),
            color: 5,
        },
    ];
    paths.truncate(3);
    let mut still_paths = Vec::new();
    for s in 0..4u64 {
        let (_, p) = approach::follow(&first.0, &body, &still, 0, 600, ctx.seed * 100 + s);
        still_paths.push(Path2 {
            label: format!("start {}", s + 1),
            points: p.iter().map(|q| (q[0], q[1])).collect(),
            color: s as usize,
        });
    }
    let marks: Vec<(f64, f64, usize)> = still_paths
        .iter()
        .filter_map(|p| p.points.first().map(|&(x, y)| (x, y, p.color)))
        .collect();
    let rows = results.iter().enumerate().map(|(t, r)| {
        vec![
            (ctx.seed + t as u64).to_string(),
            r.1.to_string(),
            r.2.reached.to_string(),
            r.3.reached.to_string(),
            r.4.to_string(),
            r.5.to_string(),
        ]
    });
    let trials_json: Vec<_> = results
        .iter()
        .enumerate()
        .map(|(t, r)| {
            serde_json::json!({
                "seed": ctx.seed + t as u64,
                "rewards": r.1,
                "reach": r.2,
                "reach_untrained": r.3,
                "follow_mean_distance": r.4,
                "follow_mean_distance_untrained": r.5,
            })
        })
        .collect();
    Report {
        name: "approach".into(),
        title: "Approach and following (Figs 5, 15)".into(),
        json: serde_json::json!({
            "experiment": "approach",
            "train_steps": TRAIN_STEPS,
            "budget": BUDGET,
            "reach_distance": REACH,
            "median_reached": mr,
            "median_reached_untrained": mr0,
            "median_follow_distance": mf,
            "median_follow_distance_untrained": mf0,
            "trials": trials_json,
        }),
        data: vec![(
            "approach.csv".into(),
            csv(
                &[
                    "seed",
                    "rewards",
                    "reached",
                    "reached_untrained",
                    "follow_mean_distance",
                    "follow_mean_distance_untrained",
                ],
                rows,
            ),
        )],
        plots: vec![
            Plot {
                stem: "approach_static".into(),
                figure: Figure::Arena {
                    title: "Approach: four starts, static light".into(),
                    scenario: still,
                    paths: still_paths,
                    marks,
                },
                caption: "Trained robot (trial 1, learning off) from four starts (crosses); the light is the gold disc.".into(),
            },
            Plot {
                stem: "approach_follow".into(),
                figure: Figure::Arena {
                    title: "Following a moving light".into(),
                    scenario: moving,
                    paths,
                    marks: vec![],
                },
                caption: "The light moves round a 30 cm square at 1 cm/s; trained and untrained robots from the same start.".into(),
            },
        ],
        claims,
    }
}
