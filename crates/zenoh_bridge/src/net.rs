//! The zenoh shell around `Service`: one subscriber for every robot's
//! `sense`, queryables for `state`, `params` and `control`, liveliness tokens,
//! and a timer thread for the watchdog, `status` and periodic saves. Sync
//! zenoh API (`Wait`), a FIFO channel and a worker thread per declaration.

use crate::service::{Admission, Answer, Claim, Config, Service, save_snapshots};
use crate::share::{Membership, Storage};
use crate::store::Store;
use operant_zenoh_wire::messages::{Cmd, SharedState};
pub use operant_zenoh_wire::options::{Options, zenoh_config};
use operant_zenoh_wire::{Format, Keys};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::key_expr::KeyExpr;
use zenoh::qos::CongestionControl;

/// A running service; `stop` (or dropping it) saves every state and ends it.
pub struct Running {
    stop: Arc<AtomicBool>,
    save_budget: Duration,
    threads: Vec<JoinHandle<()>>,
    /// The service's state, shared with the workers.
    pub service: Arc<Mutex<Service>>,
    session: zenoh::Session,
    keys: Keys,
    _sense: zenoh::pubsub::Subscriber<()>,
    _alive: zenoh::liveliness::LivelinessToken,
    /// In a fleet: this member's storage and membership.
    fleet: Option<(Storage, Membership)>,
}

fn put(session: &zenoh::Session, key: &str, value: &impl serde::Serialize) {
    put_as(session, key, value, Format::Json);
}

/// What the service declares for a robot once it exists: its liveliness
/// token and publishers on `sense` (a [`key_holder`]), `cmd` and
/// `status`. Declared keys give the robot's keys resources in the routing
/// tables, whose routes zenoh caches; without them each sample's key is
/// matched against every resource, a cost that grows with the fleet.
struct RobotKeys {
    _sense: zenoh::pubsub::Publisher<'static>,
    cmd: zenoh::pubsub::Publisher<'static>,
    status: zenoh::pubsub::Publisher<'static>,
    /// In a fleet: the robot's shared state goes out on it.
    snapshot: Option<zenoh::pubsub::Publisher<'static>>,
}

impl RobotKeys {
    fn declare(s: &zenoh::Session, k: &Keys, robot: &str, fleet: bool) -> zenoh::Result<Self> {
        let cmd = s.declare_keyexpr(k.key(robot, "cmd")).wait()?;
        let status = s.declare_keyexpr(k.key(robot, "status")).wait()?;
        Ok(Self {
            _sense: key_holder(s, k, robot, "sense")?,
            cmd: s
                .declare_publisher(cmd)
                .congestion_control(CongestionControl::Block)
                .express(true)
                .wait()?,
            status: s
                .declare_publisher(status)
                .encoding(Encoding::APPLICATION_JSON)
                .congestion_control(CongestionControl::Block)
                .wait()?,
            snapshot: if fleet {
                Some(crate::share::declare_snapshot(s, k, robot)?)
            } else {
                None
            },
        })
    }
}

/// [`crate::share::put`]'s way out for `robot`: its declared `snapshot`
/// publisher if it has one (the bytes are taken), else back to a plain put.
fn put_snapshot(links: &Links, robot: &str, bytes: Vec<u8>) -> Option<Vec<u8>> {
    let declared = links.lock().ok()?.get(robot).cloned();
    match declared.as_ref().and_then(|r| r.snapshot.as_ref()) {
        Some(p) => {
            drop(p.put(bytes).wait());
            None
        }
        None => Some(bytes),
    }
}

/// A publisher on `robot`'s `leaf` that never puts: it gives the key a
/// resource in the router this session is connected to, not only in the
/// session (a declared key expression stays in the session; a publisher's
/// interest reaches the router). Samples from another router, whose key
/// arrives as a string, then find a cached route there instead of being
/// matched against every resource, three times a sample (zenoh 1.10's
/// `Resource::get_matches`, the routers' main cost in a fleet across hosts).
fn key_holder(
    s: &zenoh::Session,
    k: &Keys,
    robot: &str,
    leaf: &str,
) -> zenoh::Result<zenoh::pubsub::Publisher<'static>> {
    let ke = s.declare_keyexpr(k.key(robot, leaf)).wait()?;
    s.declare_publisher(ke).wait()
}

