//! `ros2-link`: drive a ROS 2 robot (rmw_zenoh or zenoh-bridge-ros2dds)
//! with the learning controller; `simulate` serves a ROS 2 robot and
//! `router` a zenoh router (rmw_zenohd's part) for machines without ROS.

use clap::{Parser, Subcommand};
use operant_link::{Defaults, LinkArgs, LinkError, Signals, serving};
use ros2_link::keys::Mapping;
use ros2_link::mapping::Bins;
use ros2_link::net::{NetOptions, Ros2Node, ZenohWire};
use ros2_link::robot::{Config, Ros2Robot, Sensors};
use ros2_link::simulate::{Laser, Served, VirtualRobot};
use ros2_link::type_hash::Distro;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "ros2-link",
    version,
    about = "Drive a ROS 2 robot over zenoh (rmw_zenoh or zenoh-bridge-ros2dds) with the operant learning controller, no ROS installed",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Sub>,
    #[command(flatten)]
    ros: RosArgs,
    /// LaserScan topic (binned into --scan-bins CSs over --fov).
    #[arg(long, default_value = "scan")]
    scan: String,
    /// CSs from the scan.
    #[arg(long, default_value_t = 7)]
    scan_bins: usize,
    /// The scan's field of view used, degrees, centred ahead.
    #[arg(long, default_value_t = 180.0)]
    fov: f64,
    /// Range topics instead of a scan, one CS each (repeatable).
    #[arg(long = "range", value_name = "TOPIC")]
    ranges: Vec<String>,
    /// Range that maps to "nothing near", m (the CSs' full scale).
    #[arg(long, default_value_t = operant_link::platform::pioneer().range_full_scale_mm() / 1000.0)]
    max_range: f64,
    /// A CS at or below this range is a collision, m (0: only --bumper).
    #[arg(long, default_value_t = operant_link::platform::pioneer().range_min_mm() / 1000.0)]
    min_range: f64,
    /// A std_msgs/Bool bumper topic: true is a collision.
    #[arg(long)]
    bumper: Option<String>,
    /// A nav_msgs/Odometry topic: the pose `goal` steers by.
    #[arg(long)]
    odom: Option<String>,
    /// The Twist topic commands go to.
    #[arg(long, default_value = "cmd_vel")]
    cmd_vel: String,
    /// Track width the controller drives with, m.
    #[arg(long, default_value_t = operant_link::platform::pioneer().wheel_base)]
    track: f64,
    /// Forward speed, m/s.
    #[arg(long, default_value_t = operant_link::platform::pioneer().cruise_speed)]
    cruise: f64,
    /// Largest linear.x, m/s (a faster command is scaled down, curvature kept).
    #[arg(long, default_value_t = operant_link::platform::pioneer().max_wheel_speed)]
    max_speed: f64,
    /// Largest angular.z, rad/s.
    #[arg(long, default_value_t = 2.5)]
    max_turn: f64,
    /// Seconds without a sensor message before the link stops (exit 1).
    #[arg(long, default_value_t = 2.0)]
    sensor_timeout: f64,
    /// Seconds without the zenoh router, once connected, before the link stops.
    #[arg(long, default_value_t = 1.0)]
    router_timeout: f64,
    /// The node's name in the ROS graph.
    #[arg(long, default_value = "operant")]
    node_name: String,
    #[command(flatten)]
    link: LinkArgs,
}

/// How the link or the simulated robot meets ROS 2 on zenoh.
#[derive(clap::Args)]
struct RosArgs {
    /// Key mapping: rmw (rmw_zenoh) or bridge (zenoh-bridge-ros2dds).
    #[arg(long, default_value = "rmw", value_parser = ["rmw", "bridge"])]
    mapping: String,
    /// ROS 2 distribution: humble, iron, jazzy, kilted or rolling (type hashes, Range's fields).
    #[arg(long, default_value = "jazzy")]
    ros_distro: Distro,
    /// ROS_DOMAIN_ID (default: the environment's, else 0).
    #[arg(long, env = "ROS_DOMAIN_ID", default_value_t = 0)]
    domain_id: u32,
    /// The bridge's namespace (--mapping bridge).
    #[arg(long, default_value = "")]
    bridge_namespace: String,
    /// The node's namespace: relative topic names resolve in it.
    #[arg(long, default_value = "/")]
    namespace: String,
    /// Zenoh endpoint to connect to (repeatable; default rmw_zenoh's router).
    #[arg(long, default_value = "tcp/localhost:7447")]
    connect: Vec<String>,
    /// Zenoh endpoint to listen on (repeatable).
    #[arg(long, default_value = "tcp/localhost:0")]
    listen: Vec<String>,
    /// A zenoh session configuration (JSON5), as rmw_zenoh's ZENOH_SESSION_CONFIG_URI.
    #[arg(long, env = "ZENOH_SESSION_CONFIG_URI")]
    session_config: Option<PathBuf>,
}

