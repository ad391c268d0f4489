//! Sense-to-cmd round trip through the service on loopback, beside a plain
//! zenoh ping-pong (an echo in a third session) measured in the same run:
//! `cargo run --release -p operant-zenoh --example rtt [N]`.

use operant_zenoh::messages::Sense;
use operant_zenoh::net::{serve_loopback, zenoh_config};
use operant_zenoh::robot::Client;
use std::time::{Duration, Instant};
use zenoh::Wait;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 - 1.0) * p).round() as usize]
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5000);
    let (running, client) = serve_loopback(Default::default()).unwrap();

    // Plain ping-pong: an echo session beside the service's, same endpoint.
    let echo = zenoh::open(zenoh_config(&client).unwrap()).wait().unwrap();
    let echo_sub = echo.declare_subscriber("bench/ping").wait().unwrap();
    let e2 = echo.clone();
    std::thread::spawn(move || {
        while let Ok(s) = echo_sub.recv() {
            let _ = e2
                .put("bench/pong", s.payload().clone())
                .express(true)
                .wait();
        }
    });
    let pinger = zenoh::open(zenoh_config(&client).unwrap()).wait().unwrap();
    let pong = pinger.declare_subscriber("bench/pong").wait().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let frame = Sense {
        seq: 0,
        time: 0.0,
        proximity: vec![0.0, 300.0, 500.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        light: vec![480.0; 8],
        collision: Some(false),
        ..Sense::default()
    };
    let payload = serde_json::to_vec(&frame).unwrap();
    let mut c = Client::open(&client, "bench").unwrap();
    for _ in 0..200 {
        let _ = c.exchange(frame.clone());
        pinger
            .put("bench/ping", payload.clone())
            .express(true)
            .wait()
            .unwrap();
        let _ = pong.recv_timeout(Duration::from_secs(1));
    }
    let (mut svc, mut plain) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let t = Instant::now();
        pinger
            .put("bench/ping", payload.clone())
            .express(true)
            .wait()
            .unwrap();
        pong.recv_timeout(Duration::from_secs(1)).unwrap().unwrap();
        plain.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        c.exchange(frame.clone()).unwrap();
        svc.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let (sp50, sp99) = (pct(&mut svc, 0.5), pct(&mut svc, 0.99));
    let (pp50, pp99) = (pct(&mut plain, 0.5), pct(&mut plain, 0.99));
    println!("{n} round trips, interleaved, loopback TCP");
    println!("service sense->cmd: p50 {sp50:.1} us, p99 {sp99:.1} us");
    println!("plain ping-pong:    p50 {pp50:.1} us, p99 {pp99:.1} us");
    println!("ratio p50 {:.2}, p99 {:.2}", sp50 / pp50, sp99 / pp99);
    running.stop().unwrap();
}
