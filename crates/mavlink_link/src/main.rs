//! `mavlink-link`: drive a MAVLink rover with the learning controller.

use clap::Parser;
use mavlink_link::robot::{Config, Rover};
use mavlink_link::setpoint::{Limits, Setpoint};
use mavlink_link::vehicle::{RangeKey, Ranges};
use operant_link::stall::StallSpec;
use operant_link::{Defaults, LinkArgs, LinkError, Signals, serving};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "mavlink-link",
    version,
    about = "Drive an ArduPilot or PX4 ground rover over MAVLink with the operant learning controller"
)]
struct Cli {
    /// The connection, in the mavlink crate's forms: udpin:0.0.0.0:14550,
    /// udpout:HOST:PORT, tcpin:HOST:PORT, tcpout:HOST:PORT, serial:/dev/ttyACM0:115200.
    address: String,
    /// Range CSs: DISTANCE_SENSOR ID:ORIENTATION pairs (e.g. 0:6,1:7,2:0);
    /// default: those seen in the first 2 s.
    #[arg(long, value_delimiter = ',')]
    ranges: Vec<RangeKey>,
    /// Use OBSTACLE_DISTANCE instead, its 72 sectors binned into N CSs.
    #[arg(long, conflicts_with = "ranges")]
    obstacle_bins: Option<usize>,
    /// Range that maps to "nothing near", m (the CSs' full scale).
    #[arg(long, default_value_t = 0.5)]
    max_range: f64,
    /// A range at or below this is a collision, m.
    #[arg(long, default_value_t = 0.1)]
    collision_range: f64,
    /// Command message: local-ned (SET_POSITION_TARGET_LOCAL_NED, body frame,
    /// vx and yaw rate), attitude (SET_ATTITUDE_TARGET), manual (MANUAL_CONTROL),
    /// rc (RC_CHANNELS_OVERRIDE).
    #[arg(long, default_value = "local-ned", value_parser = ["local-ned", "attitude", "manual", "rc"])]
    command: String,
    /// RC override PWM: MIN,TRIM,MAX.
    #[arg(long, value_delimiter = ',', default_value = "1100,1500,1900")]
    pwm: Vec<u16>,
    /// Largest forward speed, m/s.
    #[arg(long, default_value_t = 1.0)]
    max_speed: f64,
    /// Largest turn rate, rad/s.
    #[arg(long, default_value_t = 2.0)]
    max_turn: f64,
    /// Track width, m.
    #[arg(long, default_value_t = 0.33)]
    track: f64,
    /// Forward speed, m/s.
    #[arg(long, default_value_t = 0.2)]
    cruise: f64,
    /// Setpoints (and requested sensor messages) per second.
    #[arg(long, default_value_t = 10.0)]
    rate: f64,
    /// Our system id (default 1, the vehicle's usual) and component id (191, a companion).
    #[arg(long, default_value_t = 1)]
    system_id: u8,
    /// Our component id.
    #[arg(long, default_value_t = 191)]
    component_id: u8,
    /// The vehicle's SYSTEM:COMPONENT (default: from its heartbeat).
    #[arg(long)]
    target: Option<String>,
    /// Switch the vehicle to GUIDED (PX4: OFFBOARD) once the sensors are heard,
    /// acknowledged (off by default: it moves a real vehicle). HOLD on exit either way.
    #[arg(long)]
    set_mode_guided: bool,
    /// Arm the vehicle after the mode (off by default); a refusal is an error with the autopilot's words.
    #[arg(long)]
    arm: bool,
    /// Seconds to go on asking to arm while the autopilot refuses (not ready yet).
    #[arg(long, default_value_t = 0.0)]
    wait_arm: f64,
    /// Disarm after HOLD on exit, and wait for its acknowledgement.
    #[arg(long)]
    disarm_on_exit: bool,
    /// Seconds the stop on exit waits for the vehicle's heartbeat to show HOLD.
    #[arg(long, default_value_t = 1.5)]
    stop_wait: f64,
    /// Stall (the collision UCS): moving forward at under this fraction of the speed the vehicle's response expects...
    #[arg(long, default_value_t = 0.25)]
    stall_ratio: f64,
    /// ... for this many seconds.
    #[arg(long, default_value_t = 0.3)]
    stall_window: f64,
    /// The vehicle's speed time constant, s (default: learned from its own speed, from 0.3).
    #[arg(long)]
    response_time: Option<f64>,
    /// Speak MAVLink 1 (default 2).
    #[arg(long)]
    mavlink1: bool,
    /// MAVLink 2 signing key: a file of 32 bytes, or of 64 hex digits.
    #[arg(long)]
    signing_key: Option<PathBuf>,
    /// Seconds to wait for the vehicle's first heartbeat.
    #[arg(long, default_value_t = 10.0)]
    wait: f64,
    #[command(flatten)]
    link: LinkArgs,
}

