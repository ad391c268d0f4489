//! Fig 13 on the Khepera: the Fig 11 protocol and evaluation with the wander
//! preset (`params/khepera_wander.toml`), whose trained robot moves through the
//! cluttered arena instead of turning in place as the defaults' does.

use super::{Ctx, Robot, learning_curve};
use crate::report::{Claim, Report};
use operant_core::Params;

/// The preset as shipped (compiled in, so `reproduce` needs no files).
pub const PRESET: &str = include_str!("../../../../params/khepera_wander.toml");

/// The preset's Params; `None` if the shipped file does not parse or validate.
pub fn params() -> Option<Params> {
    let p: Params = toml::from_str(PRESET).ok()?;
    p.validate().ok().map(|_| p)
}

/// Train and evaluate the Khepera with the preset (`ctx.params` is not used).
pub fn run(ctx: &Ctx) -> Report {
    let Some(params) = params() else {
        return Report {
            name: "wander_khepera".into(),
            title: "Fig 13 on the Khepera: the wander preset".into(),
            json: serde_json::Value::Null,
            data: vec![],
            plots: vec![],
            claims: vec![Claim::bar(
                "the shipped preset loads",
                "-",
                "no".into(),
                false,
            )],
        };
    };
    let c = Ctx {
        params,
        seed: ctx.seed,
        trials: ctx.trials,
        robots: vec![Robot::Khepera],
        all_sensors: ctx.all_sensors,
        explore: ctx.explore,
        progress: Box::new(|_| {}),
    };
    let mut r = learning_curve::run(&c, Robot::Khepera);
    let rename = |s: &str| {
        s.replace("learning_curve_khepera", "wander_khepera")
            .replace("paths_khepera", "paths_khepera_wander")
    };
    r.name = rename(&r.name);
    r.title = "Fig 13 on the Khepera: the wander preset (params/khepera_wander.toml)".into();
    for (file, _) in &mut r.data {
        *file = rename(file);
    }
    for p in &mut r.plots {
        p.stem = rename(&p.stem);
        p.caption = format!("{} With the wander preset.", p.caption);
    }
    // Fig 11's bars belong to the default Params; here they are information,
    // and the one bar is that the trained robot wanders without collisions.
    let last = r
        .json
        .get("points")
        .and_then(|p| p.as_array())
        .and_then(|p| p.last())
        .cloned()
        .unwrap_or_default();
    let num = |k: &str| last.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let (cells, median) = (num("cells"), num("median"));
    for claim in &mut r.claims {
        claim.pass = None;
    }
    r.claims.push(Claim::bar(
        "after training, median cells covered in 500 steps (at least 10) and collision steps per 500 (at most 10)",
        "the robot wanders a cluttered arena while avoiding collisions (Fig 13)",
        format!("{cells} cells, {median} collision steps"),
        cells >= 10.0 && median <= 10.0,
    ));
    r
}
