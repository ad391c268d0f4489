//! Why a trained robot stays in contact in Fig 11's evaluation (learning
//! off, a new start, the controller alone): for every evaluation over a
//! threshold of collision steps, the longest contact, where it was, what the
//! sensors and the map did through it, and what learning changed since the
//! checkpoint before. `cargo run --release -p operant-sim --example
//! diagnose` prints it; docs/findings.md reads it.

use crate::learning_curve::{self, Config, eval_seed};
use crate::training::Driver;
use crate::world::Pose2;
use crate::{Body, Scenario, World};
use operant_core::{Controller, Params};
use serde::Serialize;

/// How a contact lasted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// The winner flips between the two sides of the map step after step
    /// and the robot does not get away: eq 10 on a near tie.
    Flip,
    /// One command repeated while the robot does not move: a motion the
    /// body cannot make against the obstacle.
    Pinned,
    /// Many short contacts: the robot keeps touching as it moves along.
    Scrape,
    /// None of these.
    Other,
}

/// One evaluation over the threshold.
#[derive(Debug, Clone, Serialize)]
pub struct Wedge {
    /// The trial's seed.
    pub seed: u64,
    /// Training collisions before this evaluation.
    pub training_collisions: usize,
    /// Steps in collision of the evaluation's `eval_steps`.
    pub collision_steps: usize,
    /// Contact episodes (runs of collision steps).
    pub contacts: usize,
    /// Steps of the longest one, and the step it began at.
    pub longest: usize,
    /// The step the longest contact began at.
    pub start: usize,
    /// The robot's pose there.
    pub pose: Pose2,
    /// Eq 1's x of the proximity CSs at its first step.
    pub sensors: Vec<f64>,
    /// Steps each node of the map won through it (eq 10's J).
    pub winners: Vec<usize>,
    /// Steps on which the winner was on the other side of the map from the
    /// step before.
    pub flips: usize,
    /// Mean fear drive (eq 2) through it.
    pub fear: f64,
    /// Eq 9's conditioned input (the map less its excitatory Gaussian) at
    /// its first step, one value per node: the winner's and its neighbours'
    /// inhibition.
    pub inhibition: Vec<f64>,
    /// How far the robot's centre got from where the contact began, m.
    pub moved: f64,
    /// Per proximity CS, the summed change |dz| of its map weights (eq 7)
    /// since the checkpoint before.
    pub weight_change: Vec<f64>,
    /// What kind of contact it was.
    pub kind: Kind,
}

/// Every evaluation of `cfg`'s trials with more than `threshold` collision
/// steps, diagnosed.
pub fn wedges(
    params: &Params,
    body: &Body,
    scenario: &Scenario,
    cfg: &Config,
    threshold: usize,
) -> Vec<Wedge> {
    let cfg = Config {
        keep_checkpoints: true,
        ..cfg.clone()
    };
    let (_, trials) = learning_curve::run(params, body, scenario, &cfg);
    let mut out = Vec::new();
    for (t, trial) in trials.iter().enumerate() {
        let seed = cfg.seed + t as u64;
        for (k, e) in trial.evals.iter().enumerate() {
            if e.collision_steps <= threshold {
                continue;
            }
            let collisions = k * cfg.eval_every;
            let ctl = &trial.checkpoints[k];
            let before = k.checked_sub(1).map(|b| &trial.checkpoints[b]);
            out.push(diagnose(
                ctl, before, body, scenario, &cfg, seed, collisions,
            ));
        }
    }
    out
}

/// One step of a replayed evaluation.
struct Step {
    pose: Pose2,
    collided: bool,
    winner: usize,
    fear: f64,
    x: Vec<f64>,
    conditioned: Vec<f64>,
}

/// Replay the evaluation `learning_curve::evaluate` ran and diagnose it.
fn diagnose(
    ctl: &Controller,
    before: Option<&Controller>,
    body: &Body,
    scenario: &Scenario,
    cfg: &Config,
    seed: u64,
    collisions: usize,
) -> Wedge {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, eval_seed(seed, collisions));
    let mut driver = Driver::default();
    let np = c.layout().proximity.len();
    let nodes = c.params().nodes;
    let steps: Vec<Step> = (0..cfg.eval_steps)
        .map(|_| {
            let pose = world.pose;
            let (cmd, collided) = driver.step(&mut c, &mut world, 0.0);
            Step {
                pose,
                collided,
                winner: cmd.winner as usize,
                fear: cmd.fear,
                x: c.cs_activity()[..np].to_vec(),
                conditioned: c
                    .map_activity()
                    .iter()
                    .zip(c.excitatory())
                    .map(|(m, g)| m - g)
                    .collect(),
            }
        })
        .collect();
    // Contact episodes: runs of steps that ended in collision.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        match runs.last_mut() {
            Some((start, len)) if s.collided && *start + *len == i => *len += 1,
            _ if s.collided => runs.push((i, 1)),
            _ => {}
        }
    }
    let (start, longest) = runs.iter().copied().max_by_key(|r| r.1).unwrap_or((0, 0));
    let episode = &steps[start..start + longest];
    let mut winners = vec![0; nodes];
    let side = |j: usize| (j * 2 + 1).cmp(&nodes);
    let mut flips = 0;
    for (i, s) in episode.iter().enumerate() {
        winners[s.winner] += 1;
        if i > 0 {
            let (a, b) = (side(episode[i - 1].winner), side(s.winner));
            flips += usize::from(a != b && a.is_ne() && b.is_ne());
        }
    }
    let first = episode.first().unwrap_or(&steps[0]);
    let moved = episode
        .iter()
        .map(|s| (s.pose.x - first.pose.x).hypot(s.pose.y - first.pose.y))
        .fold(0.0, f64::max);
    let fear = episode.iter().map(|s| s.fear).sum::<f64>() / longest.max(1) as f64;
    let weight_change = (0..np)
        .map(|i| {
            let now = &ctl.state().zm_fear.as_slice()[i * nodes..(i + 1) * nodes];
            before.map_or(0.0, |b| {
                let was = &b.state().zm_fear.as_slice()[i * nodes..(i + 1) * nodes];
                now.iter().zip(was).map(|(a, b)| (a - b).abs()).sum()
            })
        })
        .collect();
    let top = winners.iter().copied().max().unwrap_or(0);
    let still = moved < body.radius;
    let kind = if runs.len() >= 5 && longest * 4 < runs.iter().map(|r| r.1).sum::<usize>() {
        Kind::Scrape
    } else if still && flips * 2 >= longest {
        Kind::Flip
    } else if still && top * 5 >= longest * 4 {
        Kind::Pinned
    } else {
        Kind::Other
    };
    Wedge {
        seed,
        training_collisions: collisions,
        collision_steps: runs.iter().map(|r| r.1).sum(),
        contacts: runs.len(),
        longest,
        start,
        pose: first.pose,
        sensors: first.x.clone(),
        winners,
        flips,
        fear,
        inhibition: first.conditioned.clone(),
        moved,
        weight_change,
        kind,
    }
}