impl RosArgs {
    fn mapping(&self) -> Mapping {
        if self.mapping == "bridge" {
            Mapping::Bridge {
                namespace: self.bridge_namespace.clone(),
                distro: self.ros_distro,
            }
        } else {
            Mapping::RmwZenoh {
                domain: self.domain_id,
                distro: self.ros_distro,
            }
        }
    }

    fn net(&self, router: Option<&str>) -> NetOptions {
        NetOptions {
            connect: self.connect.clone(),
            listen: match router {
                Some(r) => vec![r.to_string()],
                None => self.listen.clone(),
            },
            config: self.session_config.clone(),
            router: router.is_some(),
        }
    }

    /// A topic name resolved in the namespace (absolute names stay).
    fn resolve(&self, topic: &str) -> String {
        if topic.starts_with('/') {
            return topic.to_string();
        }
        match self.namespace.trim_matches('/') {
            "" => format!("/{topic}"),
            ns => format!("/{ns}/{topic}"),
        }
    }
}

#[derive(Subcommand)]
enum Sub {
    /// A ROS 2 robot on zenoh: the simulator's Pioneer with a laser
    /// (`/scan`, `/odom`, `/bumper`, `/cmd_vel`).
    Simulate(SimArgs),
    /// The keys and type hashes of the messages spoken, as JSON (for a
    /// robot's configuration, or to check a distribution).
    Keys {
        #[command(flatten)]
        ros: RosArgs,
    },
    /// A zenoh router (what rmw_zenohd is) on ENDPOINT, until SIGINT or SIGTERM.
    Router {
        /// Where to listen.
        #[arg(long, default_value = "tcp/localhost:7447")]
        listen: String,
    },
}

#[derive(clap::Args)]
struct SimArgs {
    #[command(flatten)]
    ros: RosArgs,
    /// Each Twist advances one 100 ms period (deterministic; for tests).
    #[arg(long)]
    lockstep: bool,
    /// Be the zenoh router too, listening on ENDPOINT (e.g. tcp/127.0.0.1:7447).
    #[arg(long, value_name = "ENDPOINT")]
    router: Option<String>,
    /// Scenario: a built-in name or a TOML file.
    #[arg(long, default_value = "pioneer_lab")]
    scenario: String,
    /// Seed of the start pose and the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the ground truth as JSON on exit.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Fault: publish nothing after N steps (stale scans).
    #[arg(long, value_name = "N")]
    fault_silent_after: Option<u64>,
}

/// Where the loop starts from: the body file's `dt` and `[door]`
/// (`bodies/pioneer.toml`, the platform's one description).
fn defaults() -> Defaults {
    Defaults::pioneer("ros2-link")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match &cli.command {
        Some(Sub::Simulate(s)) => serving::exit_code("ros2-link simulate", simulate(s)),
        Some(Sub::Router { listen }) => serving::exit_code("ros2-link router", router(listen)),
        Some(Sub::Keys { ros }) => serving::exit_code("ros2-link keys", keys(ros)),
        None => serving::main("ros2-link", None::<fn() -> Result<(), String>>, || {
            drive(&cli)
        }),
    }
}