/// The keys of another member's robot that reach this member's router from
/// other routers: its frames, and its status and shared state.
const FOREIGN_LEAVES: [&str; 3] = ["sense", "status", "snapshot"];

/// A frame for the maker thread: a new robot's, or one behind it.
struct Queued {
    robot: String,
    bytes: Vec<u8>,
    format: Format,
    now: f64,
}

/// The robots whose keys are declared (see [`RobotKeys`]).
type Links = Mutex<HashMap<String, Arc<RobotKeys>>>;

/// Robots another fleet member answers, as this one hears their frames:
/// seen once, or [`key_holder`]s on their [`FOREIGN_LEAVES`] declared here on
/// their second frame, so that zenoh caches the routes of their samples
/// instead of matching each against every resource (with two members, that
/// matching outran the frames of 1,000 robots). At most [`FOREIGN_MAX`] of
/// each, so a flood of ids cannot grow it without bound.
#[derive(Default)]
struct Foreign {
    seen: std::collections::HashSet<String>,
    declared: HashMap<String, Vec<zenoh::pubsub::Publisher<'static>>>,
}

/// The bound on [`Foreign`]'s sets.
const FOREIGN_MAX: usize = 20_000;

/// New robots made (and in a fleet, their shared states fetched) together.
const MAKE_BATCH: usize = 512;

impl Foreign {
    fn heard(&mut self, s: &zenoh::Session, k: &Keys, robot: &str) {
        if self.declared.contains_key(robot) {
            return;
        }
        if self.seen.remove(robot) {
            if self.declared.len() < FOREIGN_MAX
                && let Ok(p) = FOREIGN_LEAVES
                    .iter()
                    .map(|leaf| key_holder(s, k, robot, leaf))
                    .collect::<zenoh::Result<Vec<_>>>()
            {
                self.declared.insert(robot.to_string(), p);
            }
        } else if self.seen.len() < FOREIGN_MAX {
            self.seen.insert(robot.to_string());
        }
    }
}

/// One sense sample: a live robot's is answered here, in zenoh's receive
/// task; a new robot's is queued for the maker thread, so that the making of
/// thousands of new robots never delays a refusal or a live robot.
#[allow(clippy::too_many_arguments)]
fn on_sense(
    s: &zenoh::Session,
    k: &Keys,
    svc: &Mutex<Service>,
    links: &Links,
    foreign: &Mutex<Foreign>,
    maker: &std::sync::mpsc::Sender<Queued>,
    sample: &zenoh::sample::Sample,
    now: f64,
    fleet: bool,
) {
    let Some(robot) = k.robot_of(sample.key_expr().as_str(), "sense") else {
        return;
    };
    let bytes = sample.payload().to_bytes();
    // A robot that speaks CBOR is answered in CBOR; JSON otherwise.
    let format = Format::of(sample.encoding());
    // Admission first (a new robot's frame goes to the maker unparsed, so a
    // flood of new ids costs the receive task little), then a live robot's
    // frame is parsed outside the lock, which is held for the step alone.
    let Ok(route) = svc.lock().map(|mut g| g.admit(robot)) else {
        return;
    };
    match route {
        Admission::Live => {
            let parsed = crate::service::parse(&bytes, format);
            if let Ok(answer) = svc
                .lock()
                .map(|mut g| g.on_parsed(robot, parsed, format, now))
            {
                // A robot's second frame (its first came through the maker)
                // declares its keys here, before its answer: a put on an
                // undeclared key is matched against every resource, a cost
                // that grows with the fleet and, for a thousand robots
                // joining at once, outruns their frames. One-frame ids (a
                // flood) never get here.
                let declared = declared_keys(s, k, links, robot, fleet);
                answer_robot(s, k, declared, robot, answer, format);
            }
        }
        Admission::Refused(served) => {
            let e = crate::service::refusal(robot, served, &crate::service::parse(&bytes, format));
            put_as(s, &k.key(robot, "error"), &e, format);
        }
        Admission::Elsewhere => {
            if let Ok(mut f) = foreign.lock() {
                f.heard(s, k, robot);
            }
        }
        Admission::Queue => {
            let _ = maker.send(Queued {
                robot: robot.to_string(),
                bytes: bytes.into_owned(),
                format,
                now,
            });
        }
    }
}

