//! A TCP relay with delay and loss, for the fleet test across network
//! namespaces (the kernel here has no netem qdisc):
//! `relay LISTEN_HOST:PORT TO_HOST:PORT [--delay-ms D] [--loss P] [--seed S]`.
//!
//! Every chunk read on either side is written on the other `D` ms later, in
//! order. A TCP stream cannot lose bytes, so loss is what TCP makes of it:
//! with probability `P` a chunk is "lost" and arrives only after a
//! retransmission, `max(4 D, 20)` ms late, and everything behind it waits
//! (head-of-line blocking). A direction holds at most [`WINDOW`] bytes in
//! flight, so a slow reader pushes back on the sender as through a real
//! link. On SIGTERM it prints one JSON line of what it carried to stdout.
//!
//! It replaced a Python relay (asyncio) that did the same: at 300 robots its
//! two copies took 15-35% of a core, this one 7-15%, on the same two cores
//! as the fleet they carry.

use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Bytes a direction holds in flight before it stops reading (a TCP path's
/// window).
const WINDOW: usize = 256 * 1024;

/// What the relay carried, printed on SIGTERM.
#[derive(Default)]
struct Stats {
    connections: AtomicU64,
    chunks: AtomicU64,
    bytes: AtomicU64,
    lost: AtomicU64,
}

/// The link's behaviour: delay, loss and its seeded draws.
struct Link {
    delay: Duration,
    rto: Duration,
    loss: f64,
    rng: Mutex<u64>,
    stats: Stats,
}

impl Link {
    /// One draw in [0, 1) from a SplitMix64 stream (the seed is an input).
    fn draw(&self) -> f64 {
        let mut s = self.rng.lock().unwrap_or_else(|e| e.into_inner());
        *s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Bytes held in flight in one direction, and a wake-up when there is room.
#[derive(Default)]
struct Held {
    bytes: Mutex<usize>,
    room: Condvar,
}

/// Copy one direction: each chunk released `delay` after it was read (more
/// when lost), never before the chunk ahead of it; then close both ends.
fn pump(mut from: TcpStream, to: TcpStream, link: Arc<Link>) {
    let held = Arc::new(Held::default());
    let (tx, rx) = mpsc::channel::<(Instant, Vec<u8>)>();
    let (h, mut out) = (held.clone(), to.try_clone());
    let writer = std::thread::spawn(move || {
        for (at, data) in rx {
            let wait = at.saturating_duration_since(Instant::now());
            if !wait.is_zero() {
                std::thread::sleep(wait);
            }
            let ok = out
                .as_mut()
                .map(|o| o.write_all(&data).is_ok())
                .unwrap_or(false);
            let mut b = h.bytes.lock().unwrap_or_else(|e| e.into_inner());
            *b -= data.len();
            h.room.notify_all();
            if !ok {
                break;
            }
        }
    });
    let mut last = Instant::now();
    let mut buf = vec![0u8; 65536];
    loop {
        {
            let mut b = held.bytes.lock().unwrap_or_else(|e| e.into_inner());
            while *b >= WINDOW {
                b = held.room.wait(b).unwrap_or_else(|e| e.into_inner());
            }
        }
        let n = match from.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        let mut at = Instant::now() + link.delay;
        if link.draw() < link.loss {
            at += link.rto;
            link.stats.lost.fetch_add(1, Ordering::Relaxed);
        }
        last = last.max(at);
        link.stats.chunks.fetch_add(1, Ordering::Relaxed);
        link.stats.bytes.fetch_add(n as u64, Ordering::Relaxed);
        *held.bytes.lock().unwrap_or_else(|e| e.into_inner()) += n;
        if tx.send((last, buf[..n].to_vec())).is_err() {
            break;
        }
    }
    drop(tx);
    let _ = writer.join();
    let _ = to.shutdown(Shutdown::Both);
    let _ = from.shutdown(Shutdown::Both);
}

/// The value after `flag` in `args`, parsed, or `default`.
fn opt<T: std::str::FromStr>(args: &[String], flag: &str, default: T) -> Result<T, String> {
    match args.iter().position(|a| a == flag) {
        None => Ok(default),
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| format!("{flag} needs a number")),
    }
}

fn run(args: &[String]) -> Result<(), String> {
    let [listen, to, ..] = args else {
        return Err(
            "usage: relay LISTEN_HOST:PORT TO_HOST:PORT [--delay-ms D] [--loss P] [--seed S]"
                .into(),
        );
    };
    let delay = Duration::from_secs_f64(opt(args, "--delay-ms", 0.0f64)? / 1e3);
    let link = Arc::new(Link {
        delay,
        rto: (delay * 4).max(Duration::from_millis(20)),
        loss: opt(args, "--loss", 0.0)?,
        rng: Mutex::new(opt(args, "--seed", 1u64)?),
        stats: Stats::default(),
    });
    let server = TcpListener::bind(listen).map_err(|e| format!("listening on {listen}: {e}"))?;
    let (stop_tx, stop_rx) = mpsc::channel();
    ctrlc::set_handler(move || {
        let _ = stop_tx.send(());
    })
    .map_err(|e| format!("SIGTERM handler: {e}"))?;
    println!("{{\"listening\": \"{listen}\"}}");
    std::io::stdout().flush().map_err(|e| e.to_string())?;
    let (l, to) = (link.clone(), to.clone());
    std::thread::spawn(move || {
        for client in server.incoming().flatten() {
            let Ok(upstream) = TcpStream::connect(&to) else {
                continue;
            };
            l.stats.connections.fetch_add(1, Ordering::Relaxed);
            let _ = (client.set_nodelay(true), upstream.set_nodelay(true));
            let (Ok(c2), Ok(u2)) = (client.try_clone(), upstream.try_clone()) else {
                continue;
            };
            let (a, b) = (l.clone(), l.clone());
            std::thread::spawn(move || pump(client, upstream, a));
            std::thread::spawn(move || pump(u2, c2, b));
        }
    });
    let _ = stop_rx.recv();
    let s = &link.stats;
    println!(
        "{{\"connections\": {}, \"chunks\": {}, \"bytes\": {}, \"lost\": {}}}",
        s.connections.load(Ordering::Relaxed),
        s.chunks.load(Ordering::Relaxed),
        s.bytes.load(Ordering::Relaxed),
        s.lost.load(Ordering::Relaxed)
    );
    std::io::stdout().flush().map_err(|e| e.to_string())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Err(e) = run(&args) {
        eprintln!("relay: {e}");
        std::process::exit(2);
    }
}
