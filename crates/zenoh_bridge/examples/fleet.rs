//! Capacity: ROBOTS robots at HZ frames per second each on one service
//! process over loopback TCP, for SECONDS. Robots are spread over a few
//! client sessions (one thread each); each robot declares its `sense` key and
//! publisher, subscribes to its own `cmd` key, where commands are matched to
//! frames by `seq`, and sends at its own phase of the period (`BURST=1`: each
//! session's robots back to back). Prints frames sent, commands received,
//! frames lost, and the round trip's p50, p90, p99 and max:
//! `cargo run --release -p operant-zenoh --example fleet [ROBOTS] [HZ] [SECONDS] [SESSIONS]`.
//! `FLEET_CONNECT=ENDPOINT` measures a service in another process instead
//! (`ECHO_LISTEN=ENDPOINT` runs only the echo, there, until killed; then
//! `ECHO=1 FLEET_CONNECT=ENDPOINT` measures it: `benches/fleet_apart/run.sh` runs
//! both); `ECHO=1` measures a plain zenoh echo instead of the service (the baseline:
//! the same keys and QoS, each frame answered with a command of its `seq`,
//! no model). `SERVICES=N`: a router (`operant-zenoh store`'s) between
//! the robots and N fleet services (`--fleet s0..`), or with `ECHO=1` one
//! echo, all its clients. Before the fleet starts, `PROBE_S` seconds (5) of an idle
//! stall probe (a thread sleeping 1 ms at a time) show how often this
//! machine itself stops a runnable thread for more than 5 ms.

use operant_zenoh::messages::{Cmd, Sense};
use operant_zenoh::net::{free_loopback_endpoint, serve_loopback, zenoh_config};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::qos::CongestionControl;

