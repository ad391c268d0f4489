//! `khepera-link`: drive a Khepera with the learning controller, or serve a
//! virtual one (`khepera-link simulate`).

use clap::{Parser, Subcommand};
use khepera_link::robot::{Config, Khepera};
use khepera_link::serve::{self, Faults};
use khepera_link::virtual_robot::VirtualKhepera;
use operant_link::transport::{self, Serial};
use operant_link::{Defaults, LinkArgs, LinkError, Signals, serving};
use serialport::SerialPort as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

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
    Simulate(SimArgs),
}

#[derive(clap::Args)]
struct SimArgs {
    /// Serve on a new pty (its path is printed as `pty PATH`).
    #[arg(long, conflicts_with = "tcp")]
    pty: bool,
    /// Serve on TCP: PORT (on 127.0.0.1) or HOST:PORT; printed as `tcp HOST:PORT`.
    #[arg(long)]
    tcp: Option<String>,
    /// Emulated line rate, baud (0: none).
    #[arg(long, default_value_t = 9600)]
    baud: u32,
    /// Each D command advances the world one period (deterministic; for tests),
    /// instead of the world running in real time.
    #[arg(long)]
    lockstep: bool,
    /// Scenario: a built-in name or a TOML file.
    #[arg(long, default_value = "khepera_cluttered")]
    scenario: String,
    /// Seed of the start pose and the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the ground truth (steps, contact steps, last command) as JSON on exit.
    #[arg(long)]
    stats: Option<PathBuf>,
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

const DEFAULTS: Defaults = Defaults {
    name: "khepera-link",
    period: Duration::from_millis(100),
    // The longest backing of explore's get-free manoeuvre: a body diameter (70 mm).
    escape_back: 0.07,
    // About the time to cross a 0.6 m x 0.6 m arena's diagonal at 4 cm/s.
    node_time: 1.0,
    // Turns in place at the simulator's (`operant_sim::training::SIM_TURN_SPEED`): at 1 the trained robot missed the goal test's goal from 2 of 4 training seeds, at 2 from none.
    turn_speed: 2.0,
};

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
    let summary = operant_link::run(&mut robot, &cli.link, &DEFAULTS, &signals);
    Ok(operant_link::finish(&summary, &cli.link))
}

fn simulate(s: &SimArgs) -> Result<(), String> {
    let scenario = operant_sim::Scenario::named(&s.scenario)?;
    let mut robot = VirtualKhepera::new(&scenario, s.seed, s.lockstep);
    let opts = serve::Options {
        baud: s.baud,
        faults: Faults {
            mute_after: s.fault_mute_after,
            garbage_every: s.fault_garbage_every,
            echo: s.fault_echo,
        },
    };
    let signals = Signals::install().map_err(|e| e.to_string())?;
    let stop = || signals.raised();
    let epoch = Instant::now();
    let robot_start = robot.truth.start_pose;
    let result = if let Some(t) = &s.tcp {
        serving::serve_tcp(
            "khepera-link simulate",
            t,
            false,
            &|| print_start(&robot_start),
            &stop,
            &mut |p| serve::session(p, &mut robot, &opts, epoch, &stop),
        )
    } else if s.pty {
        let (master, slave) = serialport::TTYPort::pair().map_err(|e| format!("pty: {e}"))?;
        let name = slave.name().unwrap_or_default();
        serving::say(&format!("pty {name}"));
        print_start(&robot_start);
        let mut p = transport::from_serial(Box::new(master), "pty");
        // The slave stays open here so the master never reads end-of-file
        // between clients.
        let r =
            serve::session(p.as_mut(), &mut robot, &opts, epoch, &stop).map_err(|e| e.to_string());
        drop(slave);
        r
    } else {
        Err("give --pty or --tcp PORT".into())
    };
    eprintln!(
        "khepera-link simulate: {} steps, {} in contact, {} commands, {} malformed; last command {:?}",
        robot.truth.steps,
        robot.truth.contact_steps,
        robot.truth.commands,
        robot.truth.malformed,
        robot.truth.last_command
    );
    if let Some(p) = &s.stats {
        let text = serde_json::to_vec_pretty(&robot.truth).map_err(|e| e.to_string())?;
        operant_store::write_atomic(p, &text)?;
    }
    result
}

/// The second line a test or a user reads: where the odometry's origin is.
fn print_start(start: &[f64; 3]) {
    let [x, y, th] = *start;
    serving::say(&format!(
        "start {x:.4} {y:.4} {th:.4} (true pose, m m rad: the odometry's origin)"
    ));
}
