//! Fig 13: after 60 training collisions the robot wanders a cluttered room
//! without touching anything. Judged as a degenerate robot cannot game it:
//! collision steps AND ground covered (cells of one body diameter) in 500
//! steps of wandering as a user runs it (the get-free manoeuvre on a stall or
//! a touch), beside a hand-wired Braitenberg avoider with the same manoeuvre
//! from the same starts, and the untrained network. 20 trials per robot.

use super::{Ctx, Robot, median};
use crate::plot::{Figure, Path2};
use crate::report::{Claim, Plot, Report, csv};
use operant_core::Controller;
use operant_sim::learning_curve::{self, Config, Eval};
use operant_sim::wander::{self as w, Pilot};
use operant_sim::{Body, Scenario, par};

/// Training collisions before the robot is judged (section 5: "about 60").
pub const COLLISIONS: usize = 60;
/// Wandering steps judged (Fig 11's 500).
pub const STEPS: usize = 500;
/// The bars of Fig 13: median collision steps per 500 at most this...
pub const MAX_COLLISION_STEPS: f64 = 10.0;
/// ...and median cells covered at least this fraction of the Braitenberg
/// avoider's from the same starts.
pub const MIN_COVERAGE: f64 = 0.75;

/// The Fig 13 run for `body` in `scenario`: `ctx.wander_trials` trials
/// (seeds from `ctx.seed`) of the default protocol to 60 training
/// collisions, evaluated only there. Fig 12's weights come from it too.
pub fn protocol(ctx: &Ctx) -> Config {
    Config {
        trials: ctx.wander_trials,
        seed: ctx.seed,
        max_collisions: COLLISIONS,
        eval_every: COLLISIONS,
        keep_at: COLLISIONS,
        ..Default::default()
    }
}

/// One trial's three wanders from the same start: trained, Braitenberg, untrained.
pub struct Trial {
    trained: Eval,
    braitenberg: Eval,
    untrained: Eval,
}

/// Each trained controller (trial t, seed `seed + t`) wandering from its
/// evaluation start after `collisions` training collisions, beside the
/// Braitenberg avoider and the untrained `fresh` network from the same start.
pub fn judge(
    controllers: &[&Controller],
    fresh: &Controller,
    body: &Body,
    scenario: &Scenario,
    seed: u64,
    collisions: usize,
) -> Vec<Trial> {
    let wander = |c: &Controller, p: Pilot, t: usize| {
        let start = learning_curve::eval_seed(seed + t as u64, collisions);
        w::evaluate(c, p, body, scenario, STEPS, start, true)
    };
    par::map(controllers.len(), |t| Trial {
        trained: wander(controllers[t], Pilot::Network, t),
        braitenberg: wander(fresh, Pilot::Braitenberg, t),
        untrained: wander(fresh, Pilot::Network, t),
    })
}

/// Fig 13's two numbers: median collision steps per 500 wandering, and
/// median cells covered over the Braitenberg avoider's.
pub fn bars(trials: &[Trial]) -> (f64, f64) {
    let med = |f: &dyn Fn(&Trial) -> f64| median(&trials.iter().map(f).collect::<Vec<_>>());
    (
        med(&|t| t.trained.collision_steps as f64),
        med(&|t| t.trained.cells as f64 / t.braitenberg.cells.max(1) as f64),
    )
}

