//! The parameter sweep behind the default Params, and an ablation of every
//! departure from the printed equations, on the Khepera Fig 11 protocol.

use super::learning_curve::first_at_most;
use super::{Ctx, Robot};
use crate::plot::{Figure, Series};
use crate::report::{Claim, Plot, Report, csv};
use operant_core::{Credit, DriveDecay, MapLearning, Params, TraceRole};
use operant_sim::{fig12, learning_curve, par};
use serde::Serialize;

/// One variant: a name, its Params and whether training forces the node.
pub struct Variant {
    /// Short name, e.g. `a=0.5` or `stm_trace=0`.
    pub name: String,
    /// Parameters.
    pub params: Params,
    /// Training executes the turned-on node (the default protocol), or only
    /// makes it the desired node.
    pub forced: bool,
    /// Also run the approach test (the rows that change eq 1, where light
    /// CSs are affected as much as proximity CSs).
    pub approach: bool,
    /// Steps per node in training (0: the protocol's 1 s).
    pub node_time_limit: usize,
    /// Keep the Khepera's light CSs in the layout (the arena has no light).
    pub light_css: bool,
    /// Train with the links' explore protocol (`Config::explore`).
    pub explore: bool,
}

/// The variants: the default, a one-at-a-time sweep of A (fixed, and learned
/// from collisions), T_y and M, and each option ablated.
pub fn variants(base: &Params) -> Vec<Variant> {
    let v = |name: &str, f: &dyn Fn(&mut Params)| {
        let mut p = base.clone();
        f(&mut p);
        Variant {
            name: name.into(),
            params: p,
            forced: learning_curve::Config::default().forced,
            approach: false,
            node_time_limit: 0,
            light_css: false,
            explore: false,
        }
    };
    let mut out = vec![v("default", &|_| {})];
    for a in [0.0, 0.25, 0.5, 2.0, 4.0] {
        out.push(v(&format!("a={a}, a_adapt=0 (A fixed)"), &|p| {
            p.a = a;
            p.a_adapt = 0.0
        }));
    }
    out.push(v("a_adapt=0 (A fixed at a = 1)", &|p| p.a_adapt = 0.0));
    for k in [1.4, 2.0] {
        out.push(v(&format!("a_adapt={k}"), &|p| p.a_adapt = k));
    }
    out.push(v("a_adapt_decay=0.8", &|p| p.a_adapt_decay = 0.8));
    for r in out.iter_mut() {
        r.approach = true;
    }
    for t in [0.005, 0.05, 0.2] {
        out.push(v(&format!("t_y={t}"), &|p| p.t_y = t));
    }
    for m in [0.1, 0.5] {
        out.push(v(&format!("m={m}"), &|p| p.m = m));
    }
    out.push(v("stm_trace=0 (eq 1 exactly)", &|p| p.stm_trace = 0.0));
    out.push(v("stm_trace=0.9", &|p| p.stm_trace = 0.9));
    out.push(v(
        "trace_role=all (the trace in the drives and the map too)",
        &|p| p.trace_role = TraceRole::All,
    ));
    out.push(v("trace_freeze_on_collision=false", &|p| {
        p.trace_freeze_on_collision = false
    }));
    out.push(v("ucs_onset_only=false", &|p| p.ucs_onset_only = false));
    out.push(v("map_learning=drive_firing (as printed)", &|p| {
        p.map_learning = MapLearning::DriveFiring
    }));
    out.push(v("credit=executed", &|p| p.credit = Credit::Executed));
    out.push(v("credit=both", &|p| p.credit = Credit::Both));
    out.push(v("nodes=11 (the paper's N)", &|p| p.nodes = 11));
    out.push(v("sigma=5", &|p| p.sigma = 5.0));
    out.push(v("w_m=3", &|p| p.w_m = 3.0));
    out.push(v(
        "sigma_desired=0 (eq 9's Gaussian as wide as eq 8's)",
        &|p| p.sigma_desired = 0.0,
    ));
    let mut narrow = v(
        "desired_in_approach=true (sigma_desired's Gaussian when pleasure wins too)",
        &|p| p.desired_in_approach = true,
    );
    narrow.approach = true;
    out.push(narrow);
    for g in [1.0, 10.0, 20.0, 30.0] {
        out.push(v(&format!("conditioned_gain={g}"), &|p| {
            p.conditioned_gain = g
        }));
    }
    out.push(v(
        "sigma_desired=0, conditioned_gain=1 (eq 9 as printed)",
        &|p| {
            p.sigma_desired = 0.0;
            p.conditioned_gain = 1.0
        },
    ));
    out.push(v(
        "escape=false (at a collision the map still picks eq 9's argmax)",
        &|p| p.escape = false,
    ));
    out.push(v("cs_threshold=0.05", &|p| p.cs_threshold = 0.05));
    out.push(v("reward_floor=0 (a rise in the dark rewards)", &|p| {
        p.reward_floor = 0.0
    }));
    out.push(v("drive_decay=firing", &|p| {
        p.drive_decay = DriveDecay::Firing
    }));
    let mut desired = v(
        "training only desires the node (section 5 read literally)",
        &|_| {},
    );
    desired.forced = false;
    out.push(desired);
    let mut long = v(
        "each node on for the arena's diagonal crossing (21 s), not 1 s",
        &|_| {},
    );
    let (body, scenario) = Robot::Khepera.setup();
    long.node_time_limit = operant_sim::training::diagonal_steps(&body, &scenario);
    out.push(long);
    let mut lights = v(
        "with the light CSs in the layout (no light in the arena)",
        &|_| {},
    );
    lights.light_css = true;
    out.push(lights);
    let mut explore = v(
        "the links' explore protocol (forced, one way, diagonal crossing)",
        &|_| {},
    );
    explore.explore = true;
    out.push(explore);
    let mut literal = v("Params::literal() (the printed equations)", &|_| {});
    literal.params = Params::literal();
    out.push(literal);
    out
}