fn drive(cli: &Cli) -> Result<i32, LinkError> {
    let cfgerr = LinkError::Config;
    let behaviour = cli.link.behaviour().map_err(cfgerr)?;
    if matches!(behaviour, operant_link::behaviour::Behaviour::Goal { .. }) && cli.odom.is_none() {
        return Err(LinkError::Config(
            "goal steers by odometry: give --odom TOPIC".into(),
        ));
    }
    if !(cli.fov > 0.0 && cli.fov <= 360.0) {
        return Err(LinkError::Config("--fov: degrees in (0, 360]".into()));
    }
    let sensors = if cli.ranges.is_empty() {
        Sensors::Scan {
            topic: cli.ros.resolve(&cli.scan),
            bins: Bins {
                n: cli.scan_bins,
                fov: cli.fov.to_radians(),
            },
        }
    } else {
        Sensors::Ranges(cli.ranges.iter().map(|t| cli.ros.resolve(t)).collect())
    };
    let mapping = cli.ros.mapping();
    let cfg = Config {
        sensors,
        max_range: cli.max_range,
        min_range: cli.min_range,
        bumper: cli.bumper.as_deref().map(|t| cli.ros.resolve(t)),
        odom: cli.odom.as_deref().map(|t| cli.ros.resolve(t)),
        range_variance: mapping.distro().range_has_variance(),
        track: cli.track,
        cruise: cli.cruise,
        max_speed: cli.max_speed,
        max_turn: cli.max_turn,
        sensor_timeout: cli.sensor_timeout,
        lockstep: cli.link.free_run,
        sensor_wait: 0.2,
    };
    cfg.check()?;
    let signals = Signals::install()?;
    let mut node = Ros2Node::open(
        &cli.ros.net(None),
        mapping,
        &cli.ros.namespace,
        &cli.node_name,
    )
    .map_err(LinkError::Remote)?;
    node.router_timeout = cli.router_timeout;
    let wire = ZenohWire::open(node, &cli.ros.resolve(&cli.cmd_vel), &cfg.subscriptions())
        .map_err(LinkError::Config)?;
    let mut robot = Ros2Robot::new(wire, cfg)?;
    let summary = operant_link::run(&mut robot, &cli.link, &defaults(), &signals);
    eprintln!(
        "ros2-link: {} Twists sent, {} malformed messages{}",
        robot.sent,
        robot.malformed,
        robot
            .last_error
            .as_deref()
            .map(|e| format!(" (the last: {e})"))
            .unwrap_or_default()
    );
    Ok(operant_link::finish(&summary, &cli.link))
}

fn simulate(s: &SimArgs) -> Result<(), String> {
    let mut robot = VirtualRobot::open(&s.scenario, s.seed, Laser::default())?;
    let signals = Signals::install().map_err(|e| e.to_string())?;
    let mut served = Served::open(
        &s.ros.net(s.router.as_deref()),
        s.ros.mapping(),
        &s.ros.namespace,
    )?;
    match &s.router {
        Some(r) => serving::say(&format!("router {r}")),
        None => serving::say(&format!("peer {}", s.ros.connect.join(","))),
    }
    let r = served.run(&mut robot, s.lockstep, s.fault_silent_after, &|| {
        signals.raised()
    });
    served.close();
    let t = &robot.truth;
    eprintln!(
        "ros2-link simulate: {} steps, {} in contact, {} Twists ({} without attachment, {} out of sequence, {} malformed)",
        t.steps, t.contact_steps, t.twists, t.without_attachment, t.out_of_sequence, t.malformed
    );
    if let Some(p) = &s.stats {
        let text = serde_json::to_vec_pretty(t).map_err(|e| e.to_string())?;
        operant_store::write_atomic(p, &text)?;
    }
    r
}

/// Every message type's hash and its key on a topic of the same name.
fn keys(ros: &RosArgs) -> Result<(), String> {
    use ros2_link::msgs::{Bool, LaserScan, Message, Odometry, Twist};
    let m = ros.mapping();
    let mut out = serde_json::Map::new();
    for (ty, topic) in [
        (Twist::TYPE, "cmd_vel"),
        (LaserScan::TYPE, "scan"),
        ("sensor_msgs/msg/Range", "range"),
        (Odometry::TYPE, "odom"),
        (Bool::TYPE, "bumper"),
    ] {
        out.insert(
            ty.to_string(),
            serde_json::json!({
                "hash": m.distro().type_hash(ty)?,
                "key": m.topic_key(&ros.resolve(topic), ty)?,
            }),
        );
    }
    serving::say(&serde_json::Value::Object(out).to_string());
    Ok(())
}

fn router(listen: &str) -> Result<(), String> {
    let signals = Signals::install().map_err(|e| e.to_string())?;
    let o = NetOptions {
        connect: vec![],
        listen: vec![listen.to_string()],
        config: None,
        router: true,
    };
    let session = zenoh::open(ros2_link::net::config(&o)?)
        .wait()
        .map_err(|e| format!("zenoh: {e}"))?;
    serving::say(&format!("router {listen}"));
    while !signals.raised() {
        std::thread::sleep(Duration::from_millis(50));
    }
    session.close().wait().map_err(|e| e.to_string())
}

use zenoh::Wait as _;
