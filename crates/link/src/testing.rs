//! For the link binaries' integration tests: a virtual robot
//! (`LINK simulate ...`) as a child process, its address from the first
//! line it prints, its ground truth from `--stats` after SIGTERM.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// A running `simulate`.
pub struct Peer {
    child: Child,
    /// What its first line names after the kind (`pty PATH`, `tcp HOST:PORT`).
    pub address: String,
    /// The rest of the lines it printed at start (e.g. `start X Y THETA`).
    pub lines: Vec<String>,
    stats: PathBuf,
}

impl Peer {
    /// Start `bin simulate ARGS --stats DIR/NAME` and read `extra_lines` more
    /// lines after the address line.
    pub fn start(bin: &str, dir: &Path, name: &str, args: &[&str], extra_lines: usize) -> Peer {
        let stats = dir.join(name);
        let mut child = Command::new(bin)
            .arg("simulate")
            .args(args)
            .arg("--stats")
            .arg(&stats)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the simulate binary starts");
        let mut out = BufReader::new(child.stdout.take().expect("piped"));
        let mut read = || {
            let mut l = String::new();
            out.read_line(&mut l).expect("simulate prints its address");
            l.trim().to_string()
        };
        let first = read();
        let address = first
            .split_once(' ')
            .map(|(_, a)| a.to_string())
            .unwrap_or_else(|| panic!("no address in {first:?}"));
        let lines = (0..extra_lines).map(|_| read()).collect();
        Peer {
            child,
            address,
            lines,
            stats,
        }
    }

    /// The process id (to signal it).
    pub fn id(&self) -> u32 {
        self.child.id()
    }

    /// SIGTERM, wait, and read its ground truth.
    pub fn finish(mut self) -> serde_json::Value {
        signal(self.child.id(), "TERM");
        let _ = self.child.wait();
        let text = std::fs::read(&self.stats).expect("simulate wrote its --stats file");
        serde_json::from_slice(&text).expect("the stats file is JSON")
    }
}

/// Send a signal by name (`INT`, `TERM`, `KILL`) with kill(1).
pub fn signal(pid: u32, sig: &str) {
    let _ = Command::new("kill")
        .args([format!("-{sig}"), pid.to_string()])
        .status();
}

/// Run `bin ARGS` to the end: (exit code, stderr).
pub fn run(bin: &str, args: &[&str]) -> (i32, String) {
    let out = Command::new(bin)
        .args(args)
        .output()
        .expect("the link binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Fig 11's protocol through a wire, as the simulator's bars run it:
/// `trials` trials of [`fig11_trial`]. Returns each trial's curve and the
/// median curve.
pub fn fig11_curves(
    dir: &Path,
    trials: u64,
    chunks: u64,
    per_chunk: u64,
    phase: &mut dyn FnMut(u64, &[&str]) -> u64,
) -> (Vec<Vec<u64>>, Vec<u64>) {
    let curves: Vec<Vec<u64>> = (0..trials)
        .map(|t| fig11_trial(dir, t, chunks, per_chunk, phase))
        .collect();
    let medians = median_curve(&curves);
    (curves, medians)
}

/// One trial of Fig 11's protocol: before training and after each of
/// `chunks` runs of `per_chunk` training collisions, a 500-step evaluation
/// with learning off from a new start. `phase(seed, args)` runs one link
/// process against a fresh virtual robot (adding what the link needs, e.g.
/// `--free-run` for a lockstep simulator) and returns its steps in contact;
/// the learned state goes from phase to phase in a weights file under `dir`.
/// Trials are independent (their own seeds and file): run them in parallel
/// where the phases allow.
pub fn fig11_trial(
    dir: &Path,
    trial: u64,
    chunks: u64,
    per_chunk: u64,
    phase: &mut dyn FnMut(u64, &[&str]) -> u64,
) -> Vec<u64> {
    let eval = ["wander", "--learn", "off", "--steps", "500", "--no-unstuck"];
    let per = per_chunk.to_string();
    let w = dir.join(format!("w{trial}.json"));
    let w = w.to_str().expect("a UTF-8 temporary path");
    let mut eval_w = eval.to_vec();
    eval_w.extend(["--weights", w]);
    let mut curve = vec![phase(1000 * trial, &eval)];
    for k in 1..=chunks {
        let seed = (100 * trial + k).to_string();
        let train = [
            "explore",
            "--collisions",
            &per,
            "--seed",
            &seed,
            "--weights",
            w,
        ];
        phase(100 * trial + k, &train);
        curve.push(phase(1000 * trial + k, &eval_w));
    }
    curve
}

/// The median of the curves at each point.
pub fn median_curve(curves: &[Vec<u64>]) -> Vec<u64> {
    let n = curves.first().map_or(0, Vec::len);
    (0..n)
        .map(|k| {
            let mut v: Vec<u64> = curves.iter().map(|c| c[k]).collect();
            v.sort_unstable();
            v[v.len() / 2]
        })
        .collect()
}
