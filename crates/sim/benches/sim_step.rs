//! `sim_step`: one robot-step of the simulator (all sensors read, wheels
//! driven, collisions checked) with a Braitenberg controller, as the Enki
//! harness in `benches/enki` does it, for the Khepera and the octagon
//! Pioneer. Baseline in the same run: the differential-drive integration alone.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use operant_core::SensorFrame;
use operant_sim::world::{Pose2, integrate};
use operant_sim::{Body, Scenario, World, braitenberg};
use std::hint::black_box;

fn robot_steps(c: &mut Criterion, name: &str, body: Body, scenario: &str) {
    let sc = Scenario::builtin(scenario).expect("shipped scenario");
    let (layout, _) = body.layout();
    let headings = body.used_headings();
    let mut world = World::new(body.clone(), &sc, 1);
    let mut frame = SensorFrame::default();
    let mut p = Vec::with_capacity(headings.len());
    let mut g = c.benchmark_group("sim_step");
    g.throughput(Throughput::Elements(1));
    g.bench_function(name, |b| {
        b.iter(|| {
            world.sense(&mut frame);
            braitenberg::normalised(&frame, &layout, &mut p);
            let (l, r) = braitenberg::wheels(&p, &headings, body.cruise_speed);
            if world.drive(l, r) {
                world.free();
            }
            black_box(&frame);
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    robot_steps(c, "khepera_cluttered", Body::khepera(), "khepera_cluttered");
    robot_steps(
        c,
        "khepera_enki_setup_all_16_sensors",
        Body::khepera().all_sensors(),
        "khepera_enki_bench",
    );
    // The octagon Pioneer: its outline is tested against the obstacles near
    // it whenever its centre comes within its bounding radius of one.
    robot_steps(c, "pioneer_octagon_lab", Body::pioneer(), "pioneer_lab");
    // Its baseline in the same run: the same Pioneer as a 0.22 m disc.
    let disc = Body {
        shape: Vec::new(),
        radius: 0.22,
        ..Body::pioneer()
    };
    robot_steps(c, "pioneer_disc_lab", disc, "pioneer_lab");
    let mut g = c.benchmark_group("sim_step");
    g.throughput(Throughput::Elements(1));
    let mut pose = Pose2::default();
    g.bench_function("baseline_integrate_only", |b| {
        b.iter(|| {
            pose = integrate(black_box(pose), 0.04, 0.05, 0.053, 0.1);
            black_box(pose)
        })
    });
    g.finish();
}

criterion_group!(sim, benches);
criterion_main!(sim);
