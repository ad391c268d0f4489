//! `fmu_step`: set the inputs, fmi2DoStep, get the outputs, through the C ABI,
//! for the Khepera controller and for `OperantTrivial` (the same interface,
//! no model) in the same run. `cargo bench -p operant-fmu --features trivial`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "support/abi_cycle.rs"]
mod abi_cycle;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("fmu_step");
    for id in ["OperantTrivial", "OperantControllerKhepera"] {
        let mut cycle = abi_cycle::Cycle::new(id);
        g.bench_function(id, |b| b.iter(|| black_box(cycle.step())));
    }
    g.finish();
}

criterion_group!(fmu, bench);
criterion_main!(fmu);
