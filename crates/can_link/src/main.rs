//! `can-link`: drive a CAN rover with the learning controller, or serve a
//! virtual AgileX behind an SLCAN adapter (`can-link simulate`).

use can_link::bus::{self, BusAddress};
use can_link::dbc;
use can_link::profile::{Agilex, DbcDrive, Odrive, Profile};
use can_link::rover::{CanRover, Config, Source};
use can_link::virtual_rover::VirtualAgilex;
use clap::{Parser, Subcommand};
use operant_link::simulate::{self, SimArgs as SimCommon};
use operant_link::stall::StallSpec;
use operant_link::{Defaults, LinkArgs, LinkError, Signals, serving};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "can-link",
    version,
    about = "Drive a CAN rover (AgileX, ODrive, any DBC) over SocketCAN or SLCAN with the operant learning controller",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Sub>,
    /// The bus: socketcan:can0, slcan:/dev/ttyACM0[:BAUD] or slcan:tcp:HOST:PORT.
    #[arg(required = true)]
    bus: Option<String>,
    /// The rover: agilex, odrive or dbc.
    #[arg(long, default_value = "agilex", value_parser = ["agilex", "odrive", "dbc"])]
    profile: String,
    /// Bus bit rate, kbit/s (default: the profile's: AgileX 500, ODrive 250, dbc 500).
    #[arg(long)]
    kbit: Option<u32>,
    /// DBC file for the range signals (and the dbc profile's command signals).
    #[arg(long)]
    dbc: Option<PathBuf>,
    /// Range CSs: DBC signals MESSAGE.SIGNAL,... (metres, cm or mm by their unit).
    #[arg(long, value_delimiter = ',')]
    ranges: Vec<String>,
    /// Range CSs from zenoh instead: the `proximity` (m) of the frames on
    /// `<--zenoh-prefix>/ROBOT/sense` (with --zenoh-connect to reach them).
    #[arg(long, conflicts_with = "ranges")]
    zenoh_sense: Option<String>,
    /// Range that maps to "nothing near", m.
    #[arg(long, default_value_t = operant_link::platform::pioneer().range_full_scale_mm() / 1000.0)]
    max_range: f64,
    /// A range at or below this is a collision, m.
    #[arg(long, default_value_t = operant_link::platform::pioneer().range_min_mm() / 1000.0)]
    collision_range: f64,
    /// Track width, m.
    #[arg(long, default_value_t = operant_link::platform::pioneer().wheel_base)]
    track: f64,
    /// Forward speed, m/s.
    #[arg(long, default_value_t = operant_link::platform::pioneer().cruise_speed)]
    cruise: f64,
    /// Largest wheel speed, m/s.
    #[arg(long, default_value_t = operant_link::platform::pioneer().max_wheel_speed)]
    max_speed: f64,
    /// ODrive: LEFT,RIGHT node ids.
    #[arg(long, value_delimiter = ',', default_value = "0,1")]
    nodes: Vec<u8>,
    /// ODrive: wheel radius, m.
    #[arg(long, default_value_t = 0.08)]
    wheel_radius: f64,
    /// ODrive: LEFT,RIGHT direction (+1 or -1; a mirrored motor is -1).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1,1",
        allow_hyphen_values = true
    )]
    signs: Vec<f64>,
    /// dbc profile: wheel speed signals LEFT,RIGHT (m/s).
    #[arg(long, value_delimiter = ',')]
    cmd_wheels: Vec<String>,
    /// dbc profile: forward speed and turn rate signals SPEED,OMEGA.
    #[arg(long, value_delimiter = ',', conflicts_with = "cmd_wheels")]
    cmd_speed_omega: Vec<String>,
    /// dbc profile: a measured forward speed signal (for the stalled-wheels UCS).
    #[arg(long)]
    speed_feedback: Option<String>,
    #[command(flatten)]
    link: LinkArgs,
}

#[derive(Subcommand)]
enum Sub {
    /// A virtual AgileX behind an SLCAN adapter, backed by the simulator.
    Simulate(Simulate),
}

#[derive(clap::Args)]
struct Simulate {
    #[command(flatten)]
    common: SimCommon,
    /// Fault: raise the e-stop after N motion commands.
    #[arg(long)]
    fault_estop_after: Option<u64>,
}

/// Where the loop starts from: the body file's `dt` and `[door]`
/// (`bodies/pioneer.toml`, the platform's one description).
fn defaults() -> Defaults {
    Defaults::pioneer("can-link")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let sim = cli
        .command
        .as_ref()
        .map(|Sub::Simulate(s)| move || simulate(s));
    serving::main("can-link", sim, || drive(&cli))
}

