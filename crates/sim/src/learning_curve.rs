//! Fig 11: collisions in 500 steps against training collisions.
//!
//! From zero weights, training turns on each angular-map node in turn (back
//! and forth across the map) until a collision event or a brief time limit
//! (`training::NODE_TIME_S`), frees the robot after a collision (back off,
//! turn in place), turns it in place after a time limit, and moves to the next
//! node. "Turning on" a node makes it the desired node (its target angle), so
//! eq 7 credits G, the desired node, exactly as printed, while the map steers
//! (`forced = false`, the default); `forced = true` executes the node's
//! angular velocity (eq 10) instead, which learns avoidance as fast but a
//! weaker Fig 12 pattern (see the sweep).
//! Every `eval_every` training collisions, a copy of the controller with
//! learning off runs `eval_steps` steps from a new random start with no
//! target, and the steps spent in collision are counted, with the area covered.

use crate::training::{Driver, Explorer, Manoeuvre, Order, diagonal_steps, node_time_limit};
use crate::{Body, Scenario, World};
use operant_core::{Controller, Params, TrainCounts};
use serde::Serialize;

/// How to run the protocol.
#[derive(Debug, Clone, Serialize)]
pub struct Config {
    /// Independent trials (seeds `seed`, `seed + 1`, ...).
    pub trials: usize,
    /// Training stops after this many collision events.
    pub max_collisions: usize,
    /// Evaluate every this many training collisions (and before training).
    pub eval_every: usize,
    /// Steps per evaluation run.
    pub eval_steps: usize,
    /// Steps a node stays on without a collision before the next one; 0 means
    /// `training::NODE_TIME_S` (1 s) of robot time.
    pub node_time_limit: usize,
    /// First seed.
    pub seed: u64,
    /// Training executes the turned-on node (true, the default: every door's
    /// protocol), or only makes it the desired node and lets the map steer
    /// (false, section 5 read literally; kept to measure against).
    pub forced: bool,
    /// The order of nodes (`Brief` by default).
    pub protocol: Order,
    /// The get-free manoeuvre (`Sensed` by default).
    pub manoeuvre: Manoeuvre,
    /// Keep the controller after this many training collisions
    /// (`Trial::kept`, Fig 13's robot); 0 keeps none.
    pub keep_at: usize,
    /// Keep the controller of every evaluation (`Trial::checkpoints`), for
    /// `diagnose`.
    #[serde(skip)]
    pub keep_checkpoints: bool,
}

impl Config {
    /// The explore order: each node executed in turn, one way round the map,
    /// until a collision or the time to cross `scenario`'s diagonal (the
    /// doors' protocol before the brief order with executed nodes replaced it;
    /// kept to measure against).
    pub fn explore(self, body: &Body, scenario: &Scenario) -> Self {
        Self {
            forced: true,
            protocol: Order::Explore,
            node_time_limit: diagonal_steps(body, scenario),
            ..self
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Self {
            trials: 5,
            max_collisions: 80,
            eval_every: 5,
            eval_steps: 500,
            node_time_limit: 0,
            seed: 1,
            forced: true,
            protocol: Order::Brief,
            manoeuvre: Manoeuvre::Sensed,
            keep_at: 60,
            keep_checkpoints: false,
        }
    }
}

/// One evaluation run.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Eval {
    /// Steps spent in collision.
    pub collision_steps: usize,
    /// Distinct cells, one robot diameter square, the robot's centre visited:
    /// a robot that avoids by spinning in place scores 1 or 2.
    pub cells: usize,
    /// Cells the Braitenberg avoider (`braitenberg::evaluate`) visits from
    /// the same start in the same number of steps (0 where not measured).
    pub avoider_cells: usize,
}

/// One point of the curve over all trials.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Point {
    /// Training collisions so far.
    pub training_collisions: usize,
    /// Median of the trials' collision steps per `eval_steps`.
    pub median: f64,
    /// Best trial.
    pub min: usize,
    /// Worst trial.
    pub max: usize,
    /// Median cells visited (see `Eval::cells`).
    pub cells: f64,
    /// Trials that reached this point.
    pub n: usize,
}

