//! The `simulate` subcommand every virtual robot shares: its flags, serving
//! on a pty or on TCP, the summary line on stderr and the `--stats` file.
//! A robot crate brings its session (`VirtualRobot`) and its own extra
//! flags (faults, a line rate) beside `SimArgs`.

use crate::serving::{say, serve_tcp};
use crate::transport::{self, Port};
use crate::{LinkError, Signals};
use serialport::SerialPort as _;
use std::path::PathBuf;
use std::time::Instant;

/// The flags of every `simulate` subcommand.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SimArgs {
    /// Serve on a new pty (its path is printed as `pty PATH`).
    #[arg(long, conflicts_with = "tcp")]
    pub pty: bool,
    /// Serve on TCP: PORT (on 127.0.0.1) or HOST:PORT; 0 picks a free port.
    /// Printed as `tcp HOST:PORT`.
    #[arg(long)]
    pub tcp: Option<String>,
    /// Serve one client, then exit.
    #[arg(long)]
    pub once: bool,
    /// Each motion command advances the world one control period
    /// (deterministic; for tests), instead of the world running in real time.
    #[arg(long)]
    pub lockstep: bool,
    /// Scenario: a built-in name or a TOML file (default: the robot's arena).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Seed of the start pose and the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the ground truth (steps, contact steps, commands...) as JSON on exit.
    #[arg(long)]
    pub stats: Option<PathBuf>,
}

impl SimArgs {
    /// The scenario asked for, or the robot's own.
    pub fn scenario_or<'a>(&'a self, default: &'a str) -> &'a str {
        self.scenario.as_deref().unwrap_or(default)
    }
}

/// A virtual robot behind a byte stream.
pub trait VirtualRobot {
    /// Serve one client on `port` until it leaves or `stop` says so.
    fn session(
        &mut self,
        port: &mut dyn Port,
        epoch: Instant,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), LinkError>;
    /// Lines a client reads after the `pty`/`tcp` line (none by default).
    fn greeting(&self) -> Vec<String> {
        Vec::new()
    }
    /// The ground truth on exit: one line for stderr, and the `--stats` JSON.
    fn truth(&self) -> (String, serde_json::Value);
}

/// Run `robot` as `name simulate` with `a`: on a pty, on `--tcp`, or on
/// `default_tcp` when neither is given (an error when there is none).
pub fn serve(
    name: &str,
    a: &SimArgs,
    default_tcp: Option<&str>,
    robot: &mut dyn VirtualRobot,
) -> Result<(), String> {
    let label = format!("{name} simulate");
    let signals = Signals::install().map_err(|e| e.to_string())?;
    let stop = || signals.raised();
    let epoch = Instant::now();
    let greeting = robot.greeting();
    let greet = || greeting.iter().for_each(|l| say(l));
    let result = if a.pty {
        let (master, slave) = serialport::TTYPort::pair().map_err(|e| format!("pty: {e}"))?;
        say(&format!("pty {}", slave.name().unwrap_or_default()));
        greet();
        let mut p = transport::from_serial(Box::new(master), "pty");
        // The slave stays open here so the master never reads end-of-file
        // between clients.
        let r = robot
            .session(p.as_mut(), epoch, &stop)
            .map_err(|e| e.to_string());
        drop(slave);
        r
    } else if let Some(t) = a.tcp.as_deref().or(default_tcp) {
        serve_tcp(&label, t, a.once, &greet, &stop, &mut |p| {
            robot.session(p, epoch, &stop)
        })
    } else {
        Err("give --pty or --tcp PORT".into())
    };
    let (line, truth) = robot.truth();
    eprintln!("{label}: {line}");
    if let Some(p) = &a.stats {
        let text = serde_json::to_vec_pretty(&truth).map_err(|e| e.to_string())?;
        operant_store::write_atomic(p, &text)?;
    }
    result
}
