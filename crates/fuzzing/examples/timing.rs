//! Time each target on its seeds (release): where an exec's time goes.
fn main() {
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

#[allow(dead_code)]
fn unused() {}
