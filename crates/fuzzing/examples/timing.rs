//! Time each target on its seeds (release): where an exec's time goes.
//! With `TARGET DIR`: time every input in DIR through TARGET, slowest last.
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [target, dir] = &args[..] {
        return corpus(target, dir);
    }
    for (name, f) in operant_fuzzing::TARGETS {
        for (i, s) in operant_fuzzing::seeds::seeds(name).iter().enumerate() {
            let t = std::time::Instant::now();
            let n = 200;
            for _ in 0..n {
                f(s);
            }
            println!(
                "{name} seed {i} ({} bytes): {:.1} us",
                s.len(),
                t.elapsed().as_secs_f64() * 1e6 / n as f64
            );
        }
    }
    let t = std::time::Instant::now();
    for _ in 0..200 {
        let c = operant_core::Controller::new(
            operant_core::Params::default(),
            operant_core::SensorLayout::khepera(),
            operant_core::Wheels::khepera(),
        )
        .unwrap();
        std::hint::black_box(c);
    }
    for (k, (d, _)) in operant_fmu::descriptions().iter().enumerate() {
        let t = std::time::Instant::now();
        for _ in 0..100 {
            let m = (d.make)(None).unwrap();
            std::hint::black_box(m);
        }
        let make = t.elapsed().as_secs_f64() * 1e4;
        let mut m = (d.make)(None).unwrap();
        let _ = m.initialize();
        let t = std::time::Instant::now();
        for _ in 0..100 {
            let _ = m.initialize();
        }
        let init = t.elapsed().as_secs_f64() * 1e4;
        let b = m.save().unwrap();
        let t = std::time::Instant::now();
        for _ in 0..100 {
            m.restore(&b).unwrap();
        }
        let restore = t.elapsed().as_secs_f64() * 1e4;
        println!(
            "model {k} {}: make {make:.1} us, initialize {init:.1} us, restore {restore:.1} us ({} bytes)",
            d.header.model_identifier,
            b.len()
        );
    }
    println!(
        "Controller::new {:.1} us",
        t.elapsed().as_secs_f64() * 1e6 / 200.0
    );
}

/// Each input of `dir` through `target`: the total and the ten slowest.
fn corpus(target: &str, dir: &str) {
    let mut times: Vec<(f64, String)> = std::fs::read_dir(dir)
        .expect("a corpus folder")
        .map(|e| {
            let path = e.expect("an entry").path();
            let data = std::fs::read(&path).expect("a readable input");
            let t = std::time::Instant::now();
            operant_fuzzing::run(target, &data);
            (t.elapsed().as_secs_f64() * 1e6, path.display().to_string())
        })
        .collect();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = times.iter().map(|t| t.0).sum();
    for (us, path) in times.iter().rev().take(10).rev() {
        println!("{us:10.1} us  {path}");
    }
    println!(
        "{} inputs, {:.1} us mean, {:.1} us median",
        times.len(),
        total / times.len().max(1) as f64,
        times.get(times.len() / 2).map_or(0.0, |t| t.0)
    );
}
