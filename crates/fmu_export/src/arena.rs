//! `OperantArena`: the simulator's robot in a scenario as a co-simulation
//! model. Inputs are wheel speeds; outputs the raw readings of every sensor,
//! the collision UCS, a light-increase flag and the true pose.

use crate::controller::body;
use crate::model::{Description, Model};
use crate::vars::{Header, Value, Var};
use operant_core::SensorFrame;
use operant_sim::{Body, Scenario, World};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The most physics steps one doStep runs (200 s at the bodies' 10 ms):
/// a step size, or a restored time step, that asks for more is refused
/// rather than left to run for hours.
pub const MAX_PHYSICS_STEPS: usize = 20_000;

/// (modelIdentifier, body, default scenario): the arena variants.
pub const VARIANTS: [(&str, &str, &str); 3] = [
    ("OperantArenaKhepera", "khepera", "khepera_cluttered"),
    ("OperantArenaPioneer", "pioneer", "pioneer_lab"),
    ("OperantArenaEpuck", "epuck", "epuck_boxes"),
];

/// A rise of summed normalised light above this sets `light_increase` (the
/// reward UCS as `Params::reward_threshold` defines it by default).
pub const LIGHT_INCREASE: f64 = 0.02;

#[derive(Debug, Clone, Copy)]
struct Idx {
    scenario: usize,
    seed: usize,
    wheel_left: usize,
    wheel_right: usize,
    proximity: usize,
    light: usize,
    collision: usize,
    light_increase: usize,
    x: usize,
    end: usize,
}

fn table(b: &Body, default_scenario: &str) -> (Vec<Var>, Idx) {
    let mut v = Vec::new();
    let scenario = v.len();
    v.push(Var::parameter(
        "scenario",
        Value::String(default_scenario.into()),
        "A built-in scenario's name, or a TOML file in the FMU's resources.",
    ));
    let seed = v.len();
    v.push(
        Var::parameter(
            "seed",
            Value::Integer(1),
            "Seed of the start pose, sensor noise and slip. Dimensionless (any integer).",
        )
        .range(Some(0.0), None),
    );
    let m = b.max_wheel_speed;
    let wheel_left = v.len();
    v.push(
        Var::input("wheel_left", Value::Real(0.0), "left wheel speed")
            .unit("m/s")
            .range(Some(-m), Some(m)),
    );
    let wheel_right = v.len();
    v.push(
        Var::input("wheel_right", Value::Real(0.0), "right wheel speed")
            .unit("m/s")
            .range(Some(-m), Some(m)),
    );
    let sonar = matches!(b.range, operant_sim::body::RangeModel::Sonar { .. });
    let proximity = v.len();
    for (i, p) in b.proximity.iter().enumerate() {
        let mut var = Var::output(
            &format!("proximity[{}]", i + 1),
            Value::Real(0.0),
            &format!(
                "{} at {:+.0} deg",
                if sonar {
                    "sonar range"
                } else {
                    "IR proximity (larger = closer)"
                },
                p.heading_deg
            ),
        );
        if sonar {
            var.unit = Some("mm");
        }
        v.push(var);
    }
    let light = v.len();
    for (i, p) in b.light_sensors.iter().enumerate() {
        v.push(Var::output(
            &format!("light[{}]", i + 1),
            Value::Real(0.0),
            &format!(
                "ambient light at {:+.0} deg (lower = brighter)",
                p.heading_deg
            ),
        ));
    }
    let collision = v.len();
    v.push(Var::output(
        "collision",
        Value::Boolean(false),
        "the UCS: the body pushes into an obstacle, or a sonar reads its minimum range",
    ));
    let light_increase = v.len();
    v.push(Var::output(
        "light_increase",
        Value::Boolean(false),
        "summed normalised light rose by more than 0.02 since the last step",
    ));
    let x = v.len();
    v.push(Var::output("x", Value::Real(0.0), "true position x").unit("m"));
    v.push(Var::output("y", Value::Real(0.0), "true position y").unit("m"));
    v.push(
        Var::output(
            "theta",
            Value::Real(0.0),
            "true heading, counter-clockwise from +x",
        )
        .unit("rad"),
    );
    let end = v.len();
    (
        v,
        Idx {
            scenario,
            seed,
            wheel_left,
            wheel_right,
            proximity,
            light,
            collision,
            light_increase,
            x,
            end,
        },
    )
}

/// The descriptions of every arena variant.
pub fn descriptions() -> Vec<Description> {
    VARIANTS
        .iter()
        .map(|&(id, b, sc)| Description {
            header: Header {
                model_identifier: id,
                model_name: id,
                description: "A differential-drive robot in a 2D arena (operant-sim): wheel speeds in, raw sensor readings, collision and pose out",
                step_size: body(b).dt,
            },
            vars: table(&body(b), sc).0,
            make: match b {
                "pioneer" => {
                    |r| Ok(Box::new(ArenaModel::new("pioneer", "pioneer_lab", r)) as Box<dyn Model>)
                }
                "epuck" => {
                    |r| Ok(Box::new(ArenaModel::new("epuck", "epuck_boxes", r)) as Box<dyn Model>)
                }
                _ => |r| {
                    Ok(Box::new(ArenaModel::new("khepera", "khepera_cluttered", r)) as Box<dyn Model>)
                },
            },
        })
        .collect()
}

#[derive(Serialize, Deserialize)]
struct Saved {
    scenario: String,
    seed: i32,
    wheels: (f64, f64),
    world: Option<World>,
    frame: SensorFrame,
    collided: bool,
    light_increase: bool,
    brightness: Option<f64>,
}

/// One arena instance.
pub struct ArenaModel {
    idx: Idx,
    body: Body,
    resources: Option<PathBuf>,
    scenario: String,
    seed: i32,
    wheels: (f64, f64),
    world: Option<World>,
    frame: SensorFrame,
    collided: bool,
    light_increase: bool,
    brightness: Option<f64>,
}

impl ArenaModel {
    /// An instance with start values.
    pub fn new(body_name: &str, scenario: &str, resources: Option<&Path>) -> Self {
        let b = body(body_name);
        let (_, idx) = table(&b, scenario);
        let frame = SensorFrame {
            proximity: vec![0.0; b.used_proximity.len()],
            light: vec![0.0; b.used_light.len()],
            ..Default::default()
        };
        Self {
            idx,
            body: b,
            resources: resources.map(Path::to_path_buf),
            scenario: scenario.into(),
            seed: 1,
            wheels: (0.0, 0.0),
            world: None,
            frame,
            collided: false,
            light_increase: false,
            brightness: None,
        }
    }

    fn load_scenario(&self) -> Result<Scenario, String> {
        if let Some(s) = Scenario::builtin(&self.scenario) {
            return Ok(s);
        }
        let dir = self.resources.as_ref().ok_or_else(|| {
            format!(
                "scenario {:?} is not built in ({}) and the FMU has no resources directory",
                self.scenario,
                Scenario::builtin_names().collect::<Vec<_>>().join(", ")
            )
        })?;
        let name = Path::new(&self.scenario);
        if name.components().count() != 1 {
            return Err(format!(
                "scenario {:?}: give a file name inside resources/",
                self.scenario
            ));
        }
        let f = dir.join(name);
        let text = std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        Scenario::from_toml(&text).map_err(|e| format!("{}: {e}", f.display()))
    }

    /// Read the sensors into the outputs (as `training::Driver` does at a step's start).
    fn sense(&mut self) {
        if let Some(w) = &mut self.world {
            w.sense(&mut self.frame);
            self.frame.collision = self.collided || w.at_minimum_range(&self.frame);
            let (layout, _) = self.body.layout();
            let b: f64 = self
                .frame
                .light
                .iter()
                .zip(&layout.light)
                .map(|(&r, p)| {
                    let (g, o) = p.affine();
                    (o + g * r).clamp(0.0, 1.0)
                })
                .sum();
            self.light_increase = self
                .brightness
                .is_some_and(|last| b - last > LIGHT_INCREASE);
            self.brightness = Some(b);
        }
    }
}

impl Model for ArenaModel {
    fn get(&self, vr: usize) -> Value {
        let i = self.idx;
        let pose = self.world.as_ref().map(|w| w.pose).unwrap_or_default();
        match vr {
            v if v == i.scenario => Value::String(self.scenario.clone()),
            v if v == i.seed => Value::Integer(self.seed),
            v if v == i.wheel_left => Value::Real(self.wheels.0),
            v if v == i.wheel_right => Value::Real(self.wheels.1),
            v if v >= i.proximity && v < i.light => {
                Value::Real(self.frame.proximity[v - i.proximity])
            }
            v if v >= i.light && v < i.collision => Value::Real(self.frame.light[v - i.light]),
            v if v == i.collision => Value::Boolean(self.frame.collision),
            v if v == i.light_increase => Value::Boolean(self.light_increase),
            v if v == i.x => Value::Real(pose.x),
            v if v == i.x + 1 => Value::Real(pose.y),
            _ => Value::Real(pose.theta),
        }
    }

    fn set(&mut self, vr: usize, v: Value) -> Result<(), String> {
        let i = self.idx;
        match (vr, v) {
            (k, Value::String(s)) if k == i.scenario => self.scenario = s,
            (k, Value::Integer(n)) if k == i.seed => self.seed = n,
            (k, Value::Real(x)) if k == i.wheel_left => self.wheels.0 = x,
            (k, Value::Real(x)) if k == i.wheel_right => self.wheels.1 = x,
            (k, _) if k < i.end => return Err(format!("variable {k} cannot be set")),
            (k, _) => return Err(format!("no variable {k}")),
        }
        Ok(())
    }

    fn initialize(&mut self) -> Result<(), String> {
        let sc = self.load_scenario()?;
        let seed =
            u64::try_from(self.seed).map_err(|_| format!("seed = {} must be >= 0", self.seed))?;
        self.world = Some(World::new(self.body.clone(), &sc, seed));
        self.collided = false;
        self.brightness = None;
        self.sense();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let w = self.world.as_mut().ok_or("not initialised")?;
        let steps = (h / w.body.dt).round();
        if steps.is_nan() || steps > MAX_PHYSICS_STEPS as f64 {
            return Err(format!(
                "communicationStepSize {h} s is {steps} physics steps of {} s; at most {MAX_PHYSICS_STEPS} per doStep (split the step)",
                w.body.dt
            ));
        }
        let n = (steps as usize).max(1);
        let mut hit = false;
        for _ in 0..n {
            hit |= w.drive(self.wheels.0, self.wheels.1);
        }
        self.collided = hit;
        self.sense();
        Ok(())
    }

    fn save(&self) -> Result<Vec<u8>, String> {
        serde_json::to_vec(&Saved {
            scenario: self.scenario.clone(),
            seed: self.seed,
            wheels: self.wheels,
            world: self.world.clone(),
            frame: self.frame.clone(),
            collided: self.collided,
            light_increase: self.light_increase,
            brightness: self.brightness,
        })
        .map_err(|e| e.to_string())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let s: Saved = serde_json::from_slice(bytes).map_err(|e| format!("saved state: {e}"))?;
        if s.frame.proximity.len() != self.frame.proximity.len()
            || s.frame.light.len() != self.frame.light.len()
        {
            return Err("saved state is for another body".into());
        }
        // A world is checked and its body-derived parts derived again, so
        // that a damaged state is refused here, not met as a panic mid-step.
        let world = s
            .world
            .map(operant_sim::World::restored)
            .transpose()
            .map_err(|e| e.to_string())?;
        self.scenario = s.scenario;
        self.seed = s.seed;
        self.wheels = s.wheels;
        self.world = world;
        self.frame = s.frame;
        self.collided = s.collided;
        self.light_increase = s.light_increase;
        self.brightness = s.brightness;
        Ok(())
    }
}