/// The curve and each trial's raw counts.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// The body's name.
    pub robot: String,
    /// The protocol.
    pub config: Config,
    /// Median, min and max per evaluation point.
    pub points: Vec<Point>,
    /// trials[t][k]: trial t's evaluation k.
    pub trials: Vec<Vec<Eval>>,
}

/// One trial's evaluations and its trained controller.
#[derive(Debug, Clone)]
pub struct Trial {
    /// Evaluation before training and after every `eval_every` collisions.
    pub evals: Vec<Eval>,
    /// The controller at the end of training.
    pub controller: Controller,
    /// Training stopped at the step guard before `max_collisions`.
    pub stalled: bool,
    /// The protocol's counts: training cycles, manoeuvre cycles and contacts.
    pub counts: TrainCounts,
    /// The controller after `Config::keep_at` training collisions (Fig 13's
    /// robot), if training got there.
    pub kept: Option<Controller>,
    /// With `Config::keep_checkpoints`, the controller each evaluation of
    /// `evals` ran (the same index); empty otherwise.
    pub checkpoints: Vec<Controller>,
}

/// Fig 11's and Fig 13's counts as a run goes: collision steps, and the
/// cells of one body diameter the robot's centre visits.
#[derive(Debug, Clone)]
pub struct Tally {
    cell: f64,
    cells: Vec<(i64, i64)>,
    collision_steps: usize,
}

impl Tally {
    /// An empty tally for `body`, room for `steps` steps.
    pub fn new(body: &Body, steps: usize) -> Self {
        Self {
            cell: body.diameter(),
            cells: Vec::with_capacity(steps),
            collision_steps: 0,
        }
    }

    /// One step: where the robot is after it, and whether it was in collision.
    pub fn step(&mut self, world: &World, collided: bool) {
        self.collision_steps += collided as usize;
        self.cells.push((
            (world.pose.x / self.cell).floor() as i64,
            (world.pose.y / self.cell).floor() as i64,
        ));
    }

    /// The counts.
    pub fn eval(mut self) -> Eval {
        self.cells.sort_unstable();
        self.cells.dedup();
        Eval {
            collision_steps: self.collision_steps,
            cells: self.cells.len(),
            avoider_cells: 0,
        }
    }
}

/// A built-in robot by name (`khepera`, `pioneer` or `epuck`) with the
/// arena its Fig 11 runs in (all its sensors: callers pick the CSs).
pub fn robot(name: &str) -> Option<(Body, Scenario)> {
    let (body, arena) = match name {
        "khepera" => (Body::khepera(), "khepera_cluttered"),
        "pioneer" => (Body::pioneer(), "pioneer_lab"),
        "epuck" => (Body::epuck(), "epuck_boxes"),
        _ => return None,
    };
    Some((body, Scenario::builtin(arena)?))
}

/// Run `ctl` with learning off for `steps` steps from a random start (no target).
pub fn evaluate(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    seed: u64,
) -> Eval {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, seed);
    let mut driver = Driver::default();
    let mut tally = Tally::new(body, steps);
    for _ in 0..steps {
        let (_, collided) = driver.step(&mut c, &mut world, 0.0);
        tally.step(&world, collided);
    }
    tally.eval()
}

/// The true path of an evaluation run (learning off, no target), as `evaluate` drives it.
pub fn path(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    seed: u64,
) -> Vec<[f64; 2]> {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, seed);
    let mut driver = Driver::default();
    let mut out = Vec::with_capacity(steps + 1);
    out.push([world.pose.x, world.pose.y]);
    for _ in 0..steps {
        driver.step(&mut c, &mut world, 0.0);
        out.push([world.pose.x, world.pose.y]);
    }
    out
}

