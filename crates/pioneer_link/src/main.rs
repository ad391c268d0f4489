//! `pioneer-link`: drive a Pioneer with the learning controller, or serve a
//! virtual Pioneer 1 (`pioneer-link simulate --tcp PORT`).

use clap::{Parser, Subcommand};
use operant_link::simulate::{self, SimArgs as SimCommon};
use operant_link::transport::Serial;
use operant_link::{Defaults, LinkArgs, LinkError, serving};
use pioneer_link::robot::{Config, DriveMode, Pioneer};
use pioneer_link::robot_type::RobotType;
use pioneer_link::serve::{self, Faults};
use pioneer_link::virtual_robot::VirtualPioneer;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "pioneer-link",
    version,
    about = "Drive a Pioneer (PSOS, P2OS, AROS, ARCOS) with the operant learning controller",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Sub>,
    /// The robot: serial:/dev/ttyS0[:BAUD] (9600 8N1 by default) or tcp:HOST:PORT
    /// (MobileSim and AMRISim listen on tcp:127.0.0.1:8101).
    #[arg(required = true)]
    address: Option<String>,
    /// Baud rate (overrides the address's).
    #[arg(long)]
    baud: Option<u32>,
    /// Conversion factors: p1, p2dx or p3dx (default: from the robot's SYNC2 subclass).
    #[arg(long)]
    robot_type: Option<RobotType>,
    /// Sonars used as CSs (SIP indices; default: a Pioneer 1's 0 to 6, a later
    /// Pioneer's 8 front sonars 0 to 7).
    #[arg(long, value_delimiter = ',')]
    sonars: Vec<usize>,
    /// Sonar range that maps to "nothing near", mm (the CSs' full scale;
    /// `bodies/pioneer.toml`'s `cs_max_mm`).
    #[arg(long, default_value_t = operant_link::platform::pioneer().range_full_scale_mm())]
    max_range: f64,
    /// A sonar at or below this reads as a collision, mm (the body's `min_mm`).
    #[arg(long, default_value_t = operant_link::platform::pioneer().range_min_mm())]
    min_range: f64,
    /// Motion commands: vel2 (both wheels) or vel-rvel (VEL mm/s and RVEL deg/s).
    #[arg(long, default_value = "vel2", value_parser = ["vel2", "vel-rvel"])]
    drive: String,
    /// Forward speed, m/s.
    #[arg(long, default_value_t = operant_link::platform::pioneer().cruise_speed)]
    cruise: f64,
    #[command(flatten)]
    link: LinkArgs,
}

#[derive(Subcommand)]
enum Sub {
    /// A virtual Pioneer 1 (the server side of the protocol) backed by the simulator.
    Simulate(Simulate),
}

#[derive(clap::Args)]
struct Simulate {
    #[command(flatten)]
    common: SimCommon,
    /// Fault: close the connection after N commands.
    #[arg(long)]
    fault_drop_after: Option<u64>,
    /// Fault: spoil every Nth SIP's checksum.
    #[arg(long)]
    fault_bad_checksum_every: Option<u64>,
    /// Fault: stay open between clients, as a robot whose client died.
    #[arg(long)]
    fault_stay_open: bool,
}

/// Where the loop starts from: the body file's `dt` and `[door]`
/// (`bodies/pioneer.toml`, the platform's one description).
fn defaults() -> Defaults {
    Defaults::pioneer("pioneer-link")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let sim = cli
        .command
        .as_ref()
        .map(|Sub::Simulate(s)| move || simulate(s));
    serving::main("pioneer-link", sim, || drive(&cli))
}

fn drive(cli: &Cli) -> Result<i32, LinkError> {
    let addr = serving::address(cli.address.as_deref(), cli.baud).map_err(LinkError::Config)?;
    cli.link.behaviour().map_err(LinkError::Config)?;
    if !(cli.min_range >= 0.0 && cli.max_range > cli.min_range) {
        return Err(LinkError::Config(format!(
            "--min-range {} and --max-range {}: 0 <= min < max",
            cli.min_range, cli.max_range
        )));
    }
    let cfg = Config {
        sonars: cli.sonars.clone(),
        max_range: cli.max_range,
        min_range: cli.min_range,
        drive: if cli.drive == "vel-rvel" {
            DriveMode::VelRvel
        } else {
            DriveMode::Vel2
        },
        cruise_speed: cli.cruise,
        robot_type: cli.robot_type,
        ..Config::default()
    };
    let serial = Serial {
        default_baud: 9600,
        two_stop_bits: false,
    };
    let (port, signals) = serving::open(&addr, serial)?;
    let mut robot = Pioneer::connect(port, cfg).map_err(|e| e.context(&addr))?;
    eprintln!(
        "pioneer-link: connected to {:?} ({} {}), {} units",
        robot.ident.name, robot.ident.class, robot.ident.subclass, robot.rtype.name
    );
    let summary = operant_link::run(&mut robot, &cli.link, &defaults(), &signals);
    let d = robot.dropped();
    if d.bad_checksums + d.bad_lengths > 0 {
        eprintln!(
            "pioneer-link: dropped {} packets with bad checksums, {} bad lengths, {} garbage bytes",
            d.bad_checksums, d.bad_lengths, d.garbage_bytes
        );
    }
    Ok(operant_link::finish(&summary, &cli.link))
}

fn simulate(s: &Simulate) -> Result<(), String> {
    let c = &s.common;
    let robot = VirtualPioneer::open(c.scenario_or("pioneer_lab"), c.seed, c.lockstep)?;
    let faults = Faults {
        drop_after: s.fault_drop_after,
        bad_checksum_every: s.fault_bad_checksum_every,
        stay_open: s.fault_stay_open,
    };
    let mut served = serve::Served { robot, faults };
    // TCP on AMRISim's port unless told otherwise.
    simulate::serve("pioneer-link", c, Some("8101"), &mut served)
}
