//! One set + fmi2DoStep + get cycle through the C ABI, shared by the
//! `fmu_step` benchmark and the `abi_steps` profiling example (included by path).

use operant_fmu::abi::*;
use operant_fmu::types::{FMI2_CO_SIMULATION, Fmi2Component, Fmi2Status};
use operant_fmu::vars::Causality;
use std::ffi::CString;

/// An initialised instance of `id` and the value references one cycle uses:
/// the first 17 Real inputs, the first Boolean input, the first 3 Real outputs.
pub struct Cycle {
    c: Fmi2Component,
    reals: Vec<u32>,
    flag: u32,
    outs: Vec<u32>,
    k: usize,
    vals: [f64; 17],
    out: [f64; 3],
}

impl Cycle {
    /// Instantiate and initialise `id` (`OperantTrivial` needs `--features trivial`).
    pub fn new(id: &str) -> Self {
        let (d, g) = operant_fmu::descriptions()
            .iter()
            .find(|(d, _)| d.header.model_identifier == id)
            .expect("model (OperantTrivial needs --features trivial)");
        let g = CString::new(g.as_str()).unwrap();
        let name = CString::new("cycle").unwrap();
        // SAFETY: valid strings; no callbacks.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                g.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0,
            )
        };
        assert!(!c.is_null());
        // SAFETY: the instance just made.
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        }
        let pick = |causality: Causality, ty: &str, n: usize| -> Vec<u32> {
            d.vars
                .iter()
                .enumerate()
                .filter(|(_, v)| v.causality == causality && v.start.type_name() == ty)
                .map(|(i, _)| i as u32)
                .take(n)
                .collect()
        };
        Self {
            c,
            reals: pick(Causality::Input, "Real", 17),
            flag: pick(Causality::Input, "Boolean", 1)[0],
            outs: pick(Causality::Output, "Real", 3),
            k: 0,
            vals: [0.0; 17],
            out: [0.0; 3],
        }
    }

    /// One cycle: an obstacle closing in on one of 8 proximity inputs, light
    /// inputs at 450, a collision every 40 cycles.
    pub fn step(&mut self) -> [f64; 3] {
        let k = self.k;
        self.k += 1;
        let near = (k % 40) as f64 / 40.0;
        for (i, v) in self.vals.iter_mut().enumerate() {
            *v = if i == (k / 40) % 8 {
                1023.0 * near
            } else if (8..16).contains(&i) {
                450.0
            } else {
                0.0
            };
        }
        let col = i32::from(k % 40 == 39);
        // SAFETY: arrays of the given lengths, an instance from fmi2Instantiate.
        unsafe {
            fmi2SetReal(
                self.c,
                self.reals.as_ptr(),
                self.reals.len(),
                self.vals.as_ptr(),
            );
            fmi2SetBoolean(self.c, &self.flag, 1, &col);
            fmi2DoStep(self.c, k as f64 * 0.1, 0.1, 1);
            fmi2GetReal(
                self.c,
                self.outs.as_ptr(),
                self.outs.len(),
                self.out.as_mut_ptr(),
            );
        }
        self.out
    }
}

impl Drop for Cycle {
    fn drop(&mut self) {
        // SAFETY: the instance from fmi2Instantiate, freed once.
        unsafe { fmi2FreeInstance(self.c) };
    }
}