/// The seed of trial `seed`'s evaluation after `collisions` training
/// collisions (its start pose and noise), so other drivers can be evaluated
/// from the same starts.
pub fn eval_seed(seed: u64, collisions: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(collisions as u64)
}

/// One trial of the Fig 11 protocol from zero weights.
pub fn trial(params: &Params, body: &Body, scenario: &Scenario, cfg: &Config, seed: u64) -> Trial {
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(params.clone(), layout, wheels).expect("valid params");
    let mut world = World::new(body.clone(), scenario, seed);
    let eval_seed = |k: usize| eval_seed(seed, k);
    // Each evaluation beside the Braitenberg avoider's cells from the same start.
    let checkpoint = |ctl: &Controller, k: usize| Eval {
        avoider_cells: crate::braitenberg::evaluate(body, scenario, cfg.eval_steps, eval_seed(k))
            .cells,
        ..evaluate(ctl, body, scenario, cfg.eval_steps, eval_seed(k))
    };
    let mut evals = vec![checkpoint(&ctl, 0)];
    let mut checkpoints = Vec::new();
    if cfg.keep_checkpoints {
        checkpoints.push(ctl.clone());
    }
    let time_limit = match cfg.node_time_limit {
        0 => node_time_limit(body),
        n => n,
    };
    let tc = crate::training::config(
        body,
        cfg.protocol,
        time_limit,
        cfg.forced,
        cfg.manoeuvre,
        seed,
    );
    let mut explorer = Explorer::new(&ctl, body, tc).expect("the bodies' layouts train");
    let mut collisions = 0usize;
    let mut kept = None;
    for _ in 0..STEP_GUARD {
        if collisions >= cfg.max_collisions {
            break;
        }
        if explorer.step(&mut ctl, &mut world).collision_event {
            collisions += 1;
            if collisions == cfg.keep_at {
                kept = Some(ctl.clone());
            }
            if collisions.is_multiple_of(cfg.eval_every) {
                evals.push(checkpoint(&ctl, collisions));
                if cfg.keep_checkpoints {
                    checkpoints.push(ctl.clone());
                }
            }
        }
    }
    Trial {
        evals,
        controller: ctl,
        stalled: collisions < cfg.max_collisions,
        counts: explorer.trainer.counts(),
        kept,
        checkpoints,
    }
}

/// Training steps after which a trial gives up waiting for collisions.
pub const STEP_GUARD: usize = 2_000_000;

/// Median of a sorted, non-empty slice.
pub fn median(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The median, min and max curve over trials (each point over the trials
/// that reached it).
pub fn summarise(trials: &[Vec<Eval>], eval_every: usize) -> Vec<Point> {
    let len = trials.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|k| {
            let at: Vec<Eval> = trials.iter().filter_map(|t| t.get(k).copied()).collect();
            let mut c: Vec<f64> = at.iter().map(|e| e.collision_steps as f64).collect();
            let mut cells: Vec<f64> = at.iter().map(|e| e.cells as f64).collect();
            c.sort_by(f64::total_cmp);
            cells.sort_by(f64::total_cmp);
            Point {
                training_collisions: k * eval_every,
                median: median(&c),
                min: c[0] as usize,
                max: c[c.len() - 1] as usize,
                cells: median(&cells),
                n: at.len(),
            }
        })
        .collect()
}

/// All trials, their curve, and the trained controllers.
pub fn run(params: &Params, body: &Body, scenario: &Scenario, cfg: &Config) -> (Curve, Vec<Trial>) {
    let trials = crate::par::map(cfg.trials, |t| {
        trial(params, body, scenario, cfg, cfg.seed + t as u64)
    });
    let evals: Vec<Vec<Eval>> = trials.iter().map(|t| t.evals.clone()).collect();
    let curve = Curve {
        robot: body.name.clone(),
        config: cfg.clone(),
        points: summarise(&evals, cfg.eval_every),
        trials: evals,
    };
    (curve, trials)
}
