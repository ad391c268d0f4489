//! `OperantTrivial` (feature `trivial`, benchmarks only): the same shape of
//! interface as the Khepera controller (17 Real and 1 Boolean input, 3 Real
//! outputs) with no model behind it, so that a benchmark can subtract the
//! cost of the FMI layer itself.

use crate::model::{Description, Model};
use crate::vars::{Header, Value, Var};

/// Inputs 0..17 Real, 17 Boolean; outputs 18..21 (the sum, the count, the flag).
pub fn description() -> Description {
    let mut vars: Vec<Var> = (1..=17)
        .map(|i| Var::input(&format!("u[{i}]"), Value::Real(0.0), "input"))
        .collect();
    vars.push(Var::input("b", Value::Boolean(false), "flag"));
    for n in ["sum", "steps", "flag"] {
        vars.push(Var::output(n, Value::Real(0.0), "output"));
    }
    Description {
        header: Header {
            model_identifier: "OperantTrivial",
            model_name: "OperantTrivial",
            description: "benchmark baseline: no model",
            step_size: 0.1,
        },
        vars,
        make: |_| Ok(Box::new(Trivial::default()) as Box<dyn Model>),
    }
}

#[derive(Default)]
struct Trivial {
    u: [f64; 17],
    b: bool,
    out: [f64; 3],
}

impl Model for Trivial {
    fn get(&self, vr: usize) -> Value {
        match vr {
            0..17 => Value::Real(self.u[vr]),
            17 => Value::Boolean(self.b),
            _ => Value::Real(self.out[(vr - 18).min(2)]),
        }
    }
    fn set(&mut self, vr: usize, v: Value) -> Result<(), String> {
        match (vr, v) {
            (0..17, Value::Real(x)) => self.u[vr] = x,
            (17, Value::Boolean(b)) => self.b = b,
            _ => return Err("not settable".into()),
        }
        Ok(())
    }
    fn initialize(&mut self) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
        self.out = [self.u[0], self.out[1] + 1.0, f64::from(u8::from(self.b))];
        Ok(())
    }
    fn save(&self) -> Result<Vec<u8>, String> {
        Ok(Vec::new())
    }
    fn restore(&mut self, _b: &[u8]) -> Result<(), String> {
        Ok(())
    }
}