fn arg(k: usize, default: f64) -> f64 {
    std::env::args()
        .nth(k)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The idle machine's stalls: sleep 1 ms at a time for `seconds`; returns
/// (oversleeps > 5 ms, their total in s, the largest in s).
fn stall_probe(seconds: f64) -> (usize, f64, f64) {
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    let (mut n, mut total, mut max) = (0, 0.0f64, 0.0f64);
    while Instant::now() < end {
        let t = Instant::now();
        std::thread::sleep(Duration::from_millis(1));
        let over = t.elapsed().as_secs_f64() - 1e-3;
        if over > 5e-3 {
            (n, total) = (n + 1, total + over);
        }
        max = max.max(over);
    }
    (n, total, max)
}

/// The baseline service: a plain zenoh peer that answers every frame on the
/// robot's `cmd` key (a publisher declared per robot, Block and express, as
/// the service's) with a command carrying the frame's `seq`; it listens on
/// a loopback port (`at`, or a free one), or opens with `hub` (a router's
/// client).
fn echo_loopback(
    hub: Option<&operant_zenoh::net::Options>,
    at: Option<String>,
) -> (
    zenoh::Session,
    zenoh::pubsub::Subscriber<()>,
    operant_zenoh::net::Options,
) {
    #[derive(serde::Deserialize)]
    struct Seq {
        seq: u64,
    }
    let endpoint = hub.map_or_else(
        || at.unwrap_or_else(|| free_loopback_endpoint().unwrap()),
        |h| h.connect[0].clone(),
    );
    let server = match hub {
        Some(h) => h.clone(),
        None => operant_zenoh::net::Options {
            listen: vec![endpoint.clone()],
            ..Default::default()
        },
    };
    let session = zenoh::open(zenoh_config(&server).unwrap()).wait().unwrap();
    // Per robot: its `cmd` publisher and its declared `sense` key (declared
    // keys get resources in the routing tables, whose routes zenoh caches;
    // the service does the same).
    type Declared = (
        zenoh::pubsub::Publisher<'static>,
        zenoh::key_expr::KeyExpr<'static>,
    );
    let pubs: Mutex<HashMap<String, Declared>> = Mutex::default();
    let s2 = session.clone();
    let sub = session
        .declare_subscriber("operant/*/sense")
        .callback(move |sample| {
            let key = sample.key_expr().as_str();
            let Some(robot) = key
                .strip_prefix("operant/")
                .and_then(|k| k.strip_suffix("/sense"))
            else {
                return;
            };
            let Ok(f) = serde_json::from_slice::<Seq>(&sample.payload().to_bytes()) else {
                return;
            };
            let c = Cmd::stop(f.seq);
            let Ok(bytes) = serde_json::to_vec(&c) else {
                return;
            };
            let mut pubs = pubs.lock().unwrap();
            let (p, _) = pubs.entry(robot.to_string()).or_insert_with(|| {
                let ke = s2
                    .declare_keyexpr(format!("operant/{robot}/cmd"))
                    .wait()
                    .unwrap();
                let sense = s2
                    .declare_keyexpr(format!("operant/{robot}/sense"))
                    .wait()
                    .unwrap();
                let p = s2
                    .declare_publisher(ke)
                    .congestion_control(CongestionControl::Block)
                    .express(true)
                    .wait()
                    .unwrap();
                (p, sense)
            });
            let _ = p.put(bytes).encoding(Encoding::APPLICATION_JSON).wait();
        })
        .wait()
        .unwrap();
    let client = operant_zenoh::net::Options {
        connect: vec![endpoint],
        ..Default::default()
    };
    (session, sub, client)
}

fn main() {
    let (robots, hz, seconds, sessions) = (
        arg(1, 1000.0) as usize,
        arg(2, 20.0),
        arg(3, 10.0),
        arg(4, 4.0) as usize,
    );
    let config = operant_zenoh::service::Config {
        watchdog: 60.0,
        ..Default::default()
    };
    // ECHO_LISTEN=ENDPOINT: only the echo, listening there until killed,
    // for a `FLEET_CONNECT` run against it in another process.
    if let Ok(at) = std::env::var("ECHO_LISTEN") {
        let _echo = echo_loopback(None, Some(at));
        loop {
            std::thread::park();
        }
    }
    // FLEET_CONNECT=ENDPOINT: measure a service running in another process
    // (`operant-zenoh --listen ENDPOINT serve --watchdog 60`) instead of one
    // in this process.
    let echo = std::env::var("ECHO").is_ok_and(|v| v == "1");
    let services: usize = std::env::var("SERVICES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let mut echo_peer = None;
    let mut hub = None;
    let (running, client) = match std::env::var("FLEET_CONNECT") {
        Ok(e) => (
            Vec::new(),
            operant_zenoh::net::Options {
                connect: vec![e],
                ..Default::default()
            },
        ),
        Err(_) if services > 0 => {
            let at = free_loopback_endpoint().unwrap();
            hub = Some(
                operant_zenoh::share::serve_store(&operant_zenoh::net::Options {
                    listen: vec![at.clone()],
                    ..Default::default()
                })
                .unwrap(),
            );
            // Members (and the echo) are zenoh clients of the router, as in
            // a deployment (docs/zenoh.md), with the service's queue
            // (`MEMBER_MODE=peer`: peers).
            let cfg =
                std::env::temp_dir().join(format!("operant-fleet-{}.json5", std::process::id()));
            let mode = std::env::var("MEMBER_MODE").unwrap_or_else(|_| "client".into());
            std::fs::write(
                &cfg,
                format!(
                    "{{ mode: \"{mode}\", scouting: {{ multicast: {{ enabled: false }} }}, \
                     transport: {{ link: {{ tx: {{ queue: {{ size: {{ data: 16 }} }} }} }} }} }}"
                ),
            )
            .unwrap();
            let o = operant_zenoh::net::Options {
                connect: vec![at.clone()],
                config_file: Some(cfg),
                ..Default::default()
            };
            let members = if echo {
                let (s, sub, _) = echo_loopback(Some(&o), None);
                echo_peer = Some((s, sub));
                Vec::new()
            } else {
                (0..services)
                    .map(|i| {
                        let c = operant_zenoh::service::Config {
                            fleet: Some(format!("s{i}")),
                            ..config.clone()
                        };
                        operant_zenoh::net::serve(&o, c).unwrap()
                    })
                    .collect()
            };
            let robots_side = operant_zenoh::net::Options {
                connect: vec![at],
                ..Default::default()
            };
            (members, robots_side)
        }
        Err(_) if echo => {
            let (s, sub, c) = echo_loopback(None, None);
            echo_peer = Some((s, sub));
            (Vec::new(), c)
        }
        Err(_) => {
            let (r, c) = serve_loopback(config).unwrap();
            (vec![r], c)
        }
    };
    let probe_s: f64 = std::env::var("PROBE_S")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5.0);
    let (stalls, stalled, worst) = stall_probe(probe_s);
    println!(
        "idle machine: {stalls} stalls > 5 ms in {probe_s} s ({:.1}% of the time), the largest {:.1} ms",
        100.0 * stalled / probe_s.max(1e-9),
        worst * 1e3
    );

    // Send times by (robot, seq); the subscriber takes them out as commands come.
    let sent: Arc<Mutex<HashMap<(usize, u64), Instant>>> = Arc::default();
    let rtts: Arc<Mutex<Vec<f64>>> = Arc::default();
    let joined: Arc<std::sync::atomic::AtomicUsize> = Arc::default();
    // Each robot hears its own `cmd` key, as a robot on zenoh would; the
    // callback matches a command to its frame by robot and `seq`.
    let on_cmd = {
        let (sent, rtts, joined) = (Arc::clone(&sent), Arc::clone(&rtts), Arc::clone(&joined));
        Arc::new(move |robot: usize, s: zenoh::sample::Sample| {
            let now = Instant::now();
            let Ok(c) = serde_json::from_slice::<Cmd>(&s.payload().to_bytes()) else {
                return;
            };
            if c.seq == 0 {
                joined.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            } else if let Some(t) = sent.lock().unwrap().remove(&(robot, c.seq)) {
                rtts.lock().unwrap().push((now - t).as_secs_f64());
            }
        })
    };
    std::thread::sleep(Duration::from_millis(500));
    // Warm-up, not measured: every robot joins with two frames (seq 0, the
    // second once the first is answered: the service makes a robot on its
    // first frame and declares its keys on its second), and the run starts
    // once the service has answered them all (a fleet comes up over time;
    // zenoh's declarations for a new robot cost more than its frames).
    let barrier = Arc::new(std::sync::Barrier::new(sessions + 1));
    let second = Arc::new(std::sync::Barrier::new(sessions + 1));
    let go = Arc::new(std::sync::OnceLock::<Instant>::new());
    let period = Duration::from_secs_f64(1.0 / hz);
    let ticks = (seconds * hz) as u64;
    let per = robots.div_ceil(sessions);
    let threads: Vec<_> = (0..sessions)
        .map(|k| {
            let (client, sent, barrier, second, go, on_cmd) = (
                client.clone(),
                Arc::clone(&sent),
                Arc::clone(&barrier),
                Arc::clone(&second),
                Arc::clone(&go),
                Arc::clone(&on_cmd),
            );
            std::thread::spawn(move || {
                let s = zenoh::open(zenoh_config(&client).unwrap()).wait().unwrap();
                let ids: Vec<usize> = (k * per..((k + 1) * per).min(robots)).collect();
                // Each robot declares its publisher once, as a robot on zenoh would.
                let pubs: Vec<_> = ids
                    .iter()
                    .map(|r| {
                        // A declared key expression travels as a number and
                        // lets the service's router cache the route.
                        let ke = s
                            .declare_keyexpr(format!("operant/r{r}/sense"))
                            .wait()
                            .unwrap();
                        s.declare_publisher(ke)
                            .encoding(Encoding::APPLICATION_JSON)
                            .congestion_control(CongestionControl::Block)
                            .wait()
                            .unwrap()
                    })
                    .collect();
                let subs: Vec<_> = ids
                    .iter()
                    .map(|&r| {
                        let on_cmd = Arc::clone(&on_cmd);
                        s.declare_subscriber(format!("operant/r{r}/cmd"))
                            .callback(move |sample| on_cmd(r, sample))
                            .wait()
                            .unwrap()
                    })
                    .collect();
                let frame = |seq: u64| Sense {
                    seq,
                    time: seq as f64 / hz,
                    proximity: vec![0.0, 300.0, 500.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    light: vec![480.0; 8],
                    collision: Some(seq.is_multiple_of(40)),
                    ..Sense::default()
                };
                let join = || {
                    for p in &pubs {
                        p.put(serde_json::to_vec(&frame(0)).unwrap())
                            .wait()
                            .unwrap();
                    }
                };
                join();
                barrier.wait();
                second.wait();
                join();
                barrier.wait();
                let start = *go.wait();
                let mut late = Duration::ZERO;
                // Robot r sends at phase r / ROBOTS of each period (robots'
                // clocks are not in step); BURST=1 sends each session's
                // robots back to back at the start of the period instead.
                let burst = std::env::var("BURST").is_ok_and(|v| v == "1");
                let slot_us: u64 = std::env::var("SLOT_US")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(1000)
                    .max(1);
                for tick in 0..ticks {
                    for (r, publisher) in ids.iter().zip(&pubs) {
                        let phase = if burst {
                            0.0
                        } else {
                            *r as f64 / robots as f64
                        };
                        // Due times are rounded down to `SLOT_US` (1 ms): one
                        // wake-up of this thread per slot, not per robot.
                        let offset = period.mul_f64(phase).as_micros() as u64;
                        let due = start
                            + period.mul_f64(tick as f64)
                            + Duration::from_micros(offset - offset % slot_us);
                        match due.checked_duration_since(Instant::now()) {
                            Some(wait) => std::thread::sleep(wait),
                            None => late = late.max(Instant::now() - due),
                        }
                        let bytes = serde_json::to_vec(&frame(tick + 1)).unwrap();
                        sent.lock().unwrap().insert((*r, tick + 1), Instant::now());
                        publisher.put(bytes).wait().unwrap();
                    }
                }
                (late, subs, s)
            })
        })
        .collect();
    let t = Instant::now();
    for round in 1..=2 {
        barrier.wait();
        while joined.load(std::sync::atomic::Ordering::Relaxed) < round * robots
            && t.elapsed() < Duration::from_secs(120)
        {
            std::thread::sleep(Duration::from_millis(50));
        }
        if round == 1 {
            second.wait();
        }
    }
    // ...and, for the service, once every robot is announced (its
    // liveliness token, declared off the frame path), so that no joining
    // work is left in the measured run.
    if !echo {
        let watcher = zenoh::open(zenoh_config(&client).unwrap()).wait().unwrap();
        while t.elapsed() < Duration::from_secs(120) {
            // A channel with room for every reply: replies already known
            // locally are sent during the get itself, and zenoh's default
            // (256) would block it on its own caller.
            let tokens = watcher
                .liveliness()
                .get("operant/*/alive")
                .with(zenoh::handlers::FifoChannel::new(2 * robots + 16))
                .timeout(Duration::from_secs(5))
                .wait()
                .unwrap();
            if std::iter::from_fn(|| tokens.recv().ok()).count() >= robots {
                break;
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        let _ = watcher.close().wait();
    }
    let warm = t.elapsed();
    let _ = go.set(Instant::now() + Duration::from_millis(200));
    let ends: Vec<_> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    let late = ends.iter().map(|e| e.0).max().unwrap_or_default();
    std::thread::sleep(Duration::from_secs(2)); // the last commands
    drop(ends);
    let frames = robots as u64 * ticks;
    let mut r = rtts.lock().unwrap().clone();
    r.sort_by(f64::total_cmp);
    let q = |p: f64| {
        if r.is_empty() {
            f64::NAN
        } else {
            r[((r.len() - 1) as f64 * p).round() as usize] * 1e3
        }
    };
    println!(
        "warm-up: {} of {robots} robots answered twice (and announced) in {:.1} s",
        joined.load(std::sync::atomic::Ordering::Relaxed) / 2,
        warm.as_secs_f64()
    );
    let what = match (echo, services) {
        (true, 0) => "plain echo".to_string(),
        (true, _) => "plain echo through a router".to_string(),
        (false, 0) => "service".to_string(),
        (false, n) => format!("{n} fleet services through a router"),
    };
    println!(
        "{what}: robots {robots} at {hz} Hz for {seconds} s over {sessions} sessions: {frames} frames, {} commands, {} lost; round trip p50 {:.2} ms, p90 {:.2} ms, p99 {:.2} ms, max {:.2} ms; senders at most {:.1} ms late",
        r.len(),
        frames - r.len() as u64,
        q(0.5),
        q(0.9),
        q(0.99),
        q(1.0),
        late.as_secs_f64() * 1e3
    );
    for r in running {
        r.stop().unwrap();
    }
    drop(echo_peer);
    drop(hub);
}
