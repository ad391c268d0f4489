//! Fig 11 as the paper plots it: the worst of the trials, at every
//! checkpoint from 50 training collisions on, not the median at one, and the
//! wedges `diagnose` finds (docs/findings.md).

use operant_core::Params;
use operant_sim::diagnose::{self, Kind};
use operant_sim::learning_curve::{self, Config, Curve};
use operant_sim::{Body, Scenario};

/// A built-in robot with its proximity CSs, in its Fig 11 arena.
fn setup(name: &str) -> (Body, Scenario) {
    let (body, sc) = learning_curve::robot(name).unwrap();
    (body.proximity_only(), sc)
}

fn khepera() -> (Body, Scenario) {
    setup("khepera")
}

fn pioneer() -> (Body, Scenario) {
    setup("pioneer")
}

fn epuck() -> (Body, Scenario) {
    setup("epuck")
}

fn curve(params: &Params, (body, sc): &(Body, Scenario), trials: usize) -> Curve {
    let cfg = Config {
        trials,
        ..Config::default()
    };
    learning_curve::run(params, body, sc, &cfg).0
}

/// Each trial's collision steps at `k` training collisions.
fn at(c: &Curve, k: usize) -> Vec<usize> {
    let i = k / c.config.eval_every;
    c.trials.iter().map(|t| t[i].collision_steps).collect()
}

#[test]
fn fig11_khepera_worst_of_five_at_most_25_at_every_checkpoint_from_50() {
    let c = curve(&Params::default(), &khepera(), 5);
    for k in (50..=80).step_by(5) {
        let v = at(&c, k);
        assert!(v.iter().all(|&s| s <= 25), "at {k}: {v:?}");
        let p = &c.points[k / 5];
        assert!(p.median <= 10.0, "median at {k}: {}", p.median);
    }
    assert!(
        c.points[0].median >= 400.0,
        "untrained: {}",
        c.points[0].median
    );
    // The escape as it was: trials stuck at 400-500 (498 and 461 among them).
    let old = Params {
        escape_persist: false,
        ..Params::default()
    };
    let c = curve(&old, &khepera(), 5);
    let worst = (50..=80)
        .step_by(5)
        .map(|k| *at(&c, k).iter().max().unwrap());
    assert!(worst.max().unwrap() > 400);
}

#[test]
fn fig11_khepera_18_of_20_trials_at_most_25_at_every_checkpoint_from_50() {
    let (new, old) = (
        curve(&Params::default(), &khepera(), 20),
        curve(
            &Params {
                escape_persist: false,
                ..Params::default()
            },
            &khepera(),
            20,
        ),
    );
    let ok = |c: &Curve, k: usize| at(c, k).iter().filter(|&&s| s <= 25).count();
    for k in (50..=80).step_by(5) {
        assert!(ok(&new, k) >= 18, "at {k}: {:?}", at(&new, k));
    }
    assert!(ok(&old, 50) <= 14, "the old escape: {:?}", at(&old, 50));
}

#[test]
fn every_checkpoint_carries_the_braitenberg_avoiders_cells_from_the_same_start() {
    let c = curve(&Params::default(), &khepera(), 2);
    for e in c.trials.iter().flatten() {
        assert!(e.avoider_cells > 0, "{e:?}");
    }
    let json = serde_json::to_value(&c).unwrap();
    assert!(json["trials"][0][0]["avoider_cells"].as_u64().unwrap() > 0);
}

/// The Flip and Pinned wedges from 50 training collisions on, over `trials`.
fn stuck(params: &Params, robot: &(Body, Scenario), trials: usize) -> Vec<diagnose::Wedge> {
    let cfg = Config {
        trials,
        ..Config::default()
    };
    diagnose::wedges(params, &robot.0, &robot.1, &cfg, 25)
        .into_iter()
        .filter(|w| w.training_collisions >= 50 && matches!(w.kind, Kind::Flip | Kind::Pinned))
        .collect()
}

#[test]
fn no_trained_robot_stays_stuck_flipping_or_pinned_on_any_body() {
    let old = Params {
        escape_persist: false,
        ..Params::default()
    };
    for (name, robot, trials) in [
        ("khepera", khepera(), 20),
        ("epuck", epuck(), 20),
        ("pioneer", pioneer(), 10),
    ] {
        let now = stuck(&Params::default(), &robot, trials);
        assert!(
            now.is_empty(),
            "{name}: {:?}",
            now.iter()
                .map(|w| (w.seed, w.training_collisions, w.kind))
                .collect::<Vec<_>>()
        );
        // What the diagnosis found before: the Khepera and the e-puck flip
        // between the map's ends, the octagon Pioneer is pinned.
        let was = stuck(&old, &robot, trials);
        let kind = if name == "pioneer" {
            Kind::Pinned
        } else {
            Kind::Flip
        };
        assert!(
            was.iter().filter(|w| w.kind == kind).count() >= 5,
            "{name}: {} {kind:?}",
            was.len()
        );
    }
}
