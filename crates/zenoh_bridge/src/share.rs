//! The fleet over zenoh: each member's liveliness token
//! (`<prefix>/@fleet/<id>`), the robots' shared states put and got on
//! `<prefix>/<robot>/snapshot`, and the storage that answers the gets (in
//! every member, and in `operant-zenoh store`, a router that holds one).

use crate::service::Service;
use crate::store::Store;
use operant_zenoh_wire::Keys;
use operant_zenoh_wire::messages::SharedState;
use std::sync::{Arc, Mutex};
use std::time::Duration;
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
            if let Some((_, state)) = ok {
                on_put(&state);
                if let Ok(mut g) = st.lock() {
                    g.insert(state);
                }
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
/// storage holds its own puts whatever zenoh's local delivery does). A
/// periodic save goes on the robot's declared `snapshot` publisher where
/// `declared` has one (a put on an undeclared key is matched against every
/// resource, by this session and by every router on the way), which drops
/// it on a congested link; a released state (a hand-off) goes on its key
/// and waits for the link (congestion control Block): see
/// [`declare_snapshot`].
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
        let released = state.released;
        if let Ok(mut g) = own.lock() {
            g.insert(state);
        }
        let bytes = if released {
            Some(bytes)
        } else {
            declared(&robot, bytes)
        };
        if let Some(bytes) = bytes {
            let _ = s
                .put(keys.key(&robot, "snapshot"), bytes)
                .encoding(Encoding::APPLICATION_JSON)
                .congestion_control(CongestionControl::Block)
                .wait();
        }
    }
}

/// A robot's declared `snapshot` publisher, as [`put`] wants it: for the
/// periodic saves, with congestion control Drop. A save the next one
/// repeats is not worth blocking for: a router forwarding a Block sample to
/// a member whose link is stalled (a pulled cable, until the lease ends)
/// waits, and holds back everything else the sender sends through it. At
/// 300 robots across namespaces that stalled the member left answering
/// them all for longer than the test's 15 s.
pub fn declare_snapshot(
    s: &zenoh::Session,
    keys: &Keys,
    robot: &str,
) -> zenoh::Result<zenoh::pubsub::Publisher<'static>> {
    s.declare_publisher(keys.key(robot, "snapshot"))
        .encoding(Encoding::APPLICATION_JSON)
        .congestion_control(CongestionControl::Drop)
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

/// A member's declarations: its token and its watch on the others'.
pub struct Membership {
    _token: zenoh::liveliness::LivelinessToken,
    _watch: zenoh::pubsub::Subscriber<()>,
}

/// Join the fleet as `svc`'s member: learn the members already there (a
/// liveliness get, before this service answers any robot, so that it never
/// takes a robot that a member it has not heard of yet still answers),
/// declare this member's token, and follow the members from then on. When a
/// member comes or goes, the robots this service no longer owns are let go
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
    let (session, k) = (s.clone(), keys.clone());
    let watch = s
        .liveliness()
        .declare_subscriber(keys.fleet_members())
        .history(true)
        .callback(move |sample| {
            let Some(id) = k.member_of(sample.key_expr().as_str()) else {
                return;
            };
            let alive = sample.kind() == SampleKind::Put;
            let released = match svc.lock() {
                Ok(mut g) => g.member(id, alive),
                Err(_) => return,
            };
            if !released.is_empty() {
                let ids: Vec<String> = released.iter().map(|r| r.robot.clone()).collect();
                put(&session, &k, &own, released, |_, b| Some(b));
                dropped(&ids);
            }
        })
        .wait()
        .map_err(|e| format!("watching the fleet's members: {e}"))?;
    Ok(Membership {
        _token: token,
        _watch: watch,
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
    let mut c = operant_zenoh_wire::zenoh_config(o)?;
    c.insert_json5("mode", "\"router\"")
        .map_err(|e| e.to_string())?;
    let session = zenoh::open(c).wait().map_err(|e| format!("zenoh: {e}"))?;
    let storage = storage(&session, &Keys::new(&o.prefix), |_| {})?;
    Ok(StoreRouter {
        storage,
        _session: session,
    })
}
