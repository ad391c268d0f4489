//! A ROS 2 node on zenoh without ROS: a session configured as rmw_zenoh's
//! (peer mode, connect to the router at `tcp/localhost:7447`, gossip
//! scouting, no multicast), the node's and every endpoint's liveliness
//! tokens, publishers that attach rmw_zenoh's attachment, and subscribers
//! that hand samples to a channel. Both `ros2-link` and `simulate` use it.

use crate::keys::{self, Attachment, Kind, Mapping, Node};
use crate::robot::{Incoming, Wire};
use operant_link::{LinkError, WireCounters};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use zenoh::Wait;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};

/// Where the session goes.
#[derive(Debug, Clone)]
pub struct NetOptions {
    /// Endpoints to connect to (rmw_zenoh's router by default).
    pub connect: Vec<String>,
    /// Endpoints to listen on (peers connect to each other on them).
    pub listen: Vec<String>,
    /// A zenoh JSON5 configuration file (rmw_zenoh's `ZENOH_SESSION_CONFIG_URI`).
    pub config: Option<PathBuf>,
    /// Run as the zenoh router (rmw_zenohd) instead of a peer.
    pub router: bool,
}

impl Default for NetOptions {
    fn default() -> Self {
        Self {
            connect: vec!["tcp/localhost:7447".into()],
            listen: vec!["tcp/localhost:0".into()],
            config: None,
            router: false,
        }
    }
}

/// The zenoh configuration of `o`.
pub fn config(o: &NetOptions) -> Result<zenoh::Config, String> {
    let mut c = match &o.config {
        Some(f) => zenoh::Config::from_file(f).map_err(|e| format!("{}: {e}", f.display()))?,
        None => zenoh::Config::default(),
    };
    let set = |c: &mut zenoh::Config, k: &str, v: &str| {
        c.insert_json5(k, v)
            .map_err(|e| format!("zenoh config {k}: {e}"))
    };
    let json = |v: &[String]| serde_json::to_string(v).unwrap_or_default();
    if o.config.is_none() {
        set(
            &mut c,
            "mode",
            if o.router { "\"router\"" } else { "\"peer\"" },
        )?;
        set(&mut c, "scouting/multicast/enabled", "false")?;
        set(&mut c, "scouting/gossip/enabled", "true")?;
        // As rmw_zenoh: open returns once the router's declarations are in,
        // so a first publication reaches the subscribers already there.
        set(&mut c, "open/return_conditions/declares", "true")?;
        set(&mut c, "timestamping/enabled", "true")?;
    }
    if !o.connect.is_empty() && !o.router {
        set(&mut c, "connect/endpoints", &json(&o.connect))?;
    }
    if !o.listen.is_empty() {
        set(&mut c, "listen/endpoints", &json(&o.listen))?;
    }
    Ok(c)
}

/// Nanoseconds since the epoch (a message's source timestamp).
pub fn now_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as i64)
}

/// A ROS 2 node: a zenoh session and its graph tokens.
pub struct Ros2Node {
    session: zenoh::Session,
    mapping: Mapping,
    node: Node,
    tokens: Vec<LivelinessToken>,
    next_id: u64,
    had_router: bool,
    no_router_since: Option<Instant>,
    checked: Instant,
    /// Seconds without a router (once there was one) before the network is lost.
    pub router_timeout: f64,
}

/// A publisher with rmw_zenoh's attachment (when the mapping has them).
pub struct Ros2Publisher {
    publisher: Publisher<'static>,
    attach: bool,
    gid: [u8; 16],
    sequence: i64,
    /// Bytes put.
    pub bytes: u64,
}

impl Ros2Publisher {
    /// Put one CDR message.
    pub fn put(&mut self, cdr: &[u8]) -> Result<(), String> {
        self.sequence += 1;
        self.bytes += cdr.len() as u64;
        let b = self.publisher.put(cdr.to_vec());
        let b = if self.attach {
            let a = Attachment {
                sequence: self.sequence,
                timestamp_ns: now_ns(),
                gid: self.gid,
            };
            b.attachment(a.encode().to_vec())
        } else {
            b
        };
        b.wait()
            .map_err(|e| format!("{}: {e}", self.publisher.key_expr()))
    }
}

