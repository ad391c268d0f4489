//! `khepera-link`: drive a Khepera with the learning controller, or serve a
//! virtual one (`khepera-link simulate`).

use clap::{Parser, Subcommand};
use khepera_link::robot::{Config, Khepera};
use khepera_link::serve::{self, Faults};
use khepera_link::virtual_robot::VirtualKhepera;
use operant_link::simulate::{self, SimArgs as SimCommon};
use operant_link::transport::Serial;
use operant_link::{Defaults, LinkArgs, LinkError, serving};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "khepera-link",
    version,
    about = "Drive a Khepera over its serial protocol with the operant learning controller",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Sub>,
    /// The robot: serial:/dev/ttyUSB0[:BAUD] (9600 8N2 by default) or tcp:HOST:PORT.
    #[arg(required = true)]
    address: Option<String>,
    /// Proximity sensors used as CSs (N's indices; the paper: the six front ones).
    #[arg(long, value_delimiter = ',', default_value = "0,1,2,3,4,5")]
    proximity: Vec<usize>,
    /// Light sensors used as CSs (O's indices); `none` to skip O.
    #[arg(long, default_value = "0,1,2,3,4,5")]
    light: String,
    /// A proximity reading at or above this is a collision too (the
    /// sensor's minimum range: 1023, full scale; 1024 turns it off, leaving
    /// stalled wheels alone).
    #[arg(long, default_value_t = 1023)]
    collision_ir: u16,
    /// Baud rate (overrides the address's; default 9600, 8N2).
    #[arg(long)]
    baud: Option<u32>,
    /// Largest wheel speed sent, units of 8 mm/s.
    #[arg(long, default_value_t = 127)]
    max_speed: i32,
    /// Reply timeout (each request; retried twice before the link fails).
    #[arg(long, default_value = "200ms", value_parser = operant_link::options::parse_duration)]
    timeout: Duration,
    /// Send each sensor request only after the previous reply (the default
    /// pipelines N, O, E and H in one write).
    #[arg(long)]
    no_pipeline: bool,
    #[command(flatten)]
    link: LinkArgs,
}

#[derive(Subcommand)]
enum Sub {
    /// A virtual Khepera II that speaks the protocol, backed by the simulator.
    Simulate(Simulate),
}

#[derive(clap::Args)]
struct Simulate {
    #[command(flatten)]
    common: SimCommon,
    /// Emulated line rate, baud (0: none).
    #[arg(long, default_value_t = 9600)]
    baud: u32,
    /// Fault: stop answering after N commands.
    #[arg(long)]
    fault_mute_after: Option<u64>,
    /// Fault: noise on the line every N replies.
    #[arg(long)]
    fault_garbage_every: Option<u64>,
    /// Fault: echo every command before replying.
    #[arg(long)]
    fault_echo: bool,
}

/// Where the loop starts from: the body file's `dt` and `[door]`
/// (`bodies/khepera.toml`, the platform's one description).
fn defaults() -> Defaults {
    Defaults::khepera("khepera-link")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let sim = cli
        .command
        .as_ref()
        .map(|Sub::Simulate(s)| move || simulate(s));
    serving::main("khepera-link", sim, || drive(&cli))
}

fn drive(cli: &Cli) -> Result<i32, LinkError> {
    let addr = serving::address(cli.address.as_deref(), cli.baud).map_err(LinkError::Config)?;
    let light = if cli.light == "none" {
        vec![]
    } else {
        cli.light
            .split(',')
            .map(|s| s.trim().parse::<usize>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| {
                LinkError::Config(format!("--light {:?}: indices 0 to 7, or none", cli.light))
            })?
    };
    let behaviour = cli.link.behaviour().map_err(LinkError::Config)?;
    let cfg = Config {
        proximity: cli.proximity.clone(),
        light,
        collision_ir: (cli.collision_ir <= 1023).then_some(cli.collision_ir),
        max_units: cli.max_speed.clamp(1, 127),
        timeout: cli.timeout.as_secs_f64(),
        pipeline: !cli.no_pipeline,
        odometry: matches!(behaviour, operant_link::behaviour::Behaviour::Goal { .. }),
        ..Config::default()
    };
    cfg.validate().map_err(LinkError::Config)?;
    let serial = Serial {
        default_baud: 9600,
        two_stop_bits: true,
    };
    let (port, signals) = serving::open(&addr, serial)?;
    let mut robot = Khepera::new(port, cfg);
    robot
        .version()
        .map_err(|e| e.context(format!("{addr}: the robot does not answer B")))?;
    let summary = operant_link::run(&mut robot, &cli.link, &defaults(), &signals);
    Ok(operant_link::finish(&summary, &cli.link))
}

fn simulate(s: &Simulate) -> Result<(), String> {
    let c = &s.common;
    let robot = VirtualKhepera::open(c.scenario_or("khepera_cluttered"), c.seed, c.lockstep)?;
    let opts = serve::Options {
        baud: s.baud,
        faults: Faults {
            mute_after: s.fault_mute_after,
            garbage_every: s.fault_garbage_every,
            echo: s.fault_echo,
        },
    };
    let mut served = serve::Served { robot, opts };
    simulate::serve("khepera-link", c, None, &mut served)
}
