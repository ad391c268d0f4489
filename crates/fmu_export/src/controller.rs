//! `OperantController`: the learning controller as a co-simulation model.
//! One network cycle (eqs 1-11) per doStep on the inputs set before it; with
//! the `train` input true, one cycle of section 5's training protocol (core's
//! `Trainer`), whose wheel outputs carry the node or the get-free manoeuvre.
//! Variants differ only in the sensor layout: one row of `VARIANTS` each.

use crate::model::{Description, Model};
use crate::vars::{Header, Value, Var};
use operant_core::{
    Controller, MotorCommand, Params, Phase, SensorFrame, SensorLayout, Snapshot, TrainStep,
    Trainer, TrainingConfig, Wheels,
};
use operant_sim::Body;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

/// (modelIdentifier, body): the controller variants. The layout is the body's
/// with every sensor used, so it matches `OperantArena` of the same body.
pub const VARIANTS: [(&str, &str); 3] = [
    ("OperantControllerKhepera", "khepera"),
    ("OperantControllerPioneer", "pioneer"),
    ("OperantControllerEpuck", "epuck"),
];

/// The resources file that, when present, holds the start state: a
/// controller `Snapshot` as `operant experiment weights` writes it.
pub const START_STATE: &str = "start_state.json";

/// A body by name, with every sensor it has in use.
pub fn body(name: &str) -> Body {
    match name {
        "pioneer" => Body::pioneer(),
        "epuck" => Body::epuck(),
        _ => Body::khepera(),
    }
    .all_sensors()
}

/// Core's `Params` flattened to (name, value): the FMU's parameters, derived
/// from the serde type so that they cannot drift from it.
pub fn param_values(p: &Params) -> Vec<(String, Value)> {
    flatten("", &serde_json::to_value(p).unwrap_or_default())
}

/// Section 5's protocol settings as `training.*` parameters (the rear CSs
/// are the body's, not a parameter).
pub fn training_values(t: &TrainingConfig) -> Vec<(String, Value)> {
    flatten("training", &serde_json::to_value(t).unwrap_or_default())
}

/// A serde value flattened to (dotted name, scalar value); lists are left out.
fn flatten(prefix: &str, v: &serde_json::Value) -> Vec<(String, Value)> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, Value)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let name = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&name, x, out);
                }
            }
            serde_json::Value::Bool(b) => out.push((prefix.into(), Value::Boolean(*b))),
            serde_json::Value::String(s) => out.push((prefix.into(), Value::String(s.clone()))),
            serde_json::Value::Number(n) => out.push((
                prefix.into(),
                match n.as_i64() {
                    Some(i) => Value::Integer(i32::try_from(i).unwrap_or(i32::MAX)),
                    None => Value::Real(n.as_f64().unwrap_or(0.0)),
                },
            )),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(prefix, v, &mut out);
    out
}

/// (name, value) pairs back to a JSON object, `group.field` names nested.
fn unflatten<'a>(values: impl Iterator<Item = &'a (String, Value)>) -> serde_json::Value {
    let mut root = serde_json::Map::new();
    for (name, v) in values {
        let j = match v {
            Value::Real(x) => serde_json::json!(x),
            Value::Integer(i) => serde_json::json!(i),
            Value::Boolean(b) => serde_json::json!(b),
            Value::String(s) => serde_json::json!(s),
        };
        match name.split_once('.') {
            Some((group, field)) => {
                let g = root
                    .entry(group)
                    .or_insert_with(|| serde_json::Value::Object(Default::default()));
                if let serde_json::Value::Object(m) = g {
                    m.insert(field.into(), j);
                }
            }
            None => {
                root.insert(name.clone(), j);
            }
        }
    }
    serde_json::Value::Object(root)
}

