//! The fleet over zenoh: each member's liveliness token
//! (`<prefix>/@fleet/<id>`), the robots' shared states put and got on
//! `<prefix>/<robot>/snapshot`, and the storage that answers the gets (in
//! every member, and in `operant-zenoh store`, a router that holds one).

use crate::departures::Departures;
use crate::service::Service;
use crate::store::Store;
use operant_zenoh_wire::Keys;
use operant_zenoh_wire::messages::SharedState;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::key_expr::KeyExpr;
use zenoh::qos::CongestionControl;
use zenoh::query::ConsolidationMode;
use zenoh::sample::SampleKind;

/// How long a get of a robot's shared state waits for the storages.
const FETCH_TIMEOUT: Duration = Duration::from_secs(1);

/// A storage's declarations: while they live, it keeps the newest shared
/// state of every robot and answers gets for them.
pub struct Storage {
    /// The states held.
    pub store: Arc<Mutex<Store>>,
    _sub: zenoh::pubsub::Subscriber<()>,
    _queryable: zenoh::query::Queryable<()>,
}

/// Hold the shared states put under `keys` and answer gets for them;
/// `on_put` sees each state put by anyone (a service drops stale copies).
pub fn storage(
    s: &zenoh::Session,
    keys: &Keys,
    on_put: impl Fn(&SharedState) + Send + Sync + 'static,
) -> Result<Storage, String> {
    let store: Arc<Mutex<Store>> = Arc::default();
    let all = keys.all("snapshot");
    let (st, k) = (store.clone(), keys.clone());
    let sub = s
        .declare_subscriber(all.clone())
        .callback(move |sample| {
            let ok = k
                .robot_of(sample.key_expr().as_str(), "snapshot")
                .zip(decode(&sample.payload().to_bytes()))
                .filter(|(robot, state)| state.robot == *robot);
            // Held before the service hears of it: a maker that checks this
            // storage under the service's lock sees every state `on_put`
            // has not yet weighed (net.rs, `make_and_answer`).
            if let Some((_, state)) = ok {
                if let Ok(mut g) = st.lock() {
                    g.insert(state.clone());
                }
                on_put(&state);
            }
        })
        .wait()
        .map_err(|e| format!("declaring the snapshot storage: {e}"))?;
    let (st, k) = (store.clone(), keys.clone());
    let queryable = s
        .declare_queryable(all)
        .callback(move |query| {
            // Copies under the lock, replies after it. A get of one robot
            // (what members send) is a lookup; only wildcards scan.
            let one = k.robot_of(query.key_expr().as_str(), "snapshot");
            let replies: Vec<(String, Vec<u8>)> = match (st.lock(), one) {
                (Ok(g), Some(robot)) => g
                    .get(robot)
                    .and_then(|state| {
                        Some((k.key(robot, "snapshot"), serde_json::to_vec(state).ok()?))
                    })
                    .into_iter()
                    .collect(),
                (Ok(g), None) => g
                    .all()
                    .filter_map(|state| {
                        let key = k.key(&state.robot, "snapshot");
                        let ke = KeyExpr::try_from(key.as_str()).ok()?;
                        query.key_expr().intersects(&ke).then_some(())?;
                        Some((key, serde_json::to_vec(state).ok()?))
                    })
                    .collect(),
                (Err(_), _) => Vec::new(),
            };
            for (key, bytes) in replies {
                let _ = query
                    .reply(key, bytes)
                    .encoding(Encoding::APPLICATION_JSON)
                    .wait();
            }
        })
        .wait()
        .map_err(|e| format!("declaring the snapshot queryable: {e}"))?;
    Ok(Storage {
        store,
        _sub: sub,
        _queryable: queryable,
    })
}

fn decode(bytes: &[u8]) -> Option<SharedState> {
    serde_json::from_slice(bytes).ok()
}

/// Put `states` for the storages (each into `own` first, so this member's
/// storage holds its own puts whatever zenoh's local delivery does), on the
/// robot's declared `snapshot` publisher where `declared` has one (a put on
/// an undeclared key is matched against every resource, by this session
/// and by every router on the way), else on its key; both wait for the
/// link (congestion control Block): see [`declare_snapshot`].
pub fn put(
    s: &zenoh::Session,
    keys: &Keys,
    own: &Mutex<Store>,
    states: Vec<SharedState>,
    declared: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>,
) {
    for state in states {
        let Ok(bytes) = serde_json::to_vec(&state) else {
            continue;
        };
        let robot = state.robot.clone();
        if let Ok(mut g) = own.lock() {
            g.insert(state);
        }
        if let Some(bytes) = declared(&robot, bytes) {
            let _ = s
                .put(keys.key(&robot, "snapshot"), bytes)
                .encoding(Encoding::APPLICATION_JSON)
                .congestion_control(CongestionControl::Block)
                .wait();
        }
    }
}

