//! `operant-zenoh`: serve controllers over zenoh, or run a simulated robot against them.

use clap::{Parser, Subcommand};
use operant_zenoh::net::{Options, serve};
use operant_zenoh::robot::{Client, SimRobot};
use operant_zenoh::service::{Config, preset};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Parser)]
#[command(
    name = "operant-zenoh",
    version,
    about = "The operant controller as an eclipse-zenoh service."
)]
struct Cli {
    /// Key prefix.
    #[arg(long, default_value = "operant", global = true)]
    prefix: String,
    /// zenoh JSON5 configuration file.
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable).
    #[arg(long, global = true)]
    listen: Vec<String>,
    /// Endpoint to connect to: a peer or a zenohd router (repeatable).
    #[arg(long, global = true)]
    connect: Vec<String>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Serve a controller per robot (the default).
    Serve {
        /// Params file (TOML, or JSON by extension).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Layout for robots that declare none: khepera, khepera6, pioneer, or none.
        #[arg(long, default_value = "khepera")]
        layout: String,
        /// Seconds without frames before a robot gets a stop command.
        #[arg(long, default_value_t = 0.5)]
        watchdog: f64,
        /// Robots served at most; a frame from one more is answered on its error key.
        #[arg(long, default_value_t = 10_000)]
        max_robots: usize,
        /// Directory of learned states (<robot>.json), loaded on a robot's first frame.
        #[arg(long)]
        state_dir: Option<PathBuf>,
        /// Seconds between saves (0: only on exit).
        #[arg(long, default_value_t = 10.0)]
        save_every: f64,
        /// Seconds the saves on exit may take (the most recently changed first).
        #[arg(long, default_value_t = 5.0)]
        save_budget: f64,
        /// Seconds of silence after which a robot is forgotten: its state kept
        /// (saved with --state-dir, else in memory), restored on its next frame.
        #[arg(long, default_value_t = 60.0)]
        forget_after: f64,
        /// Share the robots with the other services of a fleet under this id
        /// ("" or "auto": the zenoh session's id): each robot answered by one
        /// live member, its state put on <prefix>/<robot>/snapshot every
        /// --save-every seconds and when it is let go.
        #[arg(long)]
        fleet: Option<String>,
    },
    /// Hold the fleet's shared states (<prefix>/*/snapshot) and answer gets
    /// for them: a zenoh router with a storage (run two for two copies).
    Store {
        /// Hold them in zenohd's storage manager instead (built in): the
        /// config file's plugins/storage_manager section, or a memory volume
        /// of <prefix>/*/snapshot replicated with the other routers'.
        #[arg(long)]
        storage_manager: bool,
    },
    /// Write the messages' JSON Schema files (the repo keeps them in schemas/).
    Schemas {
        /// Directory.
        #[arg(long, default_value = "schemas")]
        out: PathBuf,
    },
    /// A simulated robot: train through the service, then evaluate (prints JSON).
    SimRobot {
        /// Robot id.
        #[arg(long, default_value = "sim1")]
        robot: String,
        /// Body: khepera or pioneer (every sensor used, as the `khepera` preset).
        #[arg(long, default_value = "khepera")]
        body: String,
        /// Scenario: a built-in name or a TOML file.
        #[arg(long, default_value = "khepera_cluttered")]
        scenario: String,
        /// Seed of the start pose and noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Training collisions (section 5's protocol, run by the service).
        #[arg(long, default_value_t = 50)]
        train: u64,
        /// Evaluation steps before and after training, learning off.
        #[arg(long, default_value_t = 500)]
        eval: usize,
    },
}