/// A live robot's declared keys, declared now if they are not yet (taken
/// out of the map, so that no lock is held while a put with congestion
/// control Block waits for the link's queue).
fn declared_keys(
    s: &zenoh::Session,
    k: &Keys,
    links: &Links,
    robot: &str,
    fleet: bool,
) -> Option<Arc<RobotKeys>> {
    let known = links.lock().ok()?.get(robot).cloned();
    known.or_else(|| match RobotKeys::declare(s, k, robot, fleet) {
        Ok(r) => {
            let r = Arc::new(r);
            links.lock().ok()?.insert(robot.to_string(), r.clone());
            Some(r)
        }
        Err(e) => {
            eprintln!("operant-zenoh: declaring {robot}'s keys: {e}");
            None
        }
    })
}

/// A new robot's first frame, off the receive path: its controller made
/// (from its state file, or in a fleet from `shared`, the newest shared
/// state fetched) outside the lock; only taking it in and the frame's step
/// hold it. In a fleet, a robot its old owner still holds is not answered
/// (by either): its next frame asks again. The step is at `now`, when it is
/// made, not when the frame came: the watchdog counts a robot's silence
/// from its last step, so a frame that waited for the maker longer than
/// the watchdog's timeout does not draw a stop right behind its answer.
#[allow(clippy::too_many_arguments)] // the maker thread's handles, one call site
fn make_and_answer(
    s: &zenoh::Session,
    k: &Keys,
    svc: &Mutex<Service>,
    own: Option<&Mutex<Store>>,
    links: &Links,
    q: Queued,
    shared: Option<SharedState>,
    now: f64,
) {
    let Ok(m) =
        svc.lock().map(
            |mut g| match (g.robots.contains_key(&q.robot), g.fleet().is_some()) {
                (true, _) => Ok(None),
                (false, false) => Ok(Some(g.maker(&q.robot))),
                (false, true) => match g.claim(&q.robot, shared, q.now) {
                    Claim::Make(m) => Ok(Some(*m)),
                    Claim::Kept => Ok(None),
                    Claim::Wait => {
                        g.made(&q.robot);
                        Err(())
                    }
                },
            },
        )
    else {
        return;
    };
    let Ok(m) = m else { return };
    let parsed = crate::service::parse(&q.bytes, q.format);
    let made = m.map(|m| {
        let decl = parsed.as_ref().ok().and_then(|f| f.layout.clone());
        let r = m.make(decl.as_ref());
        (m, r)
    });
    // A state put since the fetch (this member's storage inserts before
    // the service hears of it, and the service is locked here) that is
    // newer than the one made from: not adopted, the frame not answered;
    // the robot's next frame is made from that state.
    let Ok(Some(answer)) = svc.lock().map(|mut g| {
        if let Some((m, r)) = made {
            let newer = own
                .and_then(|o| o.lock().ok())
                .is_some_and(|st| m.superseded_by(st.get(&q.robot)));
            if newer {
                g.made(&q.robot);
                return None;
            }
            g.adopt(&q.robot, m, r);
        }
        let a = g.on_parsed(&q.robot, parsed, q.format, now);
        g.made(&q.robot);
        Some(a)
    }) else {
        return;
    };
    let declared = links.lock().ok().and_then(|l| l.get(&q.robot).cloned());
    answer_robot(s, k, declared, &q.robot, answer, q.format);
}

/// Publish a frame's answer: on the robot's declared `cmd` publisher if it
/// has one, else a plain put.
fn answer_robot(
    s: &zenoh::Session,
    k: &Keys,
    declared: Option<Arc<RobotKeys>>,
    robot: &str,
    answer: Answer,
    format: Format,
) {
    match answer {
        Answer::Cmd(c) => match (declared, format.encode(&c)) {
            (Some(r), Ok(bytes)) => drop(r.cmd.put(bytes).encoding(format.encoding()).wait()),
            _ => put_as(s, &k.key(robot, "cmd"), &c, format),
        },
        Answer::Error(e) => put_as(s, &k.key(robot, "error"), &e, format),
        Answer::Answered => {}
    }
}

fn put_as(session: &zenoh::Session, key: &str, value: &impl serde::Serialize, f: Format) {
    if let Ok(bytes) = f.encode(value) {
        let _ = session
            .put(key, bytes)
            .encoding(f.encoding())
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait();
    }
}

/// A zenoh endpoint on a loopback TCP port free now (tests, benchmarks,
/// demos: another process may take it before it is listened on).
pub fn free_loopback_endpoint() -> Result<String, String> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map_err(|e| e.to_string())?
        .port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

