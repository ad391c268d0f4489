//! The paper's experiments, one module each; each returns `Report`s.

pub mod approach;
pub mod hunger;
pub mod learning_curve;
pub mod multi_drive;
pub mod sweep;
pub mod target;
pub mod wander;
pub mod weights;

use crate::report::Report;
use operant_core::Params;
use operant_sim::{Body, Scenario};

/// The experiments, in the order `reproduce` runs them.
pub const NAMES: [&str; 8] = [
    "learning-curve",
    "wander",
    "weights",
    "approach",
    "multi-drive",
    "hunger",
    "target",
    "sweep",
];

/// A simulated robot: the body and the arena its experiments use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Robot {
    /// Khepera II in the cluttered 60 cm arena (Fig 13).
    Khepera,
    /// Pioneer 1 in the 8 x 6 m lab.
    Pioneer,
}

impl Robot {
    /// Its body and obstacle arena, with the proximity CSs only: the paper's
    /// single-drive avoidance network (Fig 2). In an arena without lights the
    /// light CSs carry only sensor noise, whose rises fire the reward UCS on
    /// about 5% of steps, and the pleasure drive then learns the proximity CSs
    /// through eq 5 and wins against fear with an unlearned map.
    pub fn setup(self) -> (Body, Scenario) {
        match self {
            Robot::Khepera => (
                Body::khepera().proximity_only(),
                builtin("khepera_cluttered"),
            ),
            Robot::Pioneer => (Body::pioneer(), builtin("pioneer_lab")),
        }
    }

    /// Its body and arena as `ctx` asks for them.
    pub fn setup_for(self, ctx: &Ctx) -> (Body, Scenario) {
        let (b, s) = self.setup();
        (if ctx.all_sensors { b.all_sensors() } else { b }, s)
    }

    /// The Fig 11 protocol for this robot in `scenario`: training runs to 80
    /// collisions (Fig 11's axis) for the Khepera, to 60 (section 5's "about
    /// 60") for the Pioneer, whose trained robot meets an obstacle only every
    /// few thousand steps in the lab's wide spaces; `ctx.explore` picks the
    /// explore order.
    pub fn protocol(
        self,
        ctx: &Ctx,
        body: &Body,
        scenario: &Scenario,
    ) -> operant_sim::learning_curve::Config {
        let cfg = operant_sim::learning_curve::Config {
            trials: ctx.trials,
            seed: ctx.seed,
            max_collisions: match self {
                Robot::Khepera => 80,
                Robot::Pioneer => 60,
            },
            ..Default::default()
        };
        if ctx.explore {
            cfg.explore(body, scenario)
        } else {
            cfg
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Robot::Khepera => "khepera",
            Robot::Pioneer => "pioneer",
        }
    }
}

/// A shipped scenario (compiled in).
pub fn builtin(name: &str) -> Scenario {
    Scenario::builtin(name).expect("shipped scenario")
}

/// What every experiment is given.
pub struct Ctx {
    /// The model's constants (the same for every robot but the layout).
    pub params: Params,
    /// First seed.
    pub seed: u64,
    /// Trials (seeds) per experiment.
    pub trials: usize,
    /// Trials of Figs 12 and 13 (the wander run, 60 training collisions).
    pub wander_trials: usize,
    /// Robots for `learning-curve` and `weights`.
    pub robots: Vec<Robot>,
    /// Use every sensor of the body, not the paper's six front ones (the
    /// layout of the FMUs' controller variants).
    pub all_sensors: bool,
    /// Train with the explore order (`learning_curve::Config::explore`), the
    /// doors' protocol before the brief order with executed nodes.
    pub explore: bool,
    /// Called with a short message as work progresses.
    pub progress: Box<dyn Fn(&str) + Send + Sync>,
}

/// Run one experiment by name.
pub fn run(name: &str, ctx: &Ctx) -> Result<Vec<Report>, String> {
    (ctx.progress)(name);
    match name {
        "learning-curve" => Ok(ctx
            .robots
            .iter()
            .map(|&r| learning_curve::run(ctx, r))
            .collect()),
        "wander" => Ok(ctx.robots.iter().map(|&r| wander::run(ctx, r)).collect()),
        "weights" => Ok(ctx.robots.iter().map(|&r| weights::run(ctx, r)).collect()),
        "approach" => Ok(vec![approach::run(ctx)]),
        "multi-drive" => Ok(vec![multi_drive::run(ctx)]),
        "hunger" => Ok(vec![hunger::run(ctx)]),
        "target" => Ok(vec![target::run(ctx)]),
        "sweep" => Ok(vec![sweep::run(ctx)]),
        other => Err(format!(
            "no experiment {other:?}; the experiments are: {}",
            NAMES.join(", ")
        )),
    }
}

/// Median of values (sorted copy); 0 for none.
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    operant_sim::learning_curve::median(&s)
}