/// One row of `sweep.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Variant name.
    pub variant: String,
    /// Median collision steps per 500 before training.
    pub untrained: f64,
    /// First training-collision count with median <= 10 (None: never).
    pub median_le_10_by: Option<usize>,
    /// Median at 50 training collisions.
    pub median_at_50: f64,
    /// Worst trial at 80.
    pub max_at_80: usize,
    /// Median cells covered at 80.
    pub cells_at_80: f64,
    /// Fig 13's measure at 80: median collision steps per 500 wandering
    /// (the get-free manoeuvre on contact)...
    pub wander_collisions: f64,
    /// ...and median cells covered over a Braitenberg avoider's, same starts.
    pub wander_coverage: f64,
    /// Mean Fig 12 selectivity over trials.
    pub selectivity: f64,
    /// Trials with every side CS selective.
    pub all_side: usize,
    /// Median static-light starts reached of 20 (approach rows only).
    pub approach_reached: Option<f64>,
    /// Median mean distance to the moving light, m (approach rows only).
    pub follow_distance: Option<f64>,
    /// Trials.
    pub trials: usize,
}

/// Run every variant.
pub fn run(ctx: &Ctx) -> Report {
    let (body, scenario) = Robot::Khepera.setup();
    let with_lights = operant_sim::Body::khepera();
    let headings = body.used_headings();
    let vars = variants(&ctx.params);
    let results = par::map(vars.len(), |k| {
        let var = &vars[k];
        let cfg = learning_curve::Config {
            trials: ctx.trials,
            seed: ctx.seed,
            forced: var.forced,
            node_time_limit: var.node_time_limit,
            ..Default::default()
        };
        let cfg = if var.explore {
            cfg.explore(&body, &scenario)
        } else {
            cfg
        };
        let body = if var.light_css { &with_lights } else { &body };
        // Through the process's memo: the default row is the `learning-curve`
        // experiment's own run.
        let run = super::learning_curve::trained_with(&var.params, body, &scenario, &cfg);
        let (curve, trials) = (&run.0, &run.1);
        let at = |c: usize| curve.points.iter().find(|p| p.training_collisions == c);
        let sel: Vec<f64> = trials
            .iter()
            .map(|t| fig12::selectivity(t.controller.state(), &headings))
            .collect();
        let (wander_collisions, wander_coverage) = {
            let (layout, wheels) = body.layout();
            let fresh = operant_core::Controller::new(var.params.clone(), layout, wheels)
                .expect("valid params");
            let trained: Vec<_> = trials.iter().map(|t| &t.controller).collect();
            let judged = super::wander::judge(
                &trained,
                &fresh,
                body,
                &scenario,
                cfg.seed,
                cfg.max_collisions,
            );
            super::wander::bars(&judged)
        };
        let approach = var
            .approach
            .then(|| super::approach::median_approach(&var.params, ctx.seed, ctx.trials));
        let row = Row {
            variant: var.name.clone(),
            untrained: curve.points.first().map_or(0.0, |p| p.median),
            median_le_10_by: first_at_most(&curve.points, 10.0),
            median_at_50: at(50).map_or(f64::NAN, |p| p.median),
            max_at_80: at(80).map_or(usize::MAX, |p| p.max),
            cells_at_80: at(80).map_or(f64::NAN, |p| p.cells),
            wander_collisions,
            wander_coverage,
            selectivity: sel.iter().sum::<f64>() / sel.len().max(1) as f64,
            all_side: trials
                .iter()
                .filter(|t| fig12::every_side_cs_selective(t.controller.state(), &headings))
                .count(),
            trials: trials.len(),
            approach_reached: approach.map(|a| a.0),
            follow_distance: approach.map(|a| a.1),
        };
        (row, curve.clone())
    });
    let rows: Vec<Row> = results.iter().map(|r| r.0.clone()).collect();
    let default = &rows[0];
    let beats = rows[1..]
        .iter()
        .filter(|r| {
            r.median_le_10_by.unwrap_or(usize::MAX) < default.median_le_10_by.unwrap_or(usize::MAX)
                && r.max_at_80 <= default.max_at_80
        })
        .map(|r| r.variant.clone())
        .collect::<Vec<_>>();
    let claims = vec![Claim::info(
        "variants that learn faster than the default with no worse a worst trial",
        "the paper publishes no parameter values",
        if beats.is_empty() {
            "none".into()
        } else {
            beats.join("; ")
        },
    )];
    let shown = [
        "default",
        "stm_trace=0 (eq 1 exactly)",
        "map_learning=drive_firing (as printed)",
        "training only desires the node (section 5 read literally)",
        "Params::literal() (the printed equations)",
    ];
    let series = results
        .iter()
        .filter(|(r, _)| shown.contains(&r.variant.as_str()))
        .enumerate()
        .map(|(k, (r, c))| Series {
            label: r.variant.clone(),
            points: c
                .points
                .iter()
                .map(|p| (p.training_collisions as f64, p.median))
                .collect(),
            color: k,
        })
        .collect();
    let opt = |v: Option<usize>| v.map_or(String::new(), |x| x.to_string());
    let table = rows.iter().map(|r| {
        vec![
            format!("\"{}\"", r.variant),
            r.untrained.to_string(),
            opt(r.median_le_10_by),
            r.median_at_50.to_string(),
            r.max_at_80.to_string(),
            r.cells_at_80.to_string(),
            r.wander_collisions.to_string(),
            r.wander_coverage.to_string(),
            r.selectivity.to_string(),
            r.all_side.to_string(),
            r.approach_reached.map_or(String::new(), |a| a.to_string()),
            r.follow_distance.map_or(String::new(), |a| a.to_string()),
            r.trials.to_string(),
        ]
    });
    Report {
        name: "sweep".into(),
        title: "Parameter sweep and ablations (Khepera, Fig 11 protocol)".into(),
        json: serde_json::json!({
            "experiment": "sweep",
            "base_params": ctx.params,
            "rows": rows,
        }),
        data: vec![(
            "sweep.csv".into(),
            csv(
                &[
                    "variant",
                    "untrained",
                    "median_le_10_by",
                    "median_at_50",
                    "max_at_80",
                    "cells_at_80",
                    "wander_collisions",
                    "wander_coverage",
                    "selectivity",
                    "all_side",
                    "approach_reached",
                    "follow_distance",
                    "trials",
                ],
                table,
            ),
        )],
        plots: vec![Plot {
            stem: "sweep".into(),
            figure: Figure::Lines {
                title: "Ablations: median learning curves".into(),
                x_label: "training collisions".into(),
                y_label: "median collision steps per 500".into(),
                series,
                bands: vec![],
                hlines: vec![],
            },
            caption: "The default against the printed equations and each departure removed; every row is in sweep.csv.".into(),
        }],
        claims,
    }
}
