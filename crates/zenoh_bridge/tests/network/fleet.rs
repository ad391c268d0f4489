//! Several services, one fleet, on loopback: a router holding a storage
//! (`operant-zenoh store`'s), three fleet services and a robot generator.
//! Each robot is answered by one member; a member that joins takes only its
//! share, from the states the old owners let go; a member killed (no save,
//! no hand-off) has its robots answered by the others within 2 s from
//! states no older than the save interval; and no frame is ever answered
//! twice (each command carries its frame's `seq`).

use operant_zenoh::net::{Options, Running, free_loopback_endpoint, serve};
use operant_zenoh::service::Config;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;

const ROBOTS: usize = 24;
const HZ: f64 = 20.0;
const SAVE_EVERY: f64 = 0.5;

fn member(router: &str, id: &str) -> Running {
    let o = Options {
        connect: vec![router.to_string()],
        ..Options::default()
    };
    serve(
        &o,
        Config {
            fleet: Some(id.into()),
            save_every: SAVE_EVERY,
            ..Config::default()
        },
    )
    .unwrap()
}

/// What the robots heard: commands per (robot, seq), and when each robot
/// last got one.
#[derive(Default)]
struct Heard {
    answers: HashMap<(String, u64), usize>,
    last: HashMap<String, Instant>,
    count: HashMap<String, u64>,
}

/// The robots: one session putting every robot's frame at 20 Hz (a
/// collision now and then, so that they learn) and hearing every `cmd`.
struct Generator {
    heard: Arc<Mutex<Heard>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    _sub: zenoh::pubsub::Subscriber<()>,
}

fn robot(i: usize) -> String {
    format!("bot{i}")
}

impl Generator {
    fn start(router: &str) -> Self {
        let mut c = zenoh::Config::default();
        c.insert_json5("connect/endpoints", &format!("[\"{router}\"]"))
            .unwrap();
        c.insert_json5("scouting/multicast/enabled", "false")
            .unwrap();
        let session = zenoh::open(c).wait().unwrap();
        let heard: Arc<Mutex<Heard>> = Arc::default();
        let h = heard.clone();
        let sub = session
            .declare_subscriber("operant/*/cmd")
            .callback(move |s| {
                let robot = s.key_expr().as_str().split('/').nth(1).unwrap().to_string();
                let cmd: serde_json::Value =
                    serde_json::from_slice(&s.payload().to_bytes()).unwrap();
                let seq = cmd["seq"].as_u64().unwrap();
                let mut g = h.lock().unwrap();
                *g.answers.entry((robot.clone(), seq)).or_default() += 1;
                *g.count.entry(robot.clone()).or_default() += 1;
                g.last.insert(robot, Instant::now());
            })
            .wait()
            .unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let st = stop.clone();
        let thread = std::thread::spawn(move || {
            let period = Duration::from_secs_f64(1.0 / HZ);
            let start = Instant::now();
            let mut seq = 0u64;
            while !st.load(Ordering::Relaxed) {
                seq += 1;
                for i in 0..ROBOTS {
                    let frame = serde_json::json!({
                        "seq": seq,
                        "proximity": vec![0.0; 8],
                        "light": vec![500.0; 8],
                        "collision": (seq + i as u64).is_multiple_of(40),
                    });
                    session
                        .put(format!("operant/{}/sense", robot(i)), frame.to_string())
                        .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
                        .wait()
                        .unwrap();
                }
                let next = start + period.mul_f64(seq as f64);
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
            }
            let _ = session.close().wait();
        });
        Self {
            heard,
            stop,
            thread: Some(thread),
            _sub: sub,
        }
    }

    /// (robot, seq) pairs answered more than once.
    fn twice(&self) -> Vec<(String, u64, usize)> {
        let g = self.heard.lock().unwrap();
        g.answers
            .iter()
            .filter(|(_, n)| **n > 1)
            .map(|((r, s), n)| (r.clone(), *s, *n))
            .collect()
    }

    /// Commands each robot has heard.
    fn counts(&self) -> HashMap<String, u64> {
        self.heard.lock().unwrap().count.clone()
    }

    fn last(&self, robot: &str) -> Option<Instant> {
        self.heard.lock().unwrap().last.get(robot).copied()
    }
}