/// Fig 13 for one robot.
pub fn run(ctx: &Ctx, robot: Robot) -> Report {
    let (body, scenario) = robot.setup_for(ctx);
    let cfg = protocol(ctx);
    let run = super::learning_curve::trained(ctx, &body, &scenario, &cfg);
    let controllers: Vec<&Controller> = run
        .1
        .iter()
        .map(|t| t.kept.as_ref().unwrap_or(&t.controller))
        .collect();
    let (layout, wheels) = body.layout();
    let fresh = Controller::new(ctx.params.clone(), layout, wheels).expect("valid params");
    let start = |t: usize| learning_curve::eval_seed(cfg.seed + t as u64, COLLISIONS);
    let trials = judge(&controllers, &fresh, &body, &scenario, cfg.seed, COLLISIONS);
    let med = |f: &dyn Fn(&Trial) -> f64| median(&trials.iter().map(f).collect::<Vec<_>>());
    let (collisions, coverage) = bars(&trials);
    let (cells, cells_b, cells_0) = (
        med(&|t| t.trained.cells as f64),
        med(&|t| t.braitenberg.cells as f64),
        med(&|t| t.untrained.cells as f64),
    );
    let (coll_b, coll_0) = (
        med(&|t| t.braitenberg.collision_steps as f64),
        med(&|t| t.untrained.collision_steps as f64),
    );
    let reached = run.1.iter().filter(|t| t.kept.is_some()).count();
    let mut claims = vec![
        Claim::bar(
            "collision steps per 500 wandering after 60 training collisions (median trial)",
            "the robot wanders a cluttered room while avoiding collisions (Fig 13)",
            format!(
                "{collisions} (Braitenberg avoider {coll_b}, untrained {coll_0}; {} trials)",
                trials.len()
            ),
            collisions <= MAX_COLLISION_STEPS,
        ),
        Claim::bar(
            "cells covered against a Braitenberg avoider from the same starts (median ratio)",
            "it wanders, not turns in place (Fig 13)",
            format!(
                "{coverage:.2} ({cells} cells; Braitenberg {cells_b}, untrained {cells_0}; turning in place covers 1-2)"
            ),
            coverage >= MIN_COVERAGE,
        ),
    ];
    if reached < trials.len() {
        claims.push(Claim::bar(
            "trials that reached 60 training collisions",
            "all",
            format!("{reached} of {}", trials.len()),
            false,
        ));
    }
    let name = format!("wander_{}", robot.name());
    let rows = trials.iter().enumerate().map(|(t, x)| {
        vec![
            (cfg.seed + t as u64).to_string(),
            x.trained.collision_steps.to_string(),
            x.trained.cells.to_string(),
            x.braitenberg.collision_steps.to_string(),
            x.braitenberg.cells.to_string(),
            x.untrained.collision_steps.to_string(),
            x.untrained.cells.to_string(),
        ]
    });
    let data = csv(
        &[
            "seed",
            "collision_steps",
            "cells",
            "braitenberg_collision_steps",
            "braitenberg_cells",
            "untrained_collision_steps",
            "untrained_cells",
        ],
        rows,
    );
    Report {
        title: format!("Fig 13: wandering after training, {}", body.name),
        json: serde_json::json!({
            "experiment": "wander",
            "robot": robot.name(),
            "body": body.name,
            "scenario": scenario.name,
            "config": cfg,
            "params": ctx.params,
            "collision_steps": collisions,
            "coverage": coverage,
            "trials": trials.iter().map(|t| serde_json::json!({
                "trained": t.trained, "braitenberg": t.braitenberg, "untrained": t.untrained,
            })).collect::<Vec<_>>(),
        }),
        data: vec![(format!("{name}.csv"), data)],
        plots: vec![paths_plot(
            &name,
            &body,
            &scenario,
            controllers[0],
            &fresh,
            start(0),
        )],
        claims,
        name,
    }
}

/// Trial 1's trained robot and the Braitenberg avoider wandering from the same start.
fn paths_plot(
    name: &str,
    body: &Body,
    scenario: &Scenario,
    trained: &Controller,
    fresh: &Controller,
    seed: u64,
) -> Plot {
    let path = |c: &Controller, p: Pilot| {
        w::run(c, p, body, scenario, STEPS, seed, true)
            .1
            .iter()
            .map(|q| (q[0], q[1]))
            .collect::<Vec<_>>()
    };
    let paths = vec![
        Path2 {
            label: "trained (60 collisions), learning off".into(),
            points: path(trained, Pilot::Network),
            color: 0,
        },
        Path2 {
            label: "Braitenberg avoider".into(),
            points: path(fresh, Pilot::Braitenberg),
            color: 5,
        },
    ];
    let marks = paths
        .iter()
        .filter_map(|p| p.points.first().map(|&(x, y)| (x, y, p.color)))
        .collect();
    Plot {
        stem: format!("paths_{name}"),
        figure: Figure::Arena {
            title: format!("Fig 13: {STEPS} steps wandering, {}", body.name),
            scenario: scenario.clone(),
            paths,
            marks,
        },
        caption: "The trained robot (learning off, the get-free manoeuvre on contact) and a hand-wired Braitenberg avoider with the same manoeuvre, from the same start (cross).".into(),
    }
}
