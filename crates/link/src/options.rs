//! The clap options every link binary flattens in: period, learning,
//! params, weights, behaviour, limits, zenoh, dry run.

use crate::behaviour::Behaviour;
use std::path::PathBuf;
use std::time::Duration;

/// Shared link options.
#[derive(Debug, Clone, clap::Args)]
pub struct LinkArgs {
    /// Behaviour: `explore` (train, section 5), `wander`, or `goal X,Y` (m,
    /// odometry frame; write `goal:X,Y` when X is negative).
    #[arg(value_name = "BEHAVIOUR", num_args = 0..=2, default_value = "wander")]
    pub behaviour: Vec<String>,
    /// Control period (`100ms`, `0.25s`).
    #[arg(long, value_parser = parse_duration)]
    pub period: Option<Duration>,
    /// Run cycles back to back instead of waiting out the period (the period
    /// still sets the behaviours' timing): benchmarks and lockstep simulators.
    #[arg(long)]
    pub free_run: bool,
    /// Learning on or off.
    #[arg(long, default_value = "on", value_parser = on_off, action = clap::ArgAction::Set)]
    pub learn: bool,
    /// Params file (TOML or JSON); ignored when --weights loads a controller.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Learned state: loaded at start when the file exists, saved atomically
    /// on exit and every --save-every seconds while learning is on (the CLI's
    /// and zenoh's format); with --learn off it is left byte for byte as it was.
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Seconds between saves of --weights (0: on exit only).
    #[arg(long, default_value_t = 30.0)]
    pub save_every: f64,
    /// Stop after this many cycles.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Stop after this many collision events (onsets).
    #[arg(long)]
    pub collisions: Option<u64>,
    /// Seed of explore's get-free turns.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Seconds a node stays on in explore without a collision (default: the link's).
    #[arg(long)]
    pub node_time: Option<f64>,
    /// The longest backing after a collision in explore, m (default: the link's).
    #[arg(long)]
    pub escape_back: Option<f64>,
    /// Wheel speed of explore's turns in place, in cruise speeds (default: the link's).
    #[arg(long)]
    pub turn_speed: Option<f64>,
    /// `wander` and `goal` push on at a contact instead of running the
    /// training protocol's get-free manoeuvre (Fig 11's evaluation: "as soon
    /// as the robot collides it remains stuck").
    #[arg(long)]
    pub no_unstuck: bool,
    /// Goal reached within this distance, m.
    #[arg(long, default_value_t = 0.05)]
    pub goal_tolerance: f64,
    /// Print the motor commands that would be sent instead of sending them
    /// (sensors are still read; the final stop is still sent).
    #[arg(long)]
    pub dry_run: bool,
    /// Write the run's summary (cycles, timing, collisions, wire counters) as JSON.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Run the controller remotely in an operant-zenoh service.
    #[arg(long)]
    pub zenoh: bool,
    /// The robot's id on zenoh.
    #[arg(long, default_value = "robot")]
    pub robot_id: String,
    /// Zenoh key prefix.
    #[arg(long, default_value = "operant")]
    pub zenoh_prefix: String,
    /// Zenoh endpoint to connect to (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    pub zenoh_connect: Vec<String>,
    /// Zenoh endpoint to listen on (repeatable).
    #[arg(long)]
    pub zenoh_listen: Vec<String>,
    /// Zenoh JSON5 configuration file.
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
}

impl LinkArgs {
    /// The behaviour the positional words name.
    pub fn behaviour(&self) -> Result<Behaviour, String> {
        self.behaviour.join(" ").parse()
    }

    /// The zenoh session the `--zenoh-*` flags describe.
    #[cfg(feature = "zenoh")]
    pub fn zenoh_options(&self) -> operant_zenoh_wire::Options {
        operant_zenoh_wire::Options {
            prefix: self.zenoh_prefix.clone(),
            config_file: self.zenoh_config.clone(),
            listen: self.zenoh_listen.clone(),
            connect: self.zenoh_connect.clone(),
        }
    }
}

/// `100ms`, `0.1s`, `2s`, `0`.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let t = s.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if t == "0" {
        ("0", 1.0)
    } else {
        return Err(format!("{s:?}: give a unit, e.g. 100ms or 0.1s"));
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("{s:?}: not a duration"))?;
    if !(v.is_finite() && v >= 0.0 && v * scale <= 3600.0) {
        return Err(format!("{s:?}: a duration from 0 to 1 hour"));
    }
    Ok(Duration::from_secs_f64(v * scale))
}

/// `on`/`off` (also true/false, 1/0).
pub fn on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" | "true" | "1" => Ok(true),
        "off" | "false" | "0" => Ok(false),
        _ => Err(format!("{s:?}: on or off")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_need_units() {
        assert_eq!(parse_duration("100ms"), Ok(Duration::from_millis(100)));
        assert_eq!(parse_duration("0.25s"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("0"), Ok(Duration::ZERO));
        assert!(parse_duration("100").unwrap_err().contains("unit"));
        assert!(parse_duration("-1s").is_err());
        assert!(parse_duration("nans").is_err());
    }
}