const DEFAULTS: Defaults = Defaults {
    name: "mavlink-link",
    period: Duration::from_millis(100),
    // Back off about a small rover's length.
    escape_back: 0.44,
    node_time: 1.0,
    // Turns in place at cruise speed: `--max-turn` (2 rad/s) clamps a faster turn, and the pymavlink rover learned worse at 2 (median 56 collision steps per 500 at 30 training collisions, 0 at 1).
    turn_speed: 1.0,
};

fn main() -> ExitCode {
    let cli = Cli::parse();
    serving::main("mavlink-link", None::<fn() -> Result<(), String>>, || {
        drive(&cli)
    })
}

fn key(path: &std::path::Path) -> Result<[u8; 32], LinkError> {
    let bad = |m: &str| LinkError::Config(format!("{}: {m}", path.display()));
    let b = std::fs::read(path).map_err(|e| bad(&e.to_string()))?;
    if b.len() == 32 {
        return Ok(b.try_into().expect("32 bytes"));
    }
    let t = String::from_utf8_lossy(&b);
    let t = t.trim();
    if t.len() == 64 {
        let mut k = [0u8; 32];
        for (i, k) in k.iter_mut().enumerate() {
            *k = u8::from_str_radix(&t[2 * i..2 * i + 2], 16).map_err(|_| bad("not hex"))?;
        }
        return Ok(k);
    }
    Err(bad("a signing key is 32 bytes or 64 hex digits"))
}

fn drive(cli: &Cli) -> Result<i32, LinkError> {
    cli.link.behaviour().map_err(LinkError::Config)?;
    let target = match &cli.target {
        None => None,
        Some(t) => {
            let bad = || LinkError::Config(format!("--target {t:?}: SYSTEM:COMPONENT, e.g. 1:1"));
            let (s, c) = t.split_once(':').ok_or_else(bad)?;
            Some((s.parse().map_err(|_| bad())?, c.parse().map_err(|_| bad())?))
        }
    };
    let setpoint = match cli.command.as_str() {
        "attitude" => Setpoint::Attitude,
        "manual" => Setpoint::Manual,
        "rc" => match cli.pwm[..] {
            [min, trim, max] if min < trim && trim < max => Setpoint::RcOverride { min, trim, max },
            _ => {
                return Err(LinkError::Config(
                    "--pwm MIN,TRIM,MAX with MIN < TRIM < MAX".into(),
                ));
            }
        },
        _ => Setpoint::LocalNed,
    };
    if !(cli.max_range > cli.collision_range && cli.collision_range >= 0.0) {
        return Err(LinkError::Config(
            "0 <= --collision-range < --max-range".into(),
        ));
    }
    let stall = StallSpec {
        ratio: cli.stall_ratio,
        window: cli.stall_window,
        response: cli.response_time,
        ..StallSpec::default()
    };
    stall.check().map_err(LinkError::Config)?;
    if !(cli.wait_arm >= 0.0 && cli.stop_wait >= 0.0) {
        return Err(LinkError::Config(
            "--wait-arm and --stop-wait: 0 or more seconds".into(),
        ));
    }
    let cfg = Config {
        ranges: match cli.obstacle_bins {
            Some(0) => return Err(LinkError::Config("--obstacle-bins: at least 1".into())),
            Some(n) => Ranges::Obstacle(n.min(72)),
            None => Ranges::Distance(cli.ranges.clone()),
        },
        max_range: cli.max_range,
        collision_range: cli.collision_range,
        setpoint,
        limits: Limits {
            speed: cli.max_speed,
            turn: cli.max_turn,
        },
        track: cli.track,
        cruise: cli.cruise,
        rate: cli.rate,
        ours: (cli.system_id, cli.component_id),
        target,
        set_guided: cli.set_mode_guided,
        arm: cli.arm,
        wait_arm: cli.wait_arm,
        disarm_on_exit: cli.disarm_on_exit,
        stop_wait: cli.stop_wait,
        stall,
        mavlink1: cli.mavlink1,
        signing_key: cli.signing_key.as_deref().map(key).transpose()?,
        repeat_while_reading: !cli.link.free_run,
        ..Config::default()
    };
    let signals = Signals::install()?;
    let mut rover = Rover::connect(
        &cli.address,
        cfg,
        Duration::from_secs_f64(cli.wait.max(0.1)),
    )?;
    let summary = operant_link::run(&mut rover, &cli.link, &DEFAULTS, &signals);
    Ok(operant_link::finish(&summary, &cli.link))
}