/// A robot's declared `snapshot` publisher, as [`put`] wants it, with
/// congestion control Block: a new owner restores the last save, so a save
/// dropped on a congested link would leave it older than `--save-every`
/// (with Drop, 2 runs of 6 at 300 robots across namespaces restored a state
/// 17 frames old). The price: a router forwarding a Block sample to a
/// member whose link is stalled (a pulled cable, until the lease ends, or
/// zenoh's `congestion_control/block/wait_before_close`, 5 s) waits, and
/// holds back what the sender sends through it meanwhile.
pub fn declare_snapshot(
    s: &zenoh::Session,
    keys: &Keys,
    robot: &str,
) -> zenoh::Result<zenoh::pubsub::Publisher<'static>> {
    s.declare_publisher(keys.key(robot, "snapshot"))
        .encoding(Encoding::APPLICATION_JSON)
        .congestion_control(CongestionControl::Block)
        .wait()
}

/// The newest state the storages hold for each of `robots` (every storage's
/// copy, [`SharedState::newest`]; None if none holds one or none answered).
/// Every get is sent before any reply is awaited, so a batch costs one round
/// trip, not one per robot (the robots a member takes over on a death, or a
/// fleet's first frames). One answer per robot, in order.
pub fn fetch_many(s: &zenoh::Session, keys: &Keys, robots: &[&str]) -> Vec<Option<SharedState>> {
    let (tx, replies) = std::sync::mpsc::channel();
    for (i, robot) in robots.iter().enumerate() {
        let tx = tx.clone();
        // A get that cannot be sent has no replies: its robot gets None.
        let _ = s
            .get(keys.key(robot, "snapshot"))
            .consolidation(ConsolidationMode::None)
            .timeout(FETCH_TIMEOUT)
            .callback(move |r| drop(tx.send((i, r))))
            .wait();
    }
    drop(tx);
    let mut copies: Vec<Vec<SharedState>> = robots.iter().map(|_| Vec::new()).collect();
    // Until every query ends (zenoh drops each callback, and with it its `tx`).
    while let Ok((i, r)) = replies.recv() {
        if let Ok(sample) = r.result()
            && let Some(state) = decode(&sample.payload().to_bytes())
            && state.robot == robots[i]
        {
            copies[i].push(state);
        }
    }
    copies.into_iter().map(SharedState::newest).collect()
}

/// A member's declarations: its token, its watch on the others' and on its
/// own links to routers, and the thread that counts departures
/// ([`Departures`]).
pub struct Membership {
    _token: zenoh::liveliness::LivelinessToken,
    _watch: zenoh::pubsub::Subscriber<()>,
    _links: zenoh::session::TransportEventsListener<()>,
    stop: Arc<AtomicBool>,
    counter: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Membership {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.counter.take() {
            let _ = t.join();
        }
    }
}

/// How often pending departures are looked at.
const DEPARTURES_EVERY: Duration = Duration::from_millis(50);

/// Join the fleet as `svc`'s member: learn the members already there (a
/// liveliness get, before this service answers any robot, so that it never
/// takes a robot that a member it has not heard of yet still answers),
/// declare this member's token, and follow the members from then on. A
/// member that comes counts at once; one whose token goes counts once
/// [`Departures`] says it left (not when this member lost its router). When
/// the members change, the robots this service no longer owns are let go
/// (their states put, released) and `dropped` gets their ids.
pub fn join(
    s: &zenoh::Session,
    keys: &Keys,
    svc: Arc<Mutex<Service>>,
    own: Arc<Mutex<Store>>,
    dropped: impl Fn(&[String]) + Send + Sync + 'static,
) -> Result<Membership, String> {
    let me = svc
        .lock()
        .ok()
        .and_then(|g| g.fleet().map(|f| f.me().to_string()))
        .ok_or("not a fleet service")?;
    // Replies into an unbounded channel: those zenoh already knows are sent
    // during the get itself, and a bounded one (its default holds 256)
    // full of them would block the get on its own caller.
    let (tx, replies) = std::sync::mpsc::channel();
    s.liveliness()
        .get(keys.fleet_members())
        .timeout(FETCH_TIMEOUT)
        .callback(move |r| drop(tx.send(r)))
        .wait()
        .map_err(|e| format!("asking for the fleet's members: {e}"))?;
    while let Ok(r) = replies.recv() {
        if let Ok(sample) = r.result()
            && let Some(id) = keys.member_of(sample.key_expr().as_str())
        {
            if id == me {
                return Err(format!(
                    "another live service already has the fleet id {me:?}"
                ));
            }
            if let Ok(mut g) = svc.lock() {
                g.member(id, true);
            }
        }
    }
    let token = s
        .liveliness()
        .declare_token(keys.fleet_member(&me))
        .wait()
        .map_err(|e| format!("declaring the fleet token: {e}"))?;
    // What a change of members releases: put, and handed to `dropped`.
    let release = {
        let (session, k) = (s.clone(), keys.clone());
        Arc::new(move |released: Vec<SharedState>| {
            if !released.is_empty() {
                let ids: Vec<String> = released.iter().map(|r| r.robot.clone()).collect();
                put(&session, &k, &own, released, |_, b| Some(b));
                dropped(&ids);
            }
        })
    };
    let routers = s.info().routers_zid().wait().count();
    let departures = Arc::new(Mutex::new(Departures::new(routers)));
    let links = {
        let d = departures.clone();
        s.info()
            .transport_events_listener()
            .callback(move |e| {
                if e.transport().whatami() == zenoh::config::WhatAmI::Router
                    && let Ok(mut d) = d.lock()
                {
                    d.link(e.kind() == SampleKind::Put, Instant::now());
                }
            })
            .wait()
            .map_err(|e| format!("watching this member's links: {e}"))?
    };
    let watch = {
        let (k, svc, d, release, me) = (
            keys.clone(),
            svc.clone(),
            departures.clone(),
            release.clone(),
            me.clone(),
        );
        s.liveliness()
            .declare_subscriber(keys.fleet_members())
            .history(true)
            .callback(move |sample| {
                let Some(id) = k.member_of(sample.key_expr().as_str()) else {
                    return;
                };
                if sample.kind() == SampleKind::Delete {
                    // Its own token goes with its router link: not news.
                    if id != me {
                        eprintln!("operant-zenoh: fleet member {id}'s token went");
                    }
                    if let Ok(mut d) = d.lock() {
                        d.gone(id, Instant::now());
                    }
                    return;
                }
                if let Ok(mut d) = d.lock() {
                    d.back(id);
                }
                if let Ok(released) = svc.lock().map(|mut g| {
                    if g.fleet().is_some_and(|f| !f.is_live(id)) {
                        eprintln!("operant-zenoh: fleet member {id} joined");
                    }
                    g.member(id, true)
                }) {
                    release(released);
                }
            })
            .wait()
            .map_err(|e| format!("watching the fleet's members: {e}"))?
    };
    let stop = Arc::new(AtomicBool::new(false));
    let counter = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(DEPARTURES_EVERY);
                let due = departures
                    .lock()
                    .map(|mut d| d.due(Instant::now()))
                    .unwrap_or_default();
                for id in due {
                    eprintln!(
                        "operant-zenoh: fleet member {id} left: its robots are dealt out again"
                    );
                    if let Ok(released) = svc.lock().map(|mut g| g.member(&id, false)) {
                        release(released);
                    }
                }
            }
        })
    };
    Ok(Membership {
        _token: token,
        _watch: watch,
        _links: links,
        stop,
        counter: Some(counter),
    })
}

