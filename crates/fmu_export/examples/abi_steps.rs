//! Profile helper: N set + doStep + get cycles through the C ABI for one model
//! (`OperantTrivial` needs `--features trivial`). For callgrind's instruction counts:
//! `valgrind --tool=callgrind target/release/examples/abi_steps OperantControllerKhepera 100000`.

#[path = "../benches/support/abi_cycle.rs"]
mod abi_cycle;

fn main() {
    let id = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "OperantControllerKhepera".into());
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let mut cycle = abi_cycle::Cycle::new(&id);
    let acc: f64 = (0..n).map(|_| cycle.step()[0]).sum();
    println!("{acc}");
}
