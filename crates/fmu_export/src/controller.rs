//! `OperantController`: the learning controller as a co-simulation model.
//! One network cycle (eqs 1-11) per doStep on the inputs set before it.
//! Variants differ only in the sensor layout: one row of `VARIANTS` each.

use crate::model::{Description, Model};
use crate::vars::{Header, Value, Var};
use operant_core::{Controller, MotorCommand, Params, SensorFrame, SensorLayout, Snapshot, Wheels};
use operant_sim::Body;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// (modelIdentifier, body): the controller variants. The layout is the body's
/// with every sensor used, so it matches `OperantArena` of the same body.
pub const VARIANTS: [(&str, &str); 2] = [
    ("OperantControllerKhepera", "khepera"),
    ("OperantControllerPioneer", "pioneer"),
];

/// The resources file that, when present, holds the start state: a
/// controller `Snapshot` as `operant experiment weights` writes it.
pub const START_STATE: &str = "start_state.json";

/// A body by name, with every sensor it has in use.
pub fn body(name: &str) -> Body {
    match name {
        "pioneer" => Body::pioneer(),
        _ => Body::khepera(),
    }
    .all_sensors()
}

/// Core's `Params` flattened to (name, value): the FMU's parameters, derived
/// from the serde type so that they cannot drift from it.
pub fn param_values(p: &Params) -> Vec<(String, Value)> {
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
    walk("", &serde_json::to_value(p).unwrap_or_default(), &mut out);
    out
}

fn params_from(values: &[(String, Value)]) -> Result<Params, String> {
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
    let p: Params =
        serde_json::from_value(serde_json::Value::Object(root)).map_err(|e| e.to_string())?;
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

/// Where each group of variables starts in the table.
#[derive(Debug, Clone, Copy)]
struct Layout {
    params: usize,
    learning: usize,
    proximity: usize,
    light: usize,
    collision: usize,
    target_angle: usize,
    explore_node: usize,
    outputs: usize,
    end: usize,
}

fn table(body_name: &str) -> (Vec<Var>, Layout, SensorLayout, Wheels) {
    let b = body(body_name);
    let (layout, wheels) = b.layout();
    let mut v: Vec<Var> = param_values(&Params::default())
        .into_iter()
        .map(|(n, s)| Var::parameter(&n, s, "operant_core::Params field (see the crate docs)"))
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
    let end = v.len();
    (
        v,
        Layout {
            params,
            learning: params,
            proximity,
            light,
            collision,
            target_angle,
            explore_node,
            outputs,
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
            let (vars, _, _, _) = table(body_name);
            Description {
                header: Header {
                    model_identifier: id,
                    model_name: id,
                    description: "Chang & Gaudiano's conditioning network (eqs 1-11, fear and pleasure drives, hunger cycle): one cycle per doStep",
                    step_size: Body::khepera().dt,
                },
                vars,
                make: if body_name == "pioneer" {
                    |r| ControllerModel::new("pioneer", r).map(|m| Box::new(m) as Box<dyn Model>)
                } else {
                    |r| ControllerModel::new("khepera", r).map(|m| Box::new(m) as Box<dyn Model>)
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
}

impl ControllerModel {
    /// An instance with start values; a `start_state.json` in `resources`
    /// gives the learned start state.
    pub fn new(body_name: &str, resources: Option<&Path>) -> Result<Self, String> {
        let (_, idx, layout, wheels) = table(body_name);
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
        })
    }
}

impl Model for ControllerModel {
    fn get(&self, vr: usize) -> Value {
        let i = self.idx;
        match vr {
            v if v < i.params => self.params[v].1.clone(),
            v if v == i.learning => Value::Boolean(self.learning),
            v if v >= i.proximity && v < i.light => {
                Value::Real(self.frame.proximity[v - i.proximity])
            }
            v if v >= i.light && v < i.collision => Value::Real(self.frame.light[v - i.light]),
            v if v == i.collision => Value::Boolean(self.frame.collision),
            v if v == i.target_angle => Value::Real(self.frame.target_angle),
            v if v == i.explore_node => Value::Integer(self.explore_node),
            v if v == i.outputs => Value::Real(self.out.omega),
            v if v == i.outputs + 1 => Value::Real(self.out.wheel_left),
            v if v == i.outputs + 2 => Value::Real(self.out.wheel_right),
            v if v == i.outputs + 3 => Value::Integer(self.out.winner as i32),
            v if v == i.outputs + 4 => Value::Real(self.out.fear),
            v if v == i.outputs + 5 => Value::Real(self.out.pleasure),
            _ => Value::Real(self.out.hunger),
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

    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
        let c = self.ctl.as_mut().ok_or("not initialised")?;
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
        self.out = s.out;
        self.ctl = ctl;
        Ok(())
    }
}