impl Drop for Generator {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Which members hold each robot, and its frames there.
fn holders(members: &[(&str, &Running)]) -> HashMap<String, Vec<(String, u64)>> {
    let mut out: HashMap<String, Vec<(String, u64)>> = HashMap::new();
    for (id, m) in members {
        let g = m.service.lock().unwrap();
        for r in g.robots.keys() {
            let frames = g.status(r, 0.0).unwrap().frames;
            out.entry(r.clone())
                .or_default()
                .push((id.to_string(), frames));
        }
    }
    out
}

/// Wait until every robot is held by exactly one member, the one
/// rendezvous hashing over `members` names, and has been answered in the
/// last 0.3 s (at most `within`).
fn settle(
    g: &Generator,
    members: &[(&str, &Running)],
    within: Duration,
) -> HashMap<String, String> {
    let mut view = operant_zenoh::fleet::Fleet::new(members[0].0);
    for (id, _) in members {
        view.join(id);
    }
    let t0 = Instant::now();
    loop {
        let h = holders(members);
        let fresh = (0..ROBOTS).all(|i| {
            g.last(&robot(i))
                .is_some_and(|t| t.elapsed() < Duration::from_millis(300))
        });
        let right = h.len() == ROBOTS
            && h.iter()
                .all(|(r, v)| v.len() == 1 && v[0].0 == view.owner(r));
        if fresh && right {
            return h.into_iter().map(|(r, v)| (r, v[0].0.clone())).collect();
        }
        assert!(t0.elapsed() < within, "not settled in {within:?}: {h:?}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_fleet_shares_its_robots_hands_them_over_and_survives_a_killed_member() {
    let router_at = free_loopback_endpoint().unwrap();
    let router = operant_zenoh::share::serve_store(&Options {
        listen: vec![router_at.clone()],
        ..Options::default()
    })
    .unwrap();
    let s1 = member(&router_at, "s1");
    let s2 = member(&router_at, "s2");
    let s3 = member(&router_at, "s3");
    // Members hear of each other through the router.
    std::thread::sleep(Duration::from_millis(500));
    let robots = Generator::start(&router_at);
    let owners = settle(
        &robots,
        &[("s1", &s1), ("s2", &s2), ("s3", &s3)],
        Duration::from_secs(20),
    );
    for s in ["s1", "s2", "s3"] {
        let n = owners.values().filter(|o| *o == s).count();
        assert!(n >= 2, "{s} owns {n} of {ROBOTS}: {owners:?}");
    }
    std::thread::sleep(Duration::from_secs(1));

    // A fourth member joins: it takes only its share, each robot from the
    // state its old owner let go (frames go on from where they were).
    let (before, heard_before) = (
        holders(&[("s1", &s1), ("s2", &s2), ("s3", &s3)]),
        robots.counts(),
    );
    let s4 = member(&router_at, "s4");
    let all = [("s1", &s1), ("s2", &s2), ("s3", &s3), ("s4", &s4)];
    let owners4 = settle(&robots, &all, Duration::from_secs(10));
    let (after, heard_after) = (holders(&all), robots.counts());
    let mut moved = 0;
    for (r, o) in &owners4 {
        if *o == "s4" {
            moved += 1;
            // What s4 restored: its count less the frames answered since
            // the join (each heard): no frame of learning lost.
            let since = heard_after[r] - heard_before[r];
            let restored = after[r][0].1.saturating_sub(since);
            assert!(
                restored + 2 >= before[r][0].1,
                "{r} lost learning in the hand-off: {} frames before, s4 restored {restored}",
                before[r][0].1,
            );
        } else {
            assert_eq!(o, &owners[r], "{r} moved between old members");
        }
    }
    assert!(moved >= 1, "s4 took no robot: {owners4:?}");

    // Kill s2: its robots are answered by the others within 2 s, from
    // states no older than the save interval.
    std::thread::sleep(Duration::from_secs(1));
    let victims: Vec<String> = owners4
        .iter()
        .filter(|(_, o)| *o == "s2")
        .map(|(r, _)| r.clone())
        .collect();
    assert!(!victims.is_empty());
    let (at_kill, heard_at_kill) = (holders(&[("s2", &s2)]), robots.counts());
    let killed = Instant::now();
    s2.kill();
    let rest = [("s1", &s1), ("s3", &s3), ("s4", &s4)];
    let t0 = Instant::now();
    while !victims.iter().all(|r| {
        robots
            .last(r)
            .is_some_and(|t| t > killed + Duration::from_millis(10))
    }) {
        assert!(
            t0.elapsed() < Duration::from_secs(2),
            "s2's robots not answered within 2 s: {:?}",
            victims
                .iter()
                .map(|r| (r, robots.last(r).map(|t| t > killed)))
                .collect::<Vec<_>>()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let took = killed.elapsed();
    let owners3 = settle(&robots, &rest, Duration::from_secs(5));
    let (now, heard_now) = (holders(&rest), robots.counts());
    // The frames a new owner restored: its count less those it answered
    // since (each answer heard); at most a save interval's behind.
    let lost_at_most = (SAVE_EVERY * HZ) as u64 + 4;
    for r in &victims {
        let (old, new) = (at_kill[r][0].1, now[r][0].1);
        let since = heard_now[r] - heard_at_kill[r];
        let restored = new.saturating_sub(since);
        assert!(
            restored + lost_at_most >= old,
            "{r}: {old} frames at the kill, restored on {} with {restored}",
            owners3[r]
        );
    }
    let twice = robots.twice();
    assert!(twice.is_empty(), "frames answered twice: {twice:?}");
    eprintln!(
        "fleet: {moved} robots moved to s4, {} of s2's answered again {:.0} ms after its kill",
        victims.len(),
        took.as_secs_f64() * 1e3
    );
    drop(robots);
    for m in [s1, s3, s4] {
        m.stop().unwrap();
    }
    assert!(router.storage.store.lock().unwrap().len() >= ROBOTS - 1);
}
