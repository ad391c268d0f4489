//! Fig 12: the learned proximity-CS-to-angular-map weights, their sign
//! pattern, and the fear drive's activation against distance to a wall.

use super::{Ctx, Robot};
use crate::plot::{Figure, Series};
use crate::report::{Claim, Plot, Report, csv};
use operant_core::{Controller, SensorFrame};
use operant_sim::world::Pose2;
use operant_sim::{Body, Scenario, World, fig12};

/// The fear drive (eq 2 without the UCS) with the robot facing a wall `d` m
/// away from its body, after the STM trace has settled (learning off).
pub fn drive_at_distance(ctl: &Controller, body: &Body, d: f64) -> f64 {
    let w = (40.0 * body.radius).max(0.6);
    let arena = Scenario::from_toml(&format!("name = \"wall\"\nwidth = {w}\nheight = {w}\n"))
        .expect("a plain box");
    let mut world = World::new(body.clone(), &arena, 1);
    world.pose = Pose2 {
        x: w - body.radius - d,
        y: w / 2.0,
        theta: 0.0,
    };
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut frame = SensorFrame::default();
    let mut fear = 0.0;
    for _ in 0..40 {
        world.sense(&mut frame);
        frame.collision = false;
        frame.target_angle = 0.0;
        fear = c.step(&frame).expect("simulated frames are valid").fear;
    }
    fear
}

