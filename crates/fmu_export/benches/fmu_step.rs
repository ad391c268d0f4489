//! `fmu_step`: set the inputs, fmi2DoStep, get the outputs, through the C ABI,
//! for the Khepera controller and for `OperantTrivial` (the same interface,
//! no model) in the same run. `cargo bench -p operant-fmu --features trivial`.

use criterion::{Criterion, criterion_group, criterion_main};
use operant_fmu::abi::*;
use operant_fmu::types::{Fmi2Status, Fmi2Type};
use std::ffi::CString;
use std::hint::black_box;

fn instance(id: &str) -> (operant_fmu::types::Fmi2Component, Vec<u32>, u32, Vec<u32>) {
    let (d, g) = operant_fmu::descriptions()
        .iter()
        .find(|(d, _)| d.header.model_identifier == id)
        .expect("model");
    let g = CString::new(g.as_str()).unwrap();
    let name = CString::new("bench").unwrap();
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
    assert!(!c.is_null());
    assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
    assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
    let find = |n: &str| d.vars.iter().position(|v| v.name == n).unwrap() as u32;
    if id == "OperantTrivial" {
        let reals = (1..=17).map(|i| find(&format!("u[{i}]"))).collect();
        (
            c,
            reals,
            find("b"),
            vec![find("sum"), find("steps"), find("flag")],
        )
    } else {
        let reals = (1..=8)
            .map(|i| find(&format!("proximity[{i}]")))
            .chain((1..=8).map(|i| find(&format!("light[{i}]"))))
            .chain([find("target_angle")])
            .collect();
        (
            c,
            reals,
            find("collision"),
            vec![find("omega"), find("wheel_left"), find("wheel_right")],
        )
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("fmu_step");
    for id in ["OperantTrivial", "OperantControllerKhepera"] {
        let (inst, reals, flag, outs) = instance(id);
        let mut k = 0usize;
        let mut vals = [0.0f64; 17];
        let mut out = [0.0f64; 3];
        g.bench_function(id, |b| {
            b.iter(|| {
                k += 1;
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
                    fmi2SetReal(inst, reals.as_ptr(), reals.len(), vals.as_ptr());
                    fmi2SetBoolean(inst, &flag, 1, &col);
                    fmi2DoStep(inst, k as f64 * 0.1, 0.1, 1);
                    fmi2GetReal(inst, outs.as_ptr(), outs.len(), out.as_mut_ptr());
                }
                black_box(out)
            })
        });
        // SAFETY: the instance from fmi2Instantiate.
        unsafe { fmi2FreeInstance(inst) };
    }
    g.finish();
}

criterion_group!(fmu, bench);
criterion_main!(fmu);