/// Serve on a free loopback TCP port with no periodic saves (tests,
/// benchmarks, demos); returns the running service and the options a client
/// connects with.
pub fn serve_loopback(config: Config) -> Result<(Running, Options), String> {
    let endpoint = free_loopback_endpoint()?;
    let server = Options {
        listen: vec![endpoint.clone()],
        ..Options::default()
    };
    let running = serve(
        &server,
        Config {
            save_every: 0.0,
            ..config
        },
    )?;
    let client = Options {
        connect: vec![endpoint],
        ..Options::default()
    };
    Ok((running, client))
}

/// Open a session and serve.
pub fn serve(o: &Options, mut config: Config) -> Result<Running, String> {
    let session = zenoh::open(zenoh_config(o)?)
        .wait()
        .map_err(|e| format!("zenoh: {e}"))?;
    let keys = Keys::new(&o.prefix);
    if let Some(id) = config.fleet.as_mut().filter(|id| id.is_empty()) {
        *id = session.zid().to_string();
    }
    let (save_every, save_budget) = (config.save_every, config.save_budget);
    let service = Arc::new(Mutex::new(Service::new(config)));
    let stop = Arc::new(AtomicBool::new(false));
    let t0 = Instant::now();
    let mut threads = Vec::new();
    let service_token = session
        .liveliness()
        .declare_token(keys.service_alive())
        .wait()
        .map_err(|e| e.to_string())?;

    // Frames in, commands out: a live robot's in zenoh's receive task (a
    // callback), so a frame costs no hand-over to another thread and no
    // wake-up; a new robot's in the maker thread.
    let links: Arc<Links> = Arc::default();
    // Each robot's liveliness token (`<prefix>/<robot>/alive`).
    let alive: Arc<Mutex<HashMap<String, zenoh::liveliness::LivelinessToken>>> = Arc::default();
    let (maker, made) = std::sync::mpsc::channel::<Queued>();
    // Robots another member now answers: their keys are undeclared by the
    // timer thread (not in the zenoh callbacks that learn of them).
    let handed: Arc<Mutex<Vec<String>>> = Arc::default();
    // In a fleet: a storage of the shared states, and the membership (the
    // members already there learnt before any frame is answered).
    let fleet = match service.lock().map(|g| g.fleet().is_some()) {
        Ok(true) => {
            let (svc, h) = (service.clone(), handed.clone());
            let storage = crate::share::storage(&session, &keys, move |state| {
                let stale = svc.lock().is_ok_and(|mut g| g.on_shared(state));
                if stale && let Ok(mut h) = h.lock() {
                    h.push(state.robot.clone());
                }
            })?;
            let h = handed.clone();
            let membership = crate::share::join(
                &session,
                &keys,
                service.clone(),
                storage.store.clone(),
                move |ids| drop(h.lock().map(|mut h| h.extend_from_slice(ids))),
            )?;
            Some((storage, membership))
        }
        _ => None,
    };
    let own_store = fleet.as_ref().map(|(st, _)| st.store.clone());
    let in_fleet = fleet.is_some();
    {
        let (s, k, svc, stop, links, own) = (
            session.clone(),
            keys.clone(),
            service.clone(),
            stop.clone(),
            links.clone(),
            own_store.clone(),
        );
        threads.push(std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                let Ok(first) = made.recv_timeout(Duration::from_millis(50)) else {
                    continue;
                };
                // Every robot waiting now, in one batch: in a fleet their
                // shared states are fetched together, one round trip for
                // all (a member taking over hundreds of robots, or a
                // fleet's first frames, would otherwise wait one per robot).
                let mut batch = vec![first];
                while batch.len() < MAKE_BATCH
                    && let Ok(q) = made.try_recv()
                {
                    batch.push(q);
                }
                // In a fleet, the robots not held here, each once (a
                // robot's later frames wait behind its first), and the
                // state held here of those back after a silence.
                let Ok((mut wanted, held)) = svc.lock().map(|g| {
                    let wanted: Vec<&str> = batch
                        .iter()
                        .filter(|q| in_fleet && !g.robots.contains_key(&q.robot))
                        .map(|q| q.robot.as_str())
                        .collect();
                    let held: HashMap<String, SharedState> = wanted
                        .iter()
                        .filter_map(|r| Some((r.to_string(), g.resumed_state(r)?)))
                        .collect();
                    (wanted, held)
                }) else {
                    continue;
                };
                wanted.sort_unstable();
                wanted.dedup();
                // This member's own storage first: it holds every state put
                // since it joined. A released copy (a hand-off) is the last
                // word and is taken at once. Otherwise the storages are
                // asked too, and the newest copy wins: the copy here of a
                // dead member's robot may lack saves that a router's
                // storage holds (this member's link stalled, or the save
                // was still on its way). Robots back after a silence are
                // fetched the same way.
                let mut fetched: HashMap<String, Option<SharedState>> = HashMap::new();
                if let Some(g) = own.as_ref().and_then(|o| o.lock().ok()) {
                    wanted.retain(|r| match g.get(r) {
                        Some(state) if !held.contains_key(*r) => {
                            fetched.insert(r.to_string(), Some(state.clone()));
                            !state.released
                        }
                        _ => true,
                    });
                }
                if !wanted.is_empty() {
                    let states = crate::share::fetch_many(&s, &k, &wanted);
                    for (r, theirs) in wanted.iter().zip(states) {
                        let mine = fetched.remove(*r).flatten();
                        let newest = SharedState::newest(mine.into_iter().chain(theirs));
                        fetched.insert(r.to_string(), newest);
                    }
                }
                for (r, mine) in held {
                    let theirs = fetched.remove(&r).flatten();
                    let newest = SharedState::newest(theirs.into_iter().chain([mine]));
                    fetched.insert(r, newest);
                }
                // Every queued frame of a robot gets its fetched state: the
                // first may wait for the old owner, and a later one given
                // none would make the robot new, its learning lost.
                for q in batch {
                    let shared = fetched.get(&q.robot).cloned().flatten();
                    let now = t0.elapsed().as_secs_f64();
                    make_and_answer(&s, &k, &svc, own.as_deref(), &links, q, shared, now);
                }
            }
        }));
    }
    let sense_subscriber = {
        let (s, k, svc, stop, links) = (
            session.clone(),
            keys.clone(),
            service.clone(),
            stop.clone(),
            links.clone(),
        );
        let foreign = Mutex::new(Foreign::default());
        session
            .declare_subscriber(keys.all("sense"))
            .callback(move |sample| {
                if !stop.load(Ordering::Relaxed) {
                    let now = t0.elapsed().as_secs_f64();
                    on_sense(
                        &s, &k, &svc, &links, &foreign, &maker, &sample, now, in_fleet,
                    );
                }
            })
            .wait()
            .map_err(|e| e.to_string())?
    };

    // Queryables: state, params, control.
    for leaf in ["state", "params", "control"] {
        let q = session
            .declare_queryable(keys.all(leaf))
            .wait()
            .map_err(|e| e.to_string())?;
        let (k, svc, stop) = (keys.clone(), service.clone(), stop.clone());
        threads.push(std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                let Ok(Some(query)) = q.recv_timeout(Duration::from_millis(50)) else {
                    continue;
                };
                let op = query
                    .parameters()
                    .get("op")
                    .map(str::to_string)
                    .or_else(|| {
                        query.payload().map(|p| {
                            let b = p.to_bytes();
                            serde_json::from_slice::<serde_json::Value>(&b)
                                .ok()
                                .and_then(|v| v.get("op").and_then(|o| o.as_str()).map(str::to_string))
                                .unwrap_or_else(|| String::from_utf8_lossy(&b).trim().to_string())
                        })
                    });
                let Ok(mut g) = svc.lock() else { continue };
                let ids: Vec<String> = g.robots.keys().cloned().collect();
                let mut answered = false;
                for id in ids {
                    let Ok(rk) = KeyExpr::try_from(k.key(&id, leaf)) else { continue };
                    if !query.key_expr().intersects(&rk) {
                        continue;
                    }
                    answered = true;
                    let reply: Result<serde_json::Value, String> = match leaf {
                        "state" => serde_json::to_value(g.robots[&id].ctl.snapshot()).map_err(|e| e.to_string()),
                        "params" => serde_json::to_value(g.robots[&id].ctl.params()).map_err(|e| e.to_string()),
                        _ => match op.as_deref() {
                            Some(op) => g.control(&id, op).map(|m| serde_json::json!({"robot": id, "result": m})),
                            None => Err("control needs an operation: ?op=learn_on|learn_off|reset|save|load".into()),
                        },
                    };
                    let _ = match reply {
                        Ok(v) => query
                            .reply(rk.clone(), serde_json::to_vec(&v).unwrap_or_default())
                            .encoding(Encoding::APPLICATION_JSON)
                            .wait(),
                        Err(e) => query
                            .reply_err(serde_json::to_vec(&serde_json::json!({"robot": id, "error": e})).unwrap_or_default())
                            .encoding(Encoding::APPLICATION_JSON)
                            .wait(),
                    };
                }
                if !answered {
                    let _ = query
                        .reply_err(
                            serde_json::to_vec(&serde_json::json!({"error": format!("no robot matches {}", query.key_expr())}))
                                .unwrap_or_default(),
                        )
                        .encoding(Encoding::APPLICATION_JSON)
                        .wait();
                }
            }
        }));
    }

    // Watchdog, status and saves.
    {
        let (s, k, svc, stop, every, links, alive, handed, own) = (
            session.clone(),
            keys.clone(),
            service.clone(),
            stop.clone(),
            save_every,
            links.clone(),
            alive.clone(),
            handed.clone(),
            own_store.clone(),
        );
        threads.push(std::thread::spawn(move || {
            // Each robot's status goes out once a second, spread over the
            // second's ticks (robot i in tick i mod TICKS) so that a large
            // fleet's statuses never come as one burst between frames.
            const TICK: f64 = 0.02;
            const TICKS: usize = 50;
            let mut last_save = 0.0;
            let mut tick = 0usize;
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_secs_f64(TICK));
                let now = t0.elapsed().as_secs_f64();
                tick = (tick + 1) % TICKS;
                // Under the lock only copies are made; the puts and the
                // files follow after it is released.
                let save_due = every > 0.0 && now - last_save >= every;
                let (stops, statuses, snapshots, forgotten, shared) = {
                    let Ok(mut g) = svc.lock() else { continue };
                    // Once a second: robots silent past --forget-after go.
                    let forgotten = if tick == 0 {
                        g.forget(now)
                    } else {
                        Default::default()
                    };
                    let stops: Vec<_> = g
                        .watchdog(now)
                        .into_iter()
                        .map(|(id, c)| {
                            let f = g.format_of(&id);
                            (id, c, f)
                        })
                        .collect();
                    let statuses: Vec<_> = g
                        .robots
                        .keys()
                        .enumerate()
                        .filter(|(i, _)| i % TICKS == tick)
                        .filter_map(|(_, id)| g.status(id, now))
                        .collect();
                    (
                        stops,
                        statuses,
                        if save_due { g.snapshots() } else { Vec::new() },
                        forgotten,
                        if save_due { g.to_share() } else { Vec::new() },
                    )
                };
                // Ten times a second, outside the frame path and for at most
                // 20 ms, keys first (they are what the frame path needs): a
                // robot's key expressions and publishers, if its second frame
                // did not declare them, and its liveliness token once it has
                // a frame (in a burst of new ids, once it has a second one).
                if tick.is_multiple_of(5) {
                    let spent = Instant::now();
                    let budget = Duration::from_millis(20);
                    let (new, settled): (Vec<String>, Vec<String>) =
                        match (svc.lock(), alive.lock(), links.lock()) {
                            (Ok(g), Ok(a), Ok(l)) => (
                                {
                                    // Robots joining one by one are announced
                                    // at once; a burst of new ids (more than
                                    // 64 waiting) only as each sends a second
                                    // frame: declaring thousands of tokens
                                    // for one-frame ids stalls zenoh.
                                    let fresh: Vec<String> = g
                                        .settled(1)
                                        .filter(|id| !a.contains_key(*id))
                                        .take(65)
                                        .cloned()
                                        .collect();
                                    if fresh.len() <= 64 {
                                        fresh
                                    } else {
                                        g.settled(2)
                                            .filter(|id| !a.contains_key(*id))
                                            .take(200)
                                            .cloned()
                                            .collect()
                                    }
                                },
                                g.settled(2)
                                    .filter(|id| !l.contains_key(*id))
                                    .take(200)
                                    .cloned()
                                    .collect(),
                            ),
                            _ => Default::default(),
                        };
                    for id in settled {
                        if spent.elapsed() > budget {
                            break;
                        }
                        match RobotKeys::declare(&s, &k, &id, own.is_some()) {
                            Ok(r) => drop(links.lock().map(|mut l| l.insert(id, Arc::new(r)))),
                            Err(e) => eprintln!("operant-zenoh: declaring {id}'s keys: {e}"),
                        }
                    }
                    for id in new {
                        if spent.elapsed() > budget {
                            break;
                        }
                        match s.liveliness().declare_token(k.key(&id, "alive")).wait() {
                            Ok(t) => drop(alive.lock().map(|mut a| a.insert(id, t))),
                            Err(e) => eprintln!("operant-zenoh: {id}'s liveliness token: {e}"),
                        }
                    }
                }
                let crate::service::Forgotten {
                    ids: mut gone,
                    pending,
                    released,
                } = forgotten;
                if let Ok(mut h) = handed.lock() {
                    gone.append(&mut h);
                }
                if !gone.is_empty()
                    && let (Ok(mut l), Ok(mut a)) = (links.lock(), alive.lock())
                {
                    // Their tokens, key expressions and publishers go too.
                    for id in &gone {
                        l.remove(id);
                        a.remove(id);
                    }
                }
                if !pending.is_empty() {
                    let (done, r) = save_snapshots(&pending, Duration::from_secs(1));
                    if let Err(e) = r {
                        eprintln!("operant-zenoh: saving forgotten states: {e}");
                    }
                    if let Ok(mut g) = svc.lock() {
                        g.written(&done);
                    }
                }
                for (id, c, f) in stops {
                    put_as(&s, &k.key(&id, "cmd"), &c, f);
                }
                for st in statuses {
                    let publisher = links.lock().ok().and_then(|l| l.get(&st.robot).cloned());
                    match (publisher, serde_json::to_vec(&st)) {
                        (Some(r), Ok(bytes)) => drop(r.status.put(bytes).wait()),
                        _ => put(&s, &k.key(&st.robot, "status"), &st),
                    }
                }
                // Shared states after the stops and statuses: a put that
                // waits on a congested link holds back only the bulk.
                if let Some(own) = &own {
                    let declared = |r: &str, b| put_snapshot(&links, r, b);
                    crate::share::put(&s, &k, own, released, declared);
                    crate::share::put(&s, &k, own, shared, declared);
                }
                if save_due {
                    last_save = now;
                    let (done, r) = save_snapshots(&snapshots, Duration::from_secs(1));
                    if let Err(e) = r {
                        eprintln!("operant-zenoh: saving states: {e}");
                    }
                    if let Ok(mut g) = svc.lock() {
                        g.written(&done);
                    }
                }
            }
        }));
    }
    Ok(Running {
        stop,
        save_budget: Duration::from_secs_f64(save_budget.clamp(0.0, 3600.0)),
        threads,
        service,
        session,
        keys,
        _sense: sense_subscriber,
        _alive: service_token,
        fleet,
    })
}