fn params_from(values: &[(String, Value)]) -> Result<Params, String> {
    let p: Params = serde_json::from_value(unflatten(values.iter())).map_err(|e| e.to_string())?;
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

/// The protocol's settings from the `training.*` parameters and the body's rear CSs.
fn training_from(values: &[(String, Value)], rear: &[usize]) -> Result<TrainingConfig, String> {
    let mut v = unflatten(values.iter());
    let t = v
        .get_mut("training")
        .and_then(|t| t.as_object_mut())
        .ok_or("no training parameters")?;
    t.insert("rear".into(), serde_json::json!(rear));
    serde_json::from_value(t.clone().into()).map_err(|e| format!("training: {e}"))
}

/// The controller FMUs' training defaults for `body_name`: section 5's
/// protocol as every door runs it (`operant_sim::training::protocol`), as
/// `operant experiment learning-curve --all-sensors` trains.
pub fn training_defaults(body_name: &str) -> TrainingConfig {
    operant_sim::training::protocol(&body(body_name), 1)
}

/// `var` with the description and unit its field's doc comment gives.
fn documented(var: Var, docs: &BTreeMap<String, crate::docs::Doc>) -> Var {
    match docs.get(&var.name) {
        Some(d) => Var {
            description: d.text.clone(),
            unit: d.unit,
            ..var
        },
        None => var,
    }
}

/// Where each group of variables starts in the table.
#[derive(Debug, Clone, Copy)]
struct Layout {
    params: usize,
    learning: usize,
    training: usize,
    proximity: usize,
    light: usize,
    collision: usize,
    target_angle: usize,
    explore_node: usize,
    train: usize,
    outputs: usize,
    training_out: usize,
    end: usize,
}

/// The variable table of `body_name`'s controller, built once: every
/// instance (and fmi2DeSerializeFMUstate's scratch model) needs its layout,
/// and building it costs a hundred times what the rest of an instance does.
fn table(body_name: &str) -> &'static (Vec<Var>, Layout, SensorLayout, Wheels) {
    type Table = (Vec<Var>, Layout, SensorLayout, Wheels);
    static T: [OnceLock<Table>; 3] = [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let k = match body_name {
        "pioneer" => 1,
        "epuck" => 2,
        _ => 0,
    };
    T[k].get_or_init(|| build_table(body_name))
}

fn build_table(body_name: &str) -> (Vec<Var>, Layout, SensorLayout, Wheels) {
    let b = body(body_name);
    let (layout, wheels) = b.layout();
    let docs = crate::docs::params();
    let mut v: Vec<Var> = param_values(&Params::default())
        .into_iter()
        .map(|(n, s)| documented(Var::parameter(&n, s, ""), &docs))
        .collect();
    let params = v.len();
    v.push(
        Var::parameter(
            "learning",
            Value::Boolean(true),
            "learning on (false: evaluation mode, weights untouched)",
        )
        .tunable(),
    );
    let training = v.len();
    let docs = crate::docs::training();
    for (n, val) in training_values(&training_defaults(body_name)) {
        let var = documented(Var::parameter(&n, val, ""), &docs);
        let description = format!(
            "Training (section 5, while `train` is true): {}",
            var.description
        );
        v.push(Var { description, ..var }.tunable());
    }
    let proximity = v.len();
    for (i, pol) in layout.proximity.iter().enumerate() {
        let (unit, what) = match pol {
            operant_core::Polarity::Proximity { .. } => (None, "raw IR reading, larger = closer"),
            operant_core::Polarity::Range { .. } => (Some("mm"), "range reading, smaller = closer"),
        };
        let mut var = Var::input(&format!("proximity[{}]", i + 1), Value::Real(0.0), what)
            .range(Some(0.0), None);
        var.unit = unit;
        if unit.is_some() {
            var.start = Value::Real(pol_max(pol));
        }
        v.push(var);
    }
    let light = v.len();
    for (i, pol) in layout.light.iter().enumerate() {
        v.push(
            Var::input(
                &format!("light[{}]", i + 1),
                Value::Real(pol_max(pol)),
                "raw ambient light reading, lower = brighter",
            )
            .range(Some(0.0), None),
        );
    }
    let collision = v.len();
    v.push(Var::input(
        "collision",
        Value::Boolean(false),
        "the UCS: bump, minimum range or stalled wheels",
    ));
    let target_angle = v.len();
    v.push(
        Var::input(
            "target_angle",
            Value::Real(0.0),
            "heading error to a target, counter-clockwise positive (0 = straight on)",
        )
        .unit("rad")
        .range(Some(-std::f64::consts::PI), Some(std::f64::consts::PI)),
    );
    let explore_node = v.len();
    v.push(
        Var::input(
            "explore_node",
            Value::Integer(-1),
            "section 5 training: node k turned on (desired and executed); -1 = off",
        )
        .range(Some(-1.0), Some(f64::from(i32::MAX))),
    );
    let train = v.len();
    v.push(Var::input(
        "train",
        Value::Boolean(false),
        "section 5's training protocol run by the FMU: while true the wheel outputs carry the turned-on node or the get-free manoeuvre; the importer only feeds the sensors and the collision flag",
    ));
    let outputs = v.len();
    v.push(
        Var::output(
            "omega",
            Value::Real(0.0),
            "angular velocity of the winning node (eq 10), counter-clockwise positive",
        )
        .unit("rad/s"),
    );
    v.push(Var::output("wheel_left", Value::Real(0.0), "left wheel speed").unit("m/s"));
    v.push(Var::output("wheel_right", Value::Real(0.0), "right wheel speed").unit("m/s"));
    v.push(Var::output(
        "winner",
        Value::Integer(0),
        "J, the winning angular-map node (0 = fastest right turn)",
    ));
    v.push(Var::output(
        "fear",
        Value::Real(0.0),
        "fear drive activation y (eq 2)",
    ));
    v.push(Var::output(
        "pleasure",
        Value::Real(0.0),
        "pleasure drive activation y (eq 2)",
    ));
    v.push(Var::output(
        "hunger",
        Value::Real(0.0),
        "hunger signal (section 4.3; 1 when the cycle is off)",
    ));
    let training_out = v.len();
    for (name, start, what) in [
        (
            "training_phase",
            -1,
            "the training protocol's phase this step: 0 node on, 1 backing, 2 turning, 3 done (its collisions reached), -1 not training",
        ),
        (
            "training_node",
            0,
            "the node the training protocol turned on (or last turned on)",
        ),
        (
            "training_collisions",
            0,
            "training collisions so far (UCS onsets with a node on)",
        ),
        (
            "manoeuvre_contacts",
            0,
            "steps in contact during the get-free manoeuvre so far (never training collisions)",
        ),
    ] {
        v.push(Var::output(name, Value::Integer(start), what));
    }
    let end = v.len();
    (
        v,
        Layout {
            params,
            learning: params,
            training,
            proximity,
            light,
            collision,
            target_angle,
            explore_node,
            train,
            outputs,
            training_out,
            end,
        },
        layout,
        wheels,
    )
}

fn pol_max(p: &operant_core::Polarity) -> f64 {
    match *p {
        operant_core::Polarity::Proximity { .. } => 0.0,
        operant_core::Polarity::Range { max } => max,
    }
}

/// The descriptions of every controller variant.
pub fn descriptions() -> Vec<Description> {
    VARIANTS
        .iter()
        .map(|&(id, body_name)| {
            let vars = table(body_name).0.clone();
            Description {
                header: Header {
                    model_identifier: id,
                    model_name: id,
                    description: "Chang & Gaudiano's conditioning network (eqs 1-11, fear and pleasure drives, hunger cycle): one cycle per doStep",
                    step_size: Body::khepera().dt,
                },
                vars,
                make: match body_name {
                    "pioneer" => {
                        |r| ControllerModel::new("pioneer", r).map(|m| Box::new(m) as Box<dyn Model>)
                    }
                    "epuck" => {
                        |r| ControllerModel::new("epuck", r).map(|m| Box::new(m) as Box<dyn Model>)
                    }
                    _ => |r| ControllerModel::new("khepera", r).map(|m| Box::new(m) as Box<dyn Model>),
                },
            }
        })
        .collect()
}

/// What `save` writes.
#[derive(Serialize, Deserialize)]
struct Saved {
    params: Vec<(String, SavedValue)>,
    learning: bool,
    frame: SensorFrame,
    explore_node: i32,
    out: MotorCommand,
    controller: Option<Snapshot>,
    training: Vec<(String, SavedValue)>,
    train: bool,
    trainer: Option<Trainer>,
    phase: i32,
}

#[derive(Serialize, Deserialize)]
enum SavedValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl From<&Value> for SavedValue {
    fn from(v: &Value) -> Self {
        match v {
            Value::Real(x) => SavedValue::Real(*x),
            Value::Integer(x) => SavedValue::Integer(*x),
            Value::Boolean(x) => SavedValue::Boolean(*x),
            Value::String(x) => SavedValue::String(x.clone()),
        }
    }
}

impl From<SavedValue> for Value {
    fn from(v: SavedValue) -> Self {
        match v {
            SavedValue::Real(x) => Value::Real(x),
            SavedValue::Integer(x) => Value::Integer(x),
            SavedValue::Boolean(x) => Value::Boolean(x),
            SavedValue::String(x) => Value::String(x),
        }
    }
}

/// One controller instance.
pub struct ControllerModel {
    idx: Layout,
    layout: SensorLayout,
    wheels: Wheels,
    params: Vec<(String, Value)>,
    learning: bool,
    frame: SensorFrame,
    explore_node: i32,
    out: MotorCommand,
    ctl: Option<Controller>,
    start: Option<Snapshot>,
    training: Vec<(String, Value)>,
    rear: Vec<usize>,
    train: bool,
    trainer: Option<Trainer>,
    /// `training_phase`: -1 when the last step was not a training step.
    phase: i32,
}

fn phase_code(p: Phase) -> i32 {
    match p {
        Phase::Node => 0,
        Phase::Backing => 1,
        Phase::Turning => 2,
        Phase::Done => 3,
    }
}

impl ControllerModel {
    /// An instance with start values; a `start_state.json` in `resources`
    /// gives the learned start state.
    pub fn new(body_name: &str, resources: Option<&Path>) -> Result<Self, String> {
        let (_, idx, layout, wheels) = table(body_name);
        let (idx, layout, wheels) = (*idx, layout.clone(), *wheels);
        let start = match resources.map(|r| r.join(START_STATE)) {
            Some(f) if f.exists() => {
                let text =
                    std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
                Some(
                    serde_json::from_str::<Snapshot>(&text)
                        .map_err(|e| format!("{}: {e}", f.display()))?,
                )
            }
            _ => None,
        };
        let params = match &start {
            Some(s) => param_values(&s.params),
            None => param_values(&Params::default()),
        };
        let frame = SensorFrame {
            proximity: layout.proximity.iter().map(pol_max).collect(),
            light: layout.light.iter().map(pol_max).collect(),
            collision: false,
            target_angle: 0.0,
        };
        let defaults = training_defaults(body_name);
        Ok(Self {
            idx,
            layout,
            wheels,
            params,
            learning: true,
            frame,
            explore_node: -1,
            out: MotorCommand::default(),
            ctl: None,
            start,
            training: training_values(&defaults),
            rear: defaults.rear,
            train: false,
            trainer: None,
            phase: -1,
        })
    }
}

impl Model for ControllerModel {
    fn get(&self, vr: usize) -> Value {
        let i = self.idx;
        match vr {
            v if v < i.params => self.params[v].1.clone(),
            v if v == i.learning => Value::Boolean(self.learning),
            v if v >= i.training && v < i.proximity => self.training[v - i.training].1.clone(),
            v if v >= i.proximity && v < i.light => {
                Value::Real(self.frame.proximity[v - i.proximity])
            }
            v if v >= i.light && v < i.collision => Value::Real(self.frame.light[v - i.light]),
            v if v == i.collision => Value::Boolean(self.frame.collision),
            v if v == i.target_angle => Value::Real(self.frame.target_angle),
            v if v == i.explore_node => Value::Integer(self.explore_node),
            v if v == i.train => Value::Boolean(self.train),
            v if v == i.training_out => Value::Integer(self.phase),
            v if v > i.training_out => {
                let (node, c) = self
                    .trainer
                    .as_ref()
                    .map_or((0, Default::default()), |t| (t.node(), t.counts()));
                let n = match v - i.training_out {
                    1 => node as u64,
                    2 => c.training_collisions,
                    _ => c.manoeuvre_contacts,
                };
                Value::Integer(i32::try_from(n).unwrap_or(i32::MAX))
            }
            v if v == i.outputs => Value::Real(self.out.omega),
            v if v == i.outputs + 1 => Value::Real(self.out.wheel_left),
            v if v == i.outputs + 2 => Value::Real(self.out.wheel_right),
            v if v == i.outputs + 3 => Value::Integer(self.out.winner as i32),
            v if v == i.outputs + 4 => Value::Real(self.out.fear),
            v if v == i.outputs + 5 => Value::Real(self.out.pleasure),
            v if v == i.outputs + 6 => Value::Real(self.out.hunger),
            _ => Value::Real(0.0),
        }
    }

    fn set(&mut self, vr: usize, v: Value) -> Result<(), String> {
        let i = self.idx;
        match (vr, v) {
            (k, v) if k < i.params => {
                let old = std::mem::replace(&mut self.params[k].1, v);
                if let Err(e) = params_from(&self.params) {
                    self.params[k].1 = old;
                    return Err(format!("{}: {e}", self.params[k].0));
                }
            }
            (k, v) if k >= i.training && k < i.proximity => {
                let j = k - i.training;
                let old = std::mem::replace(&mut self.training[j].1, v);
                if let Err(e) = training_from(&self.training, &self.rear) {
                    self.training[j].1 = old;
                    return Err(format!("{}: {e}", self.training[j].0));
                }
                // New settings take effect from the next training step.
                self.trainer = None;
            }
            (k, Value::Boolean(b)) if k == i.learning => {
                self.learning = b;
                if let Some(c) = &mut self.ctl {
                    c.set_learning(b);
                }
            }
            (k, Value::Real(x)) if k >= i.proximity && k < i.light => {
                self.frame.proximity[k - i.proximity] = x
            }
            (k, Value::Real(x)) if k >= i.light && k < i.collision => {
                self.frame.light[k - i.light] = x
            }
            (k, Value::Boolean(b)) if k == i.collision => self.frame.collision = b,
            (k, Value::Real(x)) if k == i.target_angle => self.frame.target_angle = x,
            (k, Value::Integer(n)) if k == i.explore_node => self.explore_node = n,
            (k, Value::Boolean(b)) if k == i.train => self.train = b,
            (k, _) if k < i.end => return Err(format!("variable {k} cannot be set")),
            (k, _) => return Err(format!("no variable {k}")),
        }
        Ok(())
    }

    fn initialize(&mut self) -> Result<(), String> {
        let params = params_from(&self.params)?;
        let mut c = match &self.start {
            Some(s) => {
                Controller::from_state(params, self.layout.clone(), self.wheels, s.state.clone())
            }
            None => Controller::new(params, self.layout.clone(), self.wheels),
        }
        .map_err(|e| e.to_string())?;
        c.set_learning(self.learning);
        self.ctl = Some(c);
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let c = self.ctl.as_mut().ok_or("not initialised")?;
        if self.train {
            if self.explore_node >= 0 {
                return Err(
                    "train and explore_node together: the protocol turns its own nodes on \
                     (set explore_node to -1)"
                        .into(),
                );
            }
            // The protocol counts its times in steps of the first training
            // doStep's size (the control period).
            if self.trainer.is_none() {
                let cfg = training_from(&self.training, &self.rear)?;
                self.trainer = Some(Trainer::new(cfg, c, h).map_err(|e| e.to_string())?);
            }
            let t = self.trainer.as_mut().ok_or("no trainer")?;
            let s: TrainStep = t.step(c, &self.frame).map_err(|e| e.to_string())?;
            self.out = s.cmd;
            self.phase = phase_code(s.phase);
            return Ok(());
        }
        self.phase = -1;
        let cmd = match usize::try_from(self.explore_node) {
            Ok(k) => c.step_node(&self.frame, k),
            Err(_) => c.step(&self.frame),
        }
        .map_err(|e| e.to_string())?;
        self.out = cmd;
        Ok(())
    }

    fn save(&self) -> Result<Vec<u8>, String> {
        let s = Saved {
            params: self
                .params
                .iter()
                .map(|(n, v)| (n.clone(), SavedValue::from(v)))
                .collect(),
            learning: self.learning,
            frame: self.frame.clone(),
            explore_node: self.explore_node,
            out: self.out,
            controller: self.ctl.as_ref().map(Controller::snapshot),
            training: self
                .training
                .iter()
                .map(|(n, v)| (n.clone(), SavedValue::from(v)))
                .collect(),
            train: self.train,
            trainer: self.trainer.clone(),
            phase: self.phase,
        };
        serde_json::to_vec(&s).map_err(|e| e.to_string())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let s: Saved = serde_json::from_slice(bytes).map_err(|e| format!("saved state: {e}"))?;
        let ctl = match s.controller {
            Some(snap) => {
                let mut c = Controller::from_snapshot(snap).map_err(|e| e.to_string())?;
                if c.layout() != &self.layout {
                    return Err("saved state is for another sensor layout".into());
                }
                c.set_learning(s.learning);
                Some(c)
            }
            None => None,
        };
        if s.frame.proximity.len() != self.layout.proximity.len()
            || s.frame.light.len() != self.layout.light.len()
        {
            return Err("saved state is for another sensor layout".into());
        }
        self.params = s.params.into_iter().map(|(n, v)| (n, v.into())).collect();
        self.learning = s.learning;
        self.frame = s.frame;
        self.explore_node = s.explore_node;
        let training: Vec<(String, Value)> =
            s.training.into_iter().map(|(n, v)| (n, v.into())).collect();
        training_from(&training, &self.rear).map_err(|e| format!("saved state: {e}"))?;
        self.out = s.out;
        self.ctl = ctl;
        self.training = training;
        self.train = s.train;
        self.trainer = s.trainer;
        self.phase = s.phase;
        Ok(())
    }
}