/// A router holding a storage (`operant-zenoh store`).
pub struct StoreRouter {
    /// Its storage.
    pub storage: Storage,
    _session: zenoh::Session,
}

/// Open a zenoh session in router mode with `o`'s endpoints and hold the
/// fleet's shared states in it, as a zenohd router with a storage would.
pub fn serve_store(o: &operant_zenoh_wire::Options) -> Result<StoreRouter, String> {
    let c = router_config(o)?;
    let session = zenoh::open(c).wait().map_err(|e| format!("zenoh: {e}"))?;
    let storage = storage(&session, &Keys::new(&o.prefix), |_| {})?;
    Ok(StoreRouter {
        storage,
        _session: session,
    })
}

/// How long, when no configuration file decides, a router waits for a
/// stalled link before zenoh closes that session (its
/// `wait_before_close`, 5 s by default, longer than a short lease): a
/// router forwarding shared states (congestion control Block) to a member
/// cut off holds back everything it routes while it waits.
pub const ROUTER_BLOCK_WAIT: Duration = Duration::from_secs(1);

/// A router's zenoh configuration for `o` (`operant-zenoh store`, either
/// kind): [`operant_zenoh_wire::zenoh_config`], router mode, and without a
/// configuration file [`ROUTER_BLOCK_WAIT`].
pub fn router_config(o: &operant_zenoh_wire::Options) -> Result<zenoh::Config, String> {
    let mut c = operant_zenoh_wire::zenoh_config(o)?;
    c.insert_json5("mode", "\"router\"")
        .map_err(|e| e.to_string())?;
    if o.config_file.is_none() {
        c.insert_json5(
            "transport/link/tx/queue/congestion_control/block/wait_before_close",
            &ROUTER_BLOCK_WAIT.as_micros().to_string(),
        )
        .map_err(|e| e.to_string())?;
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block_wait(c: &zenoh::Config) -> String {
        c.get_json("transport/link/tx/queue/congestion_control/block/wait_before_close")
            .unwrap()
    }

    #[test]
    fn a_router_waits_a_second_for_a_stalled_link_unless_a_file_decides() {
        let ours = router_config(&operant_zenoh_wire::Options::default()).unwrap();
        assert_eq!(block_wait(&ours), "1000000");
        assert_eq!(ours.get_json("mode").unwrap(), "\"router\"");
        // A member's session keeps zenoh's own.
        let member = operant_zenoh_wire::zenoh_config(&Default::default()).unwrap();
        assert_eq!(block_wait(&member), "5000000");
        let dir = std::env::temp_dir().join(format!("operant-block-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("r.json5");
        std::fs::write(&file, "{ mode: \"router\" }").unwrap();
        let theirs = router_config(&operant_zenoh_wire::Options {
            config_file: Some(file),
            ..Default::default()
        })
        .unwrap();
        assert_eq!(block_wait(&theirs), "5000000");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