impl Ros2Node {
    /// Open the session and declare the node `namespace/name`.
    pub fn open(
        o: &NetOptions,
        mapping: Mapping,
        namespace: &str,
        name: &str,
    ) -> Result<Self, String> {
        if name.is_empty() || name.contains(['/', '*', '$', '?', '#', ' ']) {
            return Err(format!("{name:?}: not a ROS 2 node name"));
        }
        let session = zenoh::open(config(o)?)
            .wait()
            .map_err(|e| format!("zenoh: {e}"))?;
        let domain = match &mapping {
            Mapping::RmwZenoh { domain, .. } => *domain,
            Mapping::Bridge { .. } => 0,
        };
        let namespace = match namespace.trim_matches('/') {
            "" => "/".to_string(),
            ns => format!("/{ns}"),
        };
        let node = Node {
            domain,
            zid: session.zid().to_string(),
            id: 0,
            namespace,
            name: name.to_string(),
        };
        let mut n = Self {
            session,
            mapping,
            node,
            tokens: Vec::new(),
            next_id: 1,
            had_router: false,
            no_router_since: None,
            checked: Instant::now(),
            router_timeout: 1.0,
        };
        if n.mapping.attachments() {
            let t = n.node.token();
            n.declare_token(&t)?;
        }
        Ok(n)
    }

    fn declare_token(&mut self, key: &str) -> Result<(), String> {
        let t = self
            .session
            .liveliness()
            .declare_token(key.to_string())
            .wait()
            .map_err(|e| format!("{key}: {e}"))?;
        self.tokens.push(t);
        Ok(())
    }

    /// The endpoint's token (rmw_zenoh only) and its GID.
    fn endpoint(
        &mut self,
        kind: Kind,
        topic: &str,
        ty: &str,
        qos: &str,
    ) -> Result<[u8; 16], String> {
        let id = self.next_id;
        self.next_id += 1;
        if !self.mapping.attachments() {
            return Ok([0; 16]);
        }
        let hash = self.mapping.distro().type_hash(ty)?;
        let token = self.node.endpoint_token(id, kind, topic, ty, &hash, qos)?;
        self.declare_token(&token)?;
        Ok(keys::gid(&token))
    }

    /// A publisher of `ty` on `topic`.
    pub fn publisher(&mut self, topic: &str, ty: &str, qos: &str) -> Result<Ros2Publisher, String> {
        let key = self.mapping.topic_key(topic, ty)?;
        let gid = self.endpoint(Kind::Publisher, topic, ty, qos)?;
        let publisher = self
            .session
            .declare_publisher(key.clone())
            .wait()
            .map_err(|e| format!("{key}: {e}"))?;
        Ok(Ros2Publisher {
            publisher,
            attach: self.mapping.attachments(),
            gid,
            sequence: 0,
            bytes: 0,
        })
    }

    /// Subscribe to `topic` (any type hash: a robot of another
    /// distribution still arrives, and a layout it changed fails to decode
    /// and is counted); samples go to `tx` as subscription `index`. A
    /// present but malformed attachment drops the sample and counts it in `bad`.
    pub fn subscribe(
        &mut self,
        topic: &str,
        ty: &str,
        qos: &str,
        index: usize,
        tx: Sender<Incoming>,
        bad: Arc<AtomicU64>,
    ) -> Result<Subscriber<()>, String> {
        let key = self.mapping.subscription_key(topic, ty)?;
        self.endpoint(Kind::Subscription, topic, ty, qos)?;
        self.session
            .declare_subscriber(key.clone())
            .callback(move |s| {
                let attachment = match s.attachment().map(|a| Attachment::decode(&a.to_bytes())) {
                    None => None,
                    Some(Ok(a)) => Some(a),
                    Some(Err(_)) => {
                        bad.fetch_add(1, Ordering::Relaxed);
                        return;
                    }
                };
                let _ = tx.send(Incoming {
                    topic: index,
                    payload: s.payload().to_bytes().into_owned(),
                    attachment,
                });
            })
            .wait()
            .map_err(|e| format!("{key}: {e}"))
    }

