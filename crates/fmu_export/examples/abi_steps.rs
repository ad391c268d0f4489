//! Profile helper: N set + doStep + get cycles through the C ABI for one model
//! (`OperantTrivial` needs `--features trivial`). For callgrind's instruction counts:
//! `valgrind --tool=callgrind target/release/examples/abi_steps OperantControllerKhepera 100000`.
use operant_fmu::abi::*;
use operant_fmu::types::Fmi2Type;
use std::ffi::CString;

fn main() {
    let id = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "OperantControllerKhepera".into());
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let (d, g) = operant_fmu::descriptions()
        .iter()
        .find(|(d, _)| d.header.model_identifier == id)
        .expect("model (OperantTrivial needs --features trivial)");
    let g = CString::new(g.as_str()).unwrap();
    let name = CString::new("p").unwrap();
    // SAFETY: valid strings; no callbacks.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            Fmi2Type::CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    let inputs: Vec<u32> = d
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == operant_fmu::vars::Causality::Input && v.start.type_name() == "Real"
        })
        .map(|(i, _)| i as u32)
        .take(17)
        .collect();
    let flag = d
        .vars
        .iter()
        .position(|v| {
            v.start.type_name() == "Boolean" && v.causality == operant_fmu::vars::Causality::Input
        })
        .unwrap() as u32;
    let outs: Vec<u32> = d
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == operant_fmu::vars::Causality::Output && v.start.type_name() == "Real"
        })
        .map(|(i, _)| i as u32)
        .take(3)
        .collect();
    let mut vals = [0.0f64; 17];
    let mut out = [0.0f64; 3];
    let mut acc = 0.0;
    for k in 0..n {
        let near = (k % 40) as f64 / 40.0;
        for (i, v) in vals.iter_mut().enumerate() {
            *v = if i == (k / 40) % 8 {
                1023.0 * near
            } else if (8..16).contains(&i) {
                450.0
            } else {
                0.0
            };
        }
        let col = i32::from(k % 40 == 39);
        // SAFETY: arrays of the given lengths.
        unsafe {
            fmi2SetReal(c, inputs.as_ptr(), inputs.len(), vals.as_ptr());
            fmi2SetBoolean(c, &flag, 1, &col);
            fmi2DoStep(c, k as f64 * 0.1, 0.1, 1);
            fmi2GetReal(c, outs.as_ptr(), outs.len(), out.as_mut_ptr());
        }
        acc += out[0];
    }
    println!("{acc}");
    // SAFETY: the instance.
    unsafe { fmi2FreeInstance(c) };
}
