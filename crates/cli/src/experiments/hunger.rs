//! Fig 9: the hunger cycle's traces and fullness against meal size.

use super::Ctx;
use crate::plot::{Band, Figure, Series};
use crate::report::{Claim, Plot, Report, csv};
use operant_sim::hunger;

/// Food windows of the trace: a long offer (the meal ends by itself), a
/// snack, and a second long offer.
pub const FOOD: [(usize, usize); 3] = [(100, 400), (650, 670), (1000, 1400)];
/// Meal sizes (time units offered) for the fullness curve.
pub const SIZES: [usize; 7] = [5, 10, 20, 40, 80, 160, 1000];

/// Run the cycle over 1500 time units and the meal-size series.
pub fn run(ctx: &Ctx) -> Report {
    let p = &ctx.params.hunger;
    let tr = hunger::trace(p, 1500, |t| FOOD.iter().any(|&(a, b)| (a..b).contains(&t)));
    let meals: Vec<hunger::Meal> = SIZES.iter().map(|&m| hunger::meal(p, m)).collect();
    let full: Vec<usize> = meals.iter().map(|m| m.fullness).collect();
    let distinct: Vec<&hunger::Meal> = meals
        .iter()
        .enumerate()
        .filter(|(i, m)| *i == 0 || m.eaten != meals[i - 1].eaten)
        .map(|(_, m)| m)
        .collect();
    let increasing = distinct.windows(2).all(|w| w[0].fullness < w[1].fullness);
    let small = meals
        .iter()
        .find(|m| m.offered == 10)
        .map_or(0, |m| m.fullness);
    let large = meals.last().map_or(0, |m| m.fullness);
    let claims = vec![
        Claim::bar(
            "fullness strictly increasing in meal size",
            "larger meals give longer fullness (Fig 9)",
            format!(
                "{} over {} distinct meal sizes (eaten {:?} -> fullness {:?})",
                if increasing { "yes" } else { "no" },
                distinct.len(),
                distinct.iter().map(|m| m.eaten).collect::<Vec<_>>(),
                distinct.iter().map(|m| m.fullness).collect::<Vec<_>>()
            ),
            increasing && distinct.len() >= 3,
        ),
        Claim::info(
            "fullness after a small and after a full meal, time units",
            "about 150 and about 250 (Fig 9)",
            format!("{small} and {large}"),
        ),
    ];
    let h: Vec<(f64, f64)> = tr.iter().map(|s| (s.t as f64, s.hunger)).collect();
    let f: Vec<(f64, f64)> = tr.iter().map(|s| (s.t as f64, s.food)).collect();
    let lo = tr
        .iter()
        .flat_map(|s| [s.hunger, s.food])
        .fold(0.0f64, f64::min);
    let hi = tr
        .iter()
        .flat_map(|s| [s.hunger, s.food])
        .fold(0.0f64, f64::max);
    let band: Vec<(f64, f64, f64)> = tr
        .iter()
        .map(|s| (s.t as f64, lo, if s.eating > 0.0 { hi } else { lo }))
        .collect();
    let rows = tr.iter().map(|s| {
        vec![
            s.t.to_string(),
            u8::from(s.food_present).to_string(),
            s.hunger.to_string(),
            s.food.to_string(),
            s.eating.to_string(),
        ]
    });
    let meal_rows = meals.iter().map(|m| {
        vec![
            m.offered.to_string(),
            m.eaten.to_string(),
            m.fullness.to_string(),
        ]
    });
    Report {
        name: "hunger".into(),
        title: "Hunger cycle (Fig 9)".into(),
        json: serde_json::json!({
            "experiment": "hunger",
            "params": p,
            "food_windows": FOOD,
            "trace": tr,
            "meals": meals,
        }),
        data: vec![
            (
                "hunger_trace.csv".into(),
                csv(&["t", "food_present", "hunger", "food", "eating"], rows),
            ),
            (
                "hunger_meals.csv".into(),
                csv(&["offered", "eaten", "fullness"], meal_rows),
            ),
        ],
        plots: vec![
            Plot {
                stem: "hunger_trace".into(),
                figure: Figure::Lines {
                    title: "Fig 9: hunger and eat/fast over 1500 time units".into(),
                    x_label: "time units".into(),
                    y_label: "dipole output".into(),
                    series: vec![
                        Series {
                            label: "hunger (on > 0, full < 0)".into(),
                            points: h,
                            color: 0,
                        },
                        Series {
                            label: "food dipole: eat (> 0) / fast (< 0)".into(),
                            points: f,
                            color: 1,
                        },
                    ],
                    bands: vec![Band {
                        label: "eating".into(),
                        points: band,
                        color: 2,
                    }],
                    hlines: vec![],
                },
                caption: format!(
                    "Food is offered in the windows {FOOD:?}; the robot eats only while hungry."
                ),
            },
            Plot {
                stem: "hunger_fullness".into(),
                figure: Figure::Lines {
                    title: "Fullness against meal size".into(),
                    x_label: "time units eaten".into(),
                    y_label: "time units of fullness".into(),
                    series: vec![Series {
                        label: "fullness".into(),
                        points: meals
                            .iter()
                            .map(|m| (m.eaten as f64, m.fullness as f64))
                            .collect(),
                        color: 0,
                    }],
                    bands: vec![],
                    hlines: vec![
                        (150.0, "Fig 9 small meal".into()),
                        (250.0, "Fig 9 large meal".into()),
                    ],
                },
                caption: format!(
                    "Meals offered for {SIZES:?} time units after a fast; fullness {full:?}."
                ),
            },
        ],
        claims,
    }
}