    /// An error once the router this session had has been gone for
    /// `router_timeout` (checked at most every 100 ms).
    pub fn check_router(&mut self) -> Result<(), String> {
        if self.checked.elapsed() < Duration::from_millis(100) {
            return Ok(());
        }
        self.checked = Instant::now();
        let routers = self
            .session
            .info()
            .routers_zid()
            .wait()
            .filter(|z| *z != self.session.zid())
            .count();
        if routers > 0 {
            self.had_router = true;
            self.no_router_since = None;
        } else if self.had_router {
            let since = *self.no_router_since.get_or_insert_with(Instant::now);
            if since.elapsed().as_secs_f64() >= self.router_timeout {
                return Err(format!(
                    "lost the zenoh router (none for {:.1} s)",
                    self.router_timeout
                ));
            }
        }
        Ok(())
    }

    /// Undeclare the tokens and close the session (what was put is sent first).
    pub fn close(&mut self) {
        for t in self.tokens.drain(..) {
            let _ = t.undeclare().wait();
        }
        let _ = self.session.close().wait();
    }
}

/// The link's topics on zenoh: one publisher (`cmd_vel`), the sensor subscriptions.
pub struct ZenohWire {
    node: Ros2Node,
    cmd: Ros2Publisher,
    _subs: Vec<Subscriber<()>>,
    rx: Receiver<Incoming>,
    bad: Arc<AtomicU64>,
    bytes_in: u64,
    closed: bool,
}

impl ZenohWire {
    /// Subscribe to `topics` and publish on `cmd_vel`.
    pub fn open(
        mut node: Ros2Node,
        cmd_vel: &str,
        topics: &[(String, &'static str)],
    ) -> Result<Self, String> {
        let (tx, rx) = std::sync::mpsc::channel();
        let bad = Arc::new(AtomicU64::new(0));
        let mut subs = Vec::new();
        for (i, (t, ty)) in topics.iter().enumerate() {
            subs.push(node.subscribe(
                t,
                ty,
                keys::QOS_SENSOR_DATA,
                i,
                tx.clone(),
                Arc::clone(&bad),
            )?);
        }
        let cmd = node.publisher(
            cmd_vel,
            <crate::msgs::Twist as crate::msgs::Message>::TYPE,
            keys::QOS_DEFAULT,
        )?;
        Ok(Self {
            node,
            cmd,
            _subs: subs,
            rx,
            bad,
            bytes_in: 0,
            closed: false,
        })
    }
}

impl Wire for ZenohWire {
    fn recv(&mut self, timeout: Duration) -> Result<Option<Incoming>, LinkError> {
        let m = if timeout.is_zero() {
            self.rx.try_recv().ok()
        } else {
            match self.rx.recv_timeout(timeout) {
                Ok(m) => Some(m),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(LinkError::Closed("the zenoh session closed".into()));
                }
            }
        };
        if let Some(m) = &m {
            self.bytes_in += m.payload.len() as u64;
        }
        Ok(m)
    }

    fn publish_cmd(&mut self, cdr: &[u8]) -> Result<(), LinkError> {
        if self.closed {
            return Err(LinkError::Closed("the zenoh session closed".into()));
        }
        self.cmd.put(cdr).map_err(LinkError::Remote)
    }

    fn check(&mut self) -> Result<(), LinkError> {
        self.node.check_router().map_err(LinkError::Remote)
    }

    fn counters(&self) -> WireCounters {
        WireCounters {
            bytes_out: self.cmd.bytes,
            bytes_in: self.bytes_in,
            garbage: self.bad.load(Ordering::Relaxed),
            retries: 0,
        }
    }

    fn close(&mut self) {
        if !self.closed {
            self.closed = true;
            self.node.close();
        }
    }
}

impl Drop for ZenohWire {
    fn drop(&mut self) {
        self.close();
    }
}
