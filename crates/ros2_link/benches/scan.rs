//! `scan`: what ros2-link does with each LaserScan (CDR decode, then the
//! nearest return in each of 7 bins), beside the controller step it feeds
//! (7 range CSs, 11 nodes, learning on) as the same-run baseline.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use operant_core::{Controller, Params, Polarity, SensorFrame, SensorLayout, Wheels};
use ros2_link::mapping::Bins;
use ros2_link::msgs::{LaserScan, Message};
use std::hint::black_box;

fn scan(rays: usize, k: usize) -> Vec<u8> {
    let inc = std::f32::consts::TAU / rays as f32;
    LaserScan {
        angle_min: -std::f32::consts::PI,
        angle_max: std::f32::consts::PI - inc,
        angle_increment: inc,
        range_min: 0.05,
        range_max: 8.0,
        ranges: (0..rays)
            .map(|i| 0.2 + ((i * 7 + k * 13) % 50) as f32 * 0.1)
            .collect(),
        ..LaserScan::default()
    }
    .encode()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scan");
    g.throughput(Throughput::Elements(1));
    let bins = Bins {
        n: 7,
        fov: std::f64::consts::PI,
    };
    for rays in [360usize, 1081] {
        let msgs: Vec<Vec<u8>> = (0..64).map(|k| scan(rays, k)).collect();
        let mut out = Vec::new();
        let mut i = 0;
        g.bench_function(BenchmarkId::new("decode_and_bin", rays), |b| {
            b.iter(|| {
                i = (i + 1) & 63;
                let s = LaserScan::decode(black_box(&msgs[i])).unwrap();
                bins.nearest(&s, &mut out);
                black_box(&out);
            })
        });
    }
    let layout = SensorLayout {
        proximity: vec![Polarity::Range { max: 0.5 }; 7],
        light: vec![],
    };
    let mut ctl = Controller::new(Params::default(), layout, Wheels::pioneer()).unwrap();
    let frames: Vec<SensorFrame> = (0..64)
        .map(|k| SensorFrame {
            proximity: (0..7).map(|i| 0.1 + ((i + k) % 8) as f64 * 0.06).collect(),
            light: vec![],
            collision: k % 16 == 15,
            target_angle: 0.0,
        })
        .collect();
    let mut i = 0;
    g.bench_function(BenchmarkId::new("controller_step_baseline", "7cs"), |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(ctl.step(black_box(&frames[i])).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