/// Fig 13's trained controllers (`wander::protocol`: `ctx.wander_trials`
/// trials, 60 training collisions) and their weights.
pub fn run(ctx: &Ctx, robot: Robot) -> Report {
    let (body, scenario) = robot.setup_for(ctx);
    let cfg = super::wander::protocol(ctx);
    let run = super::learning_curve::trained(ctx, &body, &scenario, &cfg);
    let trials = &run.1;
    let headings = body.used_headings();
    let np = headings.len();
    let n = ctx.params.nodes;
    // mean[i][j]: CS i to node j, averaged over trials (Fig 12's axes).
    let mut mean = vec![vec![0.0; n]; np];
    for t in trials {
        let zm = &t.controller.state().zm_fear;
        for (i, row) in mean.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v += zm[(j, i)] / trials.len() as f64;
            }
        }
    }
    let mean_state = {
        let mut s = trials[0].controller.state().clone();
        for (i, row) in mean.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                s.zm_fear[(j, i)] = v;
            }
        }
        s
    };
    let per_trial: Vec<f64> = trials
        .iter()
        .map(|t| fig12::selectivity(t.controller.state(), &headings))
        .collect();
    let all_side = trials
        .iter()
        .filter(|t| fig12::every_side_cs_selective(t.controller.state(), &headings))
        .count();
    let contrasts = fig12::side_contrasts(&mean_state, &headings);
    let (left, right) = fig12::side_groups(&mean_state, &headings);
    let mean_ok = fig12::each_side_selective(&mean_state, &headings);
    let mean_every_cs = fig12::every_side_cs_selective(&mean_state, &headings);
    let positive = per_trial.iter().filter(|&&s| s > 0.0).count();

    // The drive against distance, trained (first trial) and untrained.
    let range = match &body.range {
        operant_sim::body::RangeModel::Ir { table, .. } => {
            table.last().map_or(0.06, |r| r[0] / 1000.0) * 1.5
        }
        operant_sim::body::RangeModel::Sonar { max_mm, .. } => (max_mm / 1000.0).min(3.0),
    };
    let ds: Vec<f64> = (0..=40).map(|k| range * k as f64 / 40.0).collect();
    let trained = &trials[0].controller;
    let drive: Vec<(f64, f64)> = ds
        .iter()
        .map(|&d| (d * 1000.0, drive_at_distance(trained, &body, d)))
        .collect();
    let fires_from = drive
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|p| p.0)
        .fold(f64::NAN, f64::max);
    let (layout, wheels) = body.layout();
    let fresh = Controller::new(ctx.params.clone(), layout, wheels).expect("valid params");
    let drive0: Vec<(f64, f64)> = ds
        .iter()
        .map(|&d| (d * 1000.0, drive_at_distance(&fresh, &body, d)))
        .collect();

    let claims = vec![
        Claim::bar(
            "Fig 12 sign pattern in the mean weights: the right CSs inhibit right turns more than left turns, the left CSs left turns",
            "right sensors inhibit right turns, left sensors left turns (Fig 12)",
            format!(
                "{} (summed contrast: left CSs {left:.2}, right CSs {right:.2})",
                if mean_ok { "yes" } else { "no" },
            ),
            mean_ok,
        ),
        Claim::info(
            "the same on every side CS alone, mean weights",
            "each sensor's row in Fig 12",
            format!(
                "{} (contrast per CS {:?})",
                if mean_every_cs { "yes" } else { "no" },
                contrasts
                    .iter()
                    .map(|c| (c * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            ),
        ),
        Claim::info(
            "trials whose own weights show the pattern on every side CS",
            "one robot, shown in Fig 12",
            format!(
                "{all_side} of {} (summed contrast > 0 in {positive})",
                trials.len()
            ),
        ),
        Claim::info(
            "farthest wall distance at which the trained fear drive fires (eq 2, no UCS)",
            "the drive predicts collisions from the CSs before contact",
            if fires_from.is_nan() {
                "never".into()
            } else {
                format!("{fires_from:.0} mm")
            },
        ),
    ];
    let name = format!("weights_{}", robot.name());
    // Each node by the turn it commands (eq 10), so the map reads as Fig 12.
    let x_ticks: Vec<String> = (0..n)
        .map(|j| {
            format!(
                "{:+.0}",
                fresh.geometry().eq10_angular_velocity(j).to_degrees()
            )
        })
        .collect();
    let y_ticks: Vec<String> = headings.iter().map(|h| format!("{h:+.0} deg")).collect();
    let rows = mean.iter().enumerate().flat_map(|(i, row)| {
        let h = headings[i];
        row.iter()
            .enumerate()
            .map(move |(j, v)| vec![i.to_string(), h.to_string(), j.to_string(), v.to_string()])
    });
    let drive_rows = drive
        .iter()
        .zip(&drive0)
        .map(|(a, b)| vec![a.0.to_string(), a.1.to_string(), b.1.to_string()]);
    Report {
        title: format!("Learned weights, {} (Fig 12)", body.name),
        json: serde_json::json!({
            "experiment": "weights",
            "robot": robot.name(),
            "nodes": n,
            "headings_deg": headings,
            "mean_zm_fear": mean,
            "side_contrast": contrasts,
            "side_groups": {"left": left, "right": right},
            "selectivity_per_trial": per_trial,
            "trials_every_side_selective": all_side,
            "drive_vs_distance_mm": drive,
            "drive_vs_distance_untrained_mm": drive0,
        }),
        data: vec![
            (
                format!("controller_{}.json", robot.name()),
                serde_json::to_string_pretty(&trained.snapshot()).unwrap_or_default(),
            ),
            (
                format!("{name}.csv"),
                csv(&["cs", "heading_deg", "node", "zm_fear"], rows),
            ),
            (
                format!("drive_vs_distance_{}.csv", robot.name()),
                csv(&["distance_mm", "fear_trained", "fear_untrained"], drive_rows),
            ),
        ],
        plots: vec![
            Plot {
                stem: name.clone(),
                figure: Figure::Heatmap {
                    title: format!("Fig 12: mean fear-map weights, {} trials", trials.len()),
                    x_label: "angular-map node: the turn it commands (deg/s, eq 10; negative = right)".into(),
                    y_label: "proximity CS".into(),
                    values: mean.clone(),
                    x_ticks,
                    y_ticks,
                },
                caption: "Mean learned weights zm (eq 7) from each proximity CS to each angular-map node; blue is inhibition.".into(),
            },
            Plot {
                stem: format!("drive_vs_distance_{}", robot.name()),
                figure: Figure::Lines {
                    title: format!("Fear drive against distance to a wall, {}", body.name),
                    x_label: "distance from the body to the wall (mm)".into(),
                    y_label: "y, eq 2 without the UCS".into(),
                    series: vec![
                        Series {
                            label: "trained (trial 1)".into(),
                            points: drive,
                            color: 1,
                        },
                        Series {
                            label: "untrained".into(),
                            points: drive0,
                            color: 5,
                        },
                    ],
                    bands: vec![],
                    hlines: vec![(0.0, "fires above 0".into())],
                },
                caption: "The fear drive's activation facing a wall, learning off: where it is above 0 the map is inhibited before contact.".into(),
            },
        ],
        claims,
        name,
    }
}