fn run(cli: Cli) -> Result<(), String> {
    let o = Options {
        prefix: cli.prefix,
        config_file: cli.config,
        listen: cli.listen,
        connect: cli.connect,
    };
    match cli.command.unwrap_or(Command::Serve {
        params: None,
        layout: "khepera".into(),
        watchdog: 0.5,
        max_robots: 10_000,
        state_dir: None,
        save_every: 10.0,
        save_budget: 5.0,
        forget_after: 60.0,
        fleet: None,
    }) {
        Command::Serve {
            params,
            layout,
            watchdog,
            max_robots,
            state_dir,
            save_every,
            save_budget,
            forget_after,
            fleet,
        } => {
            let params = match params {
                Some(f) => operant_store::load_params(&f)?,
                None => operant_core::Params::default(),
            };
            let default_layout = match layout.as_str() {
                "none" => None,
                name => Some(preset(name).ok_or_else(|| format!("unknown layout {name:?}"))?),
            };
            if forget_after.is_nan() || forget_after <= 0.0 {
                return Err("--forget-after: seconds > 0 (inf: never)".into());
            }
            let fleet = fleet.map(|id| if id == "auto" { String::new() } else { id });
            if let Some(id) = fleet.as_deref().filter(|id| !id.is_empty())
                && !operant_zenoh::keys::valid_robot_id(id)
            {
                return Err(format!(
                    "--fleet {id:?}: one key chunk of letters, digits, '-', '_' or '.'"
                ));
            }
            let config = Config {
                params,
                default_layout,
                watchdog,
                state_dir,
                max_robots,
                forget_after,
                save_every,
                save_budget,
                fleet,
            };
            let quit = Arc::new(AtomicBool::new(false));
            let q = quit.clone();
            ctrlc::set_handler(move || q.store(true, Ordering::Relaxed))
                .map_err(|e| e.to_string())?;
            let running = serve(&o, config)?;
            eprintln!(
                "operant-zenoh: serving {}/*/sense (Ctrl-C to stop)",
                o.prefix
            );
            while !quit.load(Ordering::Relaxed) {
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            let n = running.stop()?;
            eprintln!("operant-zenoh: stopped, {n} state(s) saved");
            Ok(())
        }
        Command::Store { storage_manager } => {
            let quit = Arc::new(AtomicBool::new(false));
            let q = quit.clone();
            ctrlc::set_handler(move || q.store(true, Ordering::Relaxed))
                .map_err(|e| e.to_string())?;
            let wait = || {
                while !quit.load(Ordering::Relaxed) {
                    std::thread::sleep(std::time::Duration::from_millis(50));
                }
            };
            if storage_manager {
                let running = operant_zenoh::storage_manager::serve(&o)?;
                eprintln!("operant-zenoh: a router with zenoh's storage manager (Ctrl-C to stop)");
                wait();
                drop(running);
                eprintln!("operant-zenoh: store stopped");
                return Ok(());
            }
            let running = operant_zenoh::share::serve_store(&o)?;
            eprintln!(
                "operant-zenoh: a router holding {}/*/snapshot (Ctrl-C to stop)",
                o.prefix
            );
            wait();
            let n = running.storage.store.lock().map(|g| g.len()).unwrap_or(0);
            drop(running);
            eprintln!("operant-zenoh: store stopped, it held {n} robots' states");
            Ok(())
        }
        Command::Schemas { out } => {
            std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
            for (name, schema) in operant_zenoh::schemas::all() {
                let f = out.join(name);
                std::fs::write(&f, operant_zenoh::schemas::text(&schema))
                    .map_err(|e| format!("{}: {e}", f.display()))?;
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::SimRobot {
            robot,
            body,
            scenario,
            seed,
            train,
            eval,
        } => {
            let b = if body == "pioneer" {
                operant_sim::Body::pioneer()
            } else {
                operant_sim::Body::khepera()
            }
            .all_sensors();
            let sc = operant_sim::Scenario::named(&scenario)?;
            let mut c = Client::open(&o, &robot)?;
            // The explore order, each node executed until the arena's
            // diagonal is crossed: with the light CSs in the layout, the
            // brief order learns worse (docs/findings.md, "The light-noise reward").
            let config = operant_sim::training::protocol(&b, seed);
            let mut sim = SimRobot::new(b, &sc, seed, config);
            let r = evaluate_train_evaluate(&mut c, &mut sim, train, eval);
            let _ = c.control("learn_on");
            let (before, steps, after) = r?;
            println!(
                "{}",
                serde_json::json!({"robot": robot, "before": before, "training_steps": steps, "training_collisions": train, "after": after})
            );
            Ok(())
        }
    }
}

fn evaluate_train_evaluate(
    c: &mut Client,
    sim: &mut SimRobot,
    train: u64,
    eval: usize,
) -> Result<(usize, usize, usize), String> {
    c.exchange(operant_zenoh::messages::Sense {
        proximity: vec![0.0; sim.world.body.used_proximity.len()],
        light: vec![500.0; sim.world.body.used_light.len()],
        ..Default::default()
    })?;
    c.control("learn_off")?;
    let before = sim.run(c, eval)?;
    c.control("learn_on")?;
    let steps = sim.train(c, train)?;
    c.control("learn_off")?;
    let after = sim.run(c, eval)?;
    Ok((before, steps, after))
}

/// Params from TOML.
fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("operant-zenoh: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
