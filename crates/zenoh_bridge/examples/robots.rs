//! The robot generator of the fleet test across network namespaces:
//! `robots ENDPOINT... --robots N`, a zenoh client whose N robots `bot0..`
//! each send a JSON frame at 20 Hz on a declared `sense` publisher and
//! subscribe to their own `cmd`, as a robot's link does. It records every
//! command heard by (robot, seq) and each robot's latest `status`, and
//! answers the test's calls, one JSON line each on stdin
//! (`{"call": NAME, "args": [...]}`), with one JSON line on stdout
//! (`{"ok": ...}` or `{"error": ...}`). Times in calls and answers are
//! CLOCK_MONOTONIC seconds, Python's `time.monotonic()` in the test.
//!
//! It replaced the same generator in Python (`fleet_common.Robots`, still
//! the robots of the fleet tests on loopback): at 300 robots that one took
//! 55-70% of a core of the two the whole fleet shares.

use serde_json::{Value, json};
use std::collections::HashMap;
use std::io::{BufRead, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::Wait;
use zenoh::bytes::Encoding;

const HZ: f64 = 20.0;

/// CLOCK_MONOTONIC in seconds: the clock of `time.monotonic()` in the test,
/// shared by every process on the machine (namespaces included).
fn monotonic() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec for the call to write.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// What the robots heard.
#[derive(Default)]
struct Heard {
    /// Times each (robot, seq) was answered.
    answers: HashMap<(usize, u64), u32>,
    /// Per robot: answers heard (watchdog stops aside).
    count: Vec<u64>,
    /// Per robot: when its last answer came.
    last: Vec<f64>,
    /// Per robot: the highest seq answered.
    last_seq: Vec<u64>,
    /// Per robot: its latest status, and its answers heard when it came.
    status: Vec<Option<(Value, u64)>>,
    /// Watchdog stops heard.
    stops: u64,
}

/// A zero command (hunger 0, wheels 0), as the service's watchdog stop is
/// (`Cmd::stop`, with the last frame's seq). A new controller's first
/// answers can be zero too, so a stop is a zero command whose seq was
/// already answered (a frame answered twice, zero both times, by two
/// services would count as a stop).
fn is_zero(cmd: &Value) -> bool {
    let zero = |k: &str| cmd.get(k).and_then(Value::as_f64) == Some(0.0);
    zero("hunger") && zero("wheel_left") && zero("wheel_right")
}

/// One robot's frame `seq`: the same proximity, light and collision pattern
/// as `fleet_common.Robots`.
fn frame(seq: u64, i: usize) -> Vec<u8> {
    let phase = (seq + i as u64) % 40;
    let mut proximity = vec![0.0; 8];
    if phase < 3 {
        proximity[0] = 900.0;
    }
    json!({"seq": seq, "proximity": proximity, "light": vec![500.0; 8], "collision": phase == 0})
        .to_string()
        .into_bytes()
}

struct Generator {
    /// When frame 1 went out (CLOCK_MONOTONIC s).
    t0: f64,
    names: Vec<String>,
    index: HashMap<String, usize>,
    heard: Arc<Mutex<Heard>>,
    late: Arc<AtomicU64>,
}

impl Generator {
    /// The ids in `v` (a JSON list of robot names).
    fn ids(&self, v: &Value) -> Result<Vec<usize>, String> {
        v.as_array()
            .ok_or("a list of robots")?
            .iter()
            .map(|r| {
                r.as_str()
                    .and_then(|r| self.index.get(r).copied())
                    .ok_or_else(|| format!("no robot {r}"))
            })
            .collect()
    }

    /// Every robot's latest status names its expected owner (`expected`:
    /// robot to service), stepped a frame of it less than `fresh` s before,
    /// and every robot was answered after `since`.
    fn statuses_name(&self, expected: &Value, since: f64, fresh: f64) -> bool {
        let h = self.heard.lock().unwrap_or_else(|e| e.into_inner());
        self.names.iter().enumerate().all(|(i, r)| {
            h.last[i] > since
                && h.status[i].as_ref().is_some_and(|(st, _)| {
                    st.get("service") == expected.get(r)
                        && st
                            .get("last_frame_age")
                            .and_then(Value::as_f64)
                            .is_some_and(|a| a < fresh)
                })
        })
    }

    /// Why `statuses_name` is false (the counts of `fleet_common.Robots`'s
    /// `owner_report`).
    fn owner_report(&self, expected: &Value, since: f64, fresh: f64) -> Value {
        let h = self.heard.lock().unwrap_or_else(|e| e.into_inner());
        let (mut no_status, mut other, mut stale, mut unanswered) = (0, 0, 0, 0);
        let mut not_naming = std::collections::BTreeSet::new();
        let mut named: HashMap<String, u64> = HashMap::new();
        for (i, r) in self.names.iter().enumerate() {
            unanswered += usize::from(h.last[i] <= since);
            let Some((st, _)) = &h.status[i] else {
                no_status += 1;
                continue;
            };
            let svc = st.get("service").cloned().unwrap_or(Value::Null);
            *named
                .entry(svc.as_str().unwrap_or("none").into())
                .or_default() += 1;
            if Some(&svc) != expected.get(r) {
                other += 1;
                let want = expected.get(r).and_then(Value::as_str).unwrap_or("none");
                not_naming.insert(want.to_string());
            }
            let age = st.get("last_frame_age").and_then(Value::as_f64);
            stale += usize::from(age.is_none_or(|a| a >= fresh));
        }
        json!({
            "no_status": no_status,
            "other_owner": other,
            "owners_not_naming_themselves": not_naming,
            "stale": stale,
            "unanswered": unanswered,
            "named": named,
            "ticks_late": self.late.load(Ordering::Relaxed),
        })
    }

    fn statuses(&self) -> Value {
        let h = self.heard.lock().unwrap_or_else(|e| e.into_inner());
        let m: serde_json::Map<String, Value> = self
            .names
            .iter()
            .zip(&h.status)
            .filter_map(|(r, s)| s.as_ref().map(|(st, n)| (r.clone(), json!([st, n]))))
            .collect();
        Value::Object(m)
    }

    fn call(&self, name: &str, a: &[Value]) -> Result<Value, String> {
        let num = |k: usize| {
            a.get(k)
                .and_then(Value::as_f64)
                .ok_or(format!("{name}: argument {k}"))
        };
        let arg = |k: usize| a.get(k).ok_or(format!("{name}: argument {k}"));
        Ok(match name {
            "answered_since" => {
                // A frame sent after t answered, not an answer that came
                // after t (a killed member's, late through the routers).
                // Frame k goes out no earlier than t0 + (k - 1) / HZ.
                let (t, ids) = (num(0)?, self.ids(arg(1)?)?);
                let first = ((t - self.t0) * HZ).floor().max(0.0) as u64 + 2;
                let h = self.heard.lock().unwrap_or_else(|e| e.into_inner());
                json!(ids.iter().all(|&i| h.last_seq[i] >= first))
            }
            "counts" => {
                let h = self.heard.lock().unwrap_or_else(|e| e.into_inner());
                json!(self.names.iter().zip(&h.count).collect::<HashMap<_, _>>())
            }
            "statuses" => self.statuses(),
            "latest_statuses" => {
                std::thread::sleep(Duration::from_millis(1200));
                self.statuses()
            }
            "twice" => {
                let h = self.heard.lock().unwrap_or_else(|e| e.into_inner());
                let mut v: Vec<_> = h.answers.iter().filter(|(_, n)| **n > 1).collect();
                v.sort();
                json!(
                    v.iter()
                        .map(|((i, s), n)| json!([self.names[*i], s, n]))
                        .collect::<Vec<_>>()
                )
            }
            "ticks_late" => json!(self.late.load(Ordering::Relaxed)),
            "watchdog_stops" => json!(self.heard.lock().unwrap_or_else(|e| e.into_inner()).stops),
            "statuses_name" => json!(self.statuses_name(arg(0)?, num(1)?, num(2)?)),
            "owner_report" => self.owner_report(arg(0)?, num(1)?, num(2)?),
            _ => return Err(format!("no call {name:?}")),
        })
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("robots: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args
        .iter()
        .position(|a| a == "--robots")
        .and_then(|k| args.get(k + 1))
        .and_then(|v| v.parse().ok())
        .ok_or("usage: robots ENDPOINT... --robots N")?;
    let endpoints: Vec<&String> = args.iter().filter(|a| a.contains('/')).collect();
    let mut c = zenoh::Config::default();
    for (k, v) in [
        ("mode", "\"client\"".to_string()),
        ("connect/endpoints", json!(endpoints).to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
    ] {
        c.insert_json5(k, &v).map_err(|e| format!("{k}: {e}"))?;
    }
    let s = zenoh::open(c).wait().map_err(|e| format!("zenoh: {e}"))?;
    let names: Vec<String> = (0..n).map(|i| format!("bot{i}")).collect();
    let heard = Arc::new(Mutex::new(Heard {
        count: vec![0; n],
        last: vec![0.0; n],
        last_seq: vec![0; n],
        status: vec![None; n],
        ..Heard::default()
    }));
    let index: HashMap<String, usize> = names.iter().cloned().zip(0..).collect();
    let mut subs = Vec::with_capacity(n + 1);
    let mut pubs = Vec::with_capacity(n);
    for (i, r) in names.iter().enumerate() {
        let h = heard.clone();
        let sub = s
            .declare_subscriber(format!("operant/{r}/cmd"))
            .callback(move |sample| {
                let Ok(cmd) = serde_json::from_slice::<Value>(&sample.payload().to_bytes()) else {
                    return;
                };
                let Some(seq) = cmd.get("seq").and_then(Value::as_u64) else {
                    return;
                };
                let now = monotonic();
                let mut h = h.lock().unwrap_or_else(|e| e.into_inner());
                if is_zero(&cmd) && h.answers.contains_key(&(i, seq)) {
                    // The watchdog's stop repeats the last frame's seq: not an answer.
                    h.stops += 1;
                    return;
                }
                *h.answers.entry((i, seq)).or_default() += 1;
                h.count[i] += 1;
                h.last[i] = now;
                h.last_seq[i] = h.last_seq[i].max(seq);
            })
            .wait()
            .map_err(|e| format!("subscribing to {r}'s cmd: {e}"))?;
        subs.push(sub);
        let ke = s
            .declare_keyexpr(format!("operant/{r}/sense"))
            .wait()
            .map_err(|e| e.to_string())?;
        pubs.push(s.declare_publisher(ke).wait().map_err(|e| e.to_string())?);
    }
    let h = heard.clone();
    let idx = index.clone();
    subs.push(
        s.declare_subscriber("operant/*/status")
            .callback(move |sample| {
                let Ok(st) = serde_json::from_slice::<Value>(&sample.payload().to_bytes()) else {
                    return;
                };
                let Some(&i) = st
                    .get("robot")
                    .and_then(Value::as_str)
                    .and_then(|r| idx.get(r))
                else {
                    return;
                };
                let mut h = h.lock().unwrap_or_else(|e| e.into_inner());
                let n = h.count[i];
                h.status[i] = Some((st, n));
            })
            .wait()
            .map_err(|e| format!("subscribing to statuses: {e}"))?,
    );
    let late = Arc::new(AtomicU64::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let t0 = monotonic();
    let sender = {
        let (late, stop) = (late.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut seq = 0u64;
            while !stop.load(Ordering::Relaxed) {
                seq += 1;
                for (i, p) in pubs.iter().enumerate() {
                    drop(
                        p.put(frame(seq, i))
                            .encoding(Encoding::APPLICATION_JSON)
                            .wait(),
                    );
                }
                let lag = t0 + seq as f64 / HZ - monotonic();
                if lag < 0.0 {
                    late.fetch_add(1, Ordering::Relaxed);
                }
                std::thread::sleep(Duration::from_secs_f64(lag.max(0.0)));
            }
        })
    };
    let g = Generator {
        t0,
        names,
        index,
        heard,
        late,
    };
    let mut out = std::io::stdout().lock();
    let say = |out: &mut std::io::StdoutLock, v: Value| -> Result<(), String> {
        writeln!(out, "{v}")
            .and_then(|()| out.flush())
            .map_err(|e| e.to_string())
    };
    say(&mut out, json!({"ready": true}))?;
    for line in std::io::stdin().lock().lines() {
        let line = line.map_err(|e| e.to_string())?;
        let req: Value = match serde_json::from_str(&line) {
            Ok(v) => v,
            Err(e) => {
                say(&mut out, json!({"error": format!("not JSON: {e}")}))?;
                continue;
            }
        };
        let name = req.get("call").and_then(Value::as_str).unwrap_or("");
        if name == "close" {
            break;
        }
        let args = req
            .get("args")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default();
        let reply = match g.call(name, &args) {
            Ok(v) => json!({"ok": v}),
            Err(e) => json!({"error": e}),
        };
        say(&mut out, reply)?;
    }
    stop.store(true, Ordering::Relaxed);
    drop(sender.join());
    drop(subs);
    s.close().wait().map_err(|e| e.to_string())
}