impl Running {
    /// Stop the workers, save every robot's state, close the session.
    pub fn stop(mut self) -> Result<usize, String> {
        self.halt()
    }

    /// End at once, as kill -9 would: no save, and in a fleet no robot let
    /// go (the other members take them from their last shared states).
    pub fn kill(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        self.fleet = None;
        let _ = self.session.close().wait();
    }

    fn halt(&mut self) -> Result<usize, String> {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        // In a fleet, every robot is let go first (the most recently
        // stepped first, within the save budget), so that its new owner
        // takes it at once and from its latest state.
        if let Some((storage, _)) = &self.fleet {
            let released = self
                .service
                .lock()
                .map(|g| g.release_all())
                .unwrap_or_default();
            let start = Instant::now();
            for state in released {
                if start.elapsed() >= self.save_budget {
                    break;
                }
                crate::share::put(
                    &self.session,
                    &self.keys,
                    &storage.store,
                    vec![state],
                    |_, b| Some(b),
                );
            }
        }
        let (n, left) = self
            .service
            .lock()
            .map_err(|_| "poisoned")?
            .save_all(self.save_budget)?;
        if left > 0 {
            eprintln!(
                "operant-zenoh: {left} states not saved within the {:.1} s save budget (they keep their last save)",
                self.save_budget.as_secs_f64()
            );
        }
        let _ = self.session.close().wait();
        Ok(n)
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if !self.threads.is_empty() {
            let _ = self.halt();
        }
    }
}

/// A stop command for every known robot (used on the way out).
pub fn stop_all(session: &zenoh::Session, keys: &Keys, robots: &[String]) {
    for r in robots {
        put(session, &keys.key(r, "cmd"), &Cmd::stop(0));
    }
}
