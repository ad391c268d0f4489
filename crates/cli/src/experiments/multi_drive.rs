//! Section 4.2: avoidance and approach learned together in one run.

use super::{Ctx, builtin, median};
use crate::plot::{Figure, Series};
use crate::report::{Claim, Plot, Report, csv};
use operant_sim::{Body, multi_drive, par};

/// Training checkpoints (steps).
pub const CHECKPOINTS: [usize; 6] = [1_000, 2_500, 5_000, 10_000, 20_000, 40_000];

/// Run the multi-drive experiment over `ctx.trials` seeds.
pub fn run(ctx: &Ctx) -> Report {
    let body = Body::khepera();
    let scenario = builtin("khepera_lights");
    let runs = par::map(ctx.trials, |t| {
        multi_drive::run(
            &ctx.params,
            &body,
            &scenario,
            &CHECKPOINTS,
            500,
            ctx.seed + t as u64,
        )
        .0
    });
    let k = runs[0].len();
    let at = |i: usize, f: fn(&multi_drive::Checkpoint) -> f64| -> f64 {
        median(&runs.iter().map(|r| f(&r[i])).collect::<Vec<_>>())
    };
    let steps: Vec<f64> = (0..k).map(|i| runs[0][i].training_steps as f64).collect();
    let col: Vec<f64> = (0..k).map(|i| at(i, |c| c.collision_steps)).collect();
    let near: Vec<f64> = (0..k).map(|i| at(i, |c| c.near_light_steps)).collect();
    let colls: Vec<f64> = (0..k)
        .map(|i| at(i, |c| c.training_collisions as f64))
        .collect();
    // "Falls as above": Fig 11's bar, a median of at most 10 collision steps
    // per 500 by at most 50 training collisions.
    let by = (1..k).find(|&i| col[i] <= 10.0);
    let claims = vec![
        Claim::bar(
            "collision steps per 500 fall to at most 10 by 50 training collisions (median of trials)",
            "avoidance is learned alongside approach",
            match by {
                Some(i) => format!(
                    "{} -> {} at {} training steps ({} training collisions)",
                    col[0], col[i], steps[i], colls[i]
                ),
                None => format!("{} -> never at most 10", col[0]),
            },
            col[0] >= 400.0 && by.is_some_and(|i| colls[i] <= 50.0),
        ),
        Claim::info(
            "collision steps per 500 at the end of the run",
            "not reported",
            format!(
                "{} after {} training steps ({} training collisions)",
                col[k - 1],
                steps[k - 1],
                colls[k - 1]
            ),
        ),
        Claim::bar(
            "steps within 3 body radii of a light per 500, before and after",
            "approach is learned alongside avoidance",
            format!("{} -> {}", near[0], near[k - 1]),
            near[k - 1] > near[0],
        ),
    ];
    let rows = (0..k).map(|i| {
        vec![
            steps[i].to_string(),
            col[i].to_string(),
            near[i].to_string(),
        ]
    });
    Report {
        name: "multi_drive".into(),
        title: "Multi-drive: fear and pleasure together (section 4.2)".into(),
        json: serde_json::json!({
            "experiment": "multi-drive",
            "scenario": scenario.name,
            "checkpoints": CHECKPOINTS,
            "median_collision_steps": col,
            "median_near_light_steps": near,
            "median_training_collisions": colls,
            "trials": runs,
        }),
        data: vec![(
            "multi_drive.csv".into(),
            csv(
                &["training_steps", "median_collision_steps", "median_near_light_steps"],
                rows,
            ),
        )],
        plots: vec![Plot {
            stem: "multi_drive".into(),
            figure: Figure::Lines {
                title: "One run, two drives: collisions fall, time at the lights rises".into(),
                x_label: "training steps".into(),
                y_label: "steps per 500 (median of trials)".into(),
                series: vec![
                    Series {
                        label: "in collision".into(),
                        points: steps.iter().copied().zip(col.iter().copied()).collect(),
                        color: 1,
                    },
                    Series {
                        label: "near a light".into(),
                        points: steps.iter().copied().zip(near.iter().copied()).collect(),
                        color: 3,
                    },
                ],
                bands: vec![],
                hlines: vec![],
            },
            caption: "Evaluation with learning off at each checkpoint, 5 starts per trial, in the arena with obstacles and lights.".into(),
        }],
        claims,
    }
}
