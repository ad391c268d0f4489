//! `controller_step`: one step of the network, learning on, both drives.
//!
//! Khepera layout (8 proximity + 8 light CSs, 11 nodes) and a large one
//! (128 + 128 CSs, 101 nodes). Frames come from a fixed pseudo-random stream
//! with approaching obstacles, collisions and a slowly drifting light, after a warm-up so
//! that the drives fire on CSs alone, as after training.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use operant_core::equations::{argmax, eq8_gaussian, eq9_map};
use operant_core::{
    Controller, Params, Polarity, SensorFrame, SensorLayout, Trainer, TrainingConfig, Wheels,
};
use std::hint::black_box;

fn frames(prox: usize, light: usize, count: usize, steer: bool) -> Vec<SensorFrame> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|t| {
            let near = (t % 40) as f64 / 40.0; // an obstacle coming closer, 40-step cycles
            let side = (t / 40) % prox.max(1);
            SensorFrame {
                proximity: (0..prox)
                    .map(|i| {
                        if i == side {
                            1023.0 * near
                        } else {
                            20.0 * next()
                        }
                    })
                    .collect(),
                // A light drifting slowly around the robot, with a little noise:
                // rewards (rises) come now and then, as in a real run.
                light: (0..light)
                    .map(|i| {
                        let phase = t as f64 / 200.0 + i as f64 / light as f64;
                        300.0 + 150.0 * (std::f64::consts::TAU * phase).sin() + 2.0 * next()
                    })
                    .collect(),
                collision: t % 40 == 39,
                target_angle: if steer { 0.5 * (next() - 0.5) } else { 0.0 },
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("controller_step");
    group.throughput(Throughput::Elements(1));
    // `steer`: a new target angle every step (goal seeking) rather than a
    // constant one (wander, and the training protocol's held node).
    let cases = [
        ("khepera_16cs_11nodes_wander", 8, 8, 11, false),
        ("khepera_16cs_11nodes_goal", 8, 8, 11, true),
        ("large_256cs_101nodes_goal", 128, 128, 101, true),
    ];
    for (name, prox, light, nodes, steer) in cases {
        let params = Params {
            nodes,
            ..Params::default()
        };
        let layout = SensorLayout {
            proximity: vec![Polarity::Proximity { full_scale: 1023.0 }; prox],
            light: vec![Polarity::Range { max: 500.0 }; light],
        };
        let mut ctl = Controller::new(params, layout, Wheels::khepera()).unwrap();
        let fs = frames(prox, light, 4096, steer);
        for f in fs.iter().cycle().take(20_000) {
            ctl.step(f).unwrap();
        }
        let mut i = 0;
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                i = (i + 1) & 4095;
                black_box(ctl.step(black_box(&fs[i])).unwrap())
            })
        });
    }
    group.finish();
}

/// Section 5's protocol around the step (`Trainer::step`): the same frames,
/// the brief order, so cycles are node steps (the controller stepped) and
/// get-free cycles (not stepped) in the protocol's own mix.
fn training(c: &mut Criterion) {
    let mut group = c.benchmark_group("training_step");
    group.throughput(Throughput::Elements(1));
    let layout = SensorLayout {
        proximity: vec![Polarity::Proximity { full_scale: 1023.0 }; 8],
        light: vec![Polarity::Range { max: 500.0 }; 8],
    };
    let mut ctl = Controller::new(Params::default(), layout, Wheels::khepera()).unwrap();
    let fs = frames(8, 8, 4096, false);
    for f in fs.iter().cycle().take(20_000) {
        ctl.step(f).unwrap();
    }
    let cfg = TrainingConfig {
        rear: vec![6, 7],
        ..TrainingConfig::default()
    };
    let mut t = Trainer::new(cfg, &ctl, 0.1).unwrap();
    let mut i = 0;
    group.bench_function(
        BenchmarkId::from_parameter("khepera_16cs_11nodes_brief"),
        |b| {
            b.iter(|| {
                i = (i + 1) & 4095;
                black_box(t.step(&mut ctl, black_box(&fs[i])).unwrap())
            })
        },
    );
    group.finish();
}

/// Same-run baseline: eq 9 alone (the map's multiply-add over CSs x nodes),
/// the floor any implementation of a step pays.
fn baseline(c: &mut Criterion) {
    let mut group = c.benchmark_group("baseline_eq9");
    group.throughput(Throughput::Elements(1));
    for (name, cs, nodes) in [("16cs_11nodes", 16, 11), ("256cs_101nodes", 256, 101)] {
        let gx: Vec<f64> = (0..nodes)
            .map(|j| eq8_gaussian(j, nodes as f64 / 2.0, 20.0))
            .collect();
        let x2: Vec<f64> = (0..cs).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let zm: Vec<f64> = (0..cs * nodes).map(|k| -((k % 7) as f64) / 7.0).collect();
        let mut xm = vec![0.0; nodes];
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                eq9_map(black_box(&gx), black_box(&x2), black_box(&zm), &mut xm);
                black_box(argmax(&xm))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench, training, baseline);
criterion_main!(benches);