fn drive(cli: &Cli) -> Result<i32, LinkError> {
    let cfgerr = LinkError::Config;
    cli.link.behaviour().map_err(cfgerr)?;
    let addr: BusAddress = cli
        .bus
        .as_deref()
        .unwrap_or_default()
        .parse()
        .map_err(cfgerr)?;
    let db = match &cli.dbc {
        Some(p) => {
            let t = std::fs::read_to_string(p)
                .map_err(|e| LinkError::Config(format!("{}: {e}", p.display())))?;
            Some(dbc::parse(&t).map_err(|e| LinkError::Config(format!("{}: {e}", p.display())))?)
        }
        None => None,
    };
    let signal = |s: &str| -> Result<dbc::SignalRef, LinkError> {
        let d = db
            .as_ref()
            .ok_or_else(|| LinkError::Config(format!("{s}: give --dbc FILE")))?;
        dbc::find(d, s).map_err(LinkError::Config)
    };
    let ranges = match &cli.zenoh_sense {
        None => Source::Dbc(
            cli.ranges
                .iter()
                .map(|s| signal(s))
                .collect::<Result<Vec<_>, _>>()?,
        ),
        Some(robot) => {
            let o = cli.link.zenoh_options();
            let mut src = operant_link::sense_source::SenseSource::open(&o, robot)?;
            let first = src
                .latest(Duration::from_secs(5))
                .ok_or_else(|| LinkError::Timeout(format!("no frame on {} in 5 s", src.key())))?;
            let n = first.proximity.len();
            eprintln!("can-link: {n} range CSs from {}", src.key());
            Source::Zenoh(Box::new(src), n)
        }
    };
    let profile: Box<dyn Profile> = match cli.profile.as_str() {
        "odrive" => match (&cli.nodes[..], &cli.signs[..]) {
            ([l, r], [sl, sr]) if *sl != 0.0 && *sr != 0.0 && cli.wheel_radius > 0.0 => Box::new(
                Odrive::new((*l, *r), cli.wheel_radius, (sl.signum(), sr.signum())),
            ),
            _ => {
                return Err(LinkError::Config(
                    "--nodes L,R, --signs ±1,±1 and --wheel-radius > 0".into(),
                ));
            }
        },
        "dbc" => {
            let (pair, speed_omega) = match (&cli.cmd_wheels[..], &cli.cmd_speed_omega[..]) {
                ([l, r], []) => ((signal(l)?, signal(r)?), false),
                ([], [v, w]) => ((signal(v)?, signal(w)?), true),
                _ => {
                    return Err(LinkError::Config(
                        "the dbc profile needs --cmd-wheels LEFT,RIGHT or --cmd-speed-omega SPEED,OMEGA".into(),
                    ));
                }
            };
            let fb = cli.speed_feedback.as_deref().map(signal).transpose()?;
            Box::new(DbcDrive::new(
                pair,
                speed_omega,
                cli.kbit.unwrap_or(500),
                fb,
            ))
        }
        _ => Box::new(Agilex::new(cli.track)),
    };
    if !(cli.max_range > cli.collision_range && cli.collision_range >= 0.0) {
        return Err(LinkError::Config(
            "0 <= --collision-range < --max-range".into(),
        ));
    }
    let cfg = Config {
        ranges,
        max_range: cli.max_range,
        collision_range: cli.collision_range,
        track: cli.track,
        cruise: cli.cruise,
        max_speed: cli.max_speed,
        sensor_wait: 0.2,
        sensor_timeout: 2.0,
        repeat_while_reading: !cli.link.free_run,
        stall: StallSpec::default(),
        period: cli.link.period.unwrap_or(defaults().period).as_secs_f64(),
    };
    let signals = Signals::install()?;
    let bus = bus::open(&addr, cli.kbit.unwrap_or_else(|| profile.kbit()))?;
    let mut rover = CanRover::start(bus, profile, cfg)?;
    let summary = operant_link::run(&mut rover, &cli.link, &defaults(), &signals);
    let (out, inn) = rover.frames();
    eprintln!("can-link: {out} frames sent, {inn} received");
    Ok(operant_link::finish(&summary, &cli.link))
}

fn simulate(s: &Simulate) -> Result<(), String> {
    let c = &s.common;
    let mut rover = VirtualAgilex::open(
        c.scenario_or("pioneer_lab"),
        c.seed,
        c.lockstep,
        s.fault_estop_after,
    )?;
    simulate::serve("can-link", c, None, &mut rover)
}
