//! Section 5: reactive target reaching on odometry, deviating around obstacles.

use super::{Ctx, Robot, median};
use crate::plot::{Figure, Path2};
use crate::report::{Claim, Plot, Report, csv};
use operant_core::Controller;
use operant_sim::{par, target};

/// Goals per controller.
pub const GOALS: usize = 20;
/// Step budget per goal.
pub const BUDGET: usize = 3_000;
/// Reached: the true position within this of the goal, m.
pub const REACH: f64 = 0.03;

/// Trained (Fig 11 protocol) against untrained controllers on the same goals.
pub fn run(ctx: &Ctx) -> Report {
    let (body, scenario) = Robot::Khepera.setup();
    let cfg = Robot::Khepera.protocol(ctx, &body, &scenario);
    let run = super::learning_curve::trained(ctx, &body, &scenario, &cfg);
    let trials = &run.1;
    let (layout, wheels) = body.layout();
    let fresh = Controller::new(ctx.params.clone(), layout, wheels).expect("valid params");
    let goals: Vec<[f64; 2]> = (0..GOALS as u64)
        .map(|g| target::random_goal(&body, &scenario, ctx.seed * 1000 + g))
        .collect();
    let runs = |ctl: &Controller, t: usize| -> Vec<target::Run> {
        goals
            .iter()
            .enumerate()
            .map(|(g, &goal)| {
                target::run(
                    ctl,
                    &body,
                    &scenario,
                    goal,
                    BUDGET,
                    REACH,
                    ctx.seed * 7 + (t * GOALS + g) as u64,
                )
            })
            .collect()
    };
    let trained = par::map(trials.len(), |t| runs(&trials[t].controller, t));
    let untrained = par::map(trials.len(), |t| runs(&fresh, t));
    let count = |r: &[target::Run]| r.iter().filter(|x| x.steps.is_some()).count() as f64;
    let colls = |r: &[target::Run]| r.iter().map(|x| x.collision_steps as f64).sum::<f64>();
    let reached: Vec<f64> = trained.iter().map(|r| count(r)).collect();
    let reached0: Vec<f64> = untrained.iter().map(|r| count(r)).collect();
    let col: Vec<f64> = trained.iter().map(|r| colls(r)).collect();
    let col0: Vec<f64> = untrained.iter().map(|r| colls(r)).collect();
    let (mr, mr0, mc, mc0) = (
        median(&reached),
        median(&reached0),
        median(&col),
        median(&col0),
    );
    let claims = vec![
        Claim::bar(
            "goals reached of 20 in the cluttered arena, trained vs untrained (median trial)",
            "the robot reaches targets, deviating around obstacles (section 5)",
            format!("{mr} vs {mr0}"),
            mr > mr0,
        ),
        Claim::info(
            "collision steps over the 20 runs, trained vs untrained (median trial)",
            "avoidance keeps the robot off obstacles on the way",
            format!("{mc} vs {mc0}"),
        ),
    ];
    let mut paths = Vec::new();
    let mut marks = Vec::new();
    for g in 0..3 {
        paths.push(Path2 {
            label: format!("trained, goal {}", g + 1),
            points: trained[0][g].path.iter().map(|p| (p[0], p[1])).collect(),
            color: g,
        });
        marks.push((goals[g][0], goals[g][1], g));
    }
    paths.push(Path2 {
        label: "untrained, goal 1".into(),
        points: untrained[0][0].path.iter().map(|p| (p[0], p[1])).collect(),
        color: 5,
    });
    let rows = trained.iter().enumerate().flat_map(|(t, r)| {
        let u = &untrained[t];
        r.iter().zip(u).enumerate().map(move |(g, (a, b))| {
            vec![
                t.to_string(),
                g.to_string(),
                a.goal[0].to_string(),
                a.goal[1].to_string(),
                a.steps.map_or(String::new(), |s| s.to_string()),
                a.collision_steps.to_string(),
                b.steps.map_or(String::new(), |s| s.to_string()),
                b.collision_steps.to_string(),
            ]
        })
    });
    let summary: Vec<_> = trained
        .iter()
        .zip(&untrained)
        .map(|(a, b)| {
            serde_json::json!({
                "reached": count(a), "collision_steps": colls(a),
                "reached_untrained": count(b), "collision_steps_untrained": colls(b),
                "steps": a.iter().map(|x| x.steps).collect::<Vec<_>>(),
            })
        })
        .collect();
    Report {
        name: "target".into(),
        title: "Target reaching on odometry (section 5)".into(),
        json: serde_json::json!({
            "experiment": "target",
            "goals": goals,
            "budget": BUDGET,
            "reach_distance": REACH,
            "median_reached": mr,
            "median_reached_untrained": mr0,
            "trials": summary,
        }),
        data: vec![(
            "target.csv".into(),
            csv(
                &[
                    "trial",
                    "goal",
                    "x",
                    "y",
                    "steps",
                    "collision_steps",
                    "steps_untrained",
                    "collision_steps_untrained",
                ],
                rows,
            ),
        )],
        plots: vec![Plot {
            stem: "target".into(),
            figure: Figure::Arena {
                title: "Target reaching: desired angular velocity from the heading error".into(),
                scenario,
                paths,
                marks,
            },
            caption: "Trained robot (trial 1) toward three goals (crosses), and the untrained robot toward goal 1.".into(),
        }],
        claims,
    }
}
