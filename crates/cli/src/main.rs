//! `operant`: reproduce the paper's experiments on the built-in simulator.

use clap::{Parser, Subcommand};
use operant::experiments::{self, Ctx, NAMES, Robot};
use operant::report::{self, Report};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "operant",
    version,
    about = "Chang & Gaudiano's conditioning network on simulated robots: every result of the paper, with figures."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct Common {
    /// Output directory for JSON, CSV, SVG and PNG files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Print the JSON on stdout (`-`) or write it to a file as well.
    #[arg(long, value_name = "-|FILE")]
    json: Option<String>,
    /// Trials (seeds) per experiment.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000))]
    trials: u64,
    /// Trials of Figs 12 and 13 (the wander run: 60 training collisions each).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=1000))]
    wander_trials: u64,
    /// First seed: the same seed gives the same numbers, bit for bit.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Params file (TOML, or JSON by extension); defaults otherwise.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Exit with status 2 when any bar is missed.
    #[arg(long)]
    check: bool,
    /// Use every sensor of the body (8 IR and 8 light on the Khepera), as
    /// the FMUs' controller variants do, not the paper's six front ones.
    #[arg(long)]
    all_sensors: bool,
    /// Train with the explore order (each node executed in turn, one way
    /// round the map, until a collision or the arena's diagonal crossing), the
    /// doors' protocol before the brief order with executed nodes; kept to
    /// measure against.
    #[arg(long)]
    explore: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Run every experiment for both robots and write report.md.
    Reproduce {
        #[command(flatten)]
        common: Common,
    },
    /// Run one experiment.
    Experiment {
        /// learning-curve, wander, weights, approach, multi-drive, hunger, target or sweep.
        #[arg(value_parser = clap::builder::PossibleValuesParser::new(NAMES))]
        name: String,
        /// Robot for learning-curve and weights.
        #[arg(long, value_enum, default_value_t = Robot::Khepera)]
        robot: Robot,
        #[command(flatten)]
        common: Common,
    },
    /// List the experiments and the built-in scenarios.
    List,
}

fn progress(n: u64) -> indicatif::ProgressBar {
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(n);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    }
}

fn run(names: &[&str], robots: Vec<Robot>, c: &Common, reproduce: bool) -> Result<bool, String> {
    let params = match &c.params {
        Some(p) => operant::load_params(p)?,
        None => operant_core::Params::default(),
    };
    let bar = progress(names.len() as u64);
    let b = bar.clone();
    let ctx = Ctx {
        params,
        seed: c.seed,
        trials: c.trials as usize,
        wander_trials: c.wander_trials as usize,
        robots,
        all_sensors: c.all_sensors,
        explore: c.explore,
        progress: Box::new(move |m| b.set_message(m.to_string())),
    };
    let t0 = Instant::now();
    let mut reports: Vec<Report> = Vec::new();
    for name in names {
        reports.extend(experiments::run(name, &ctx)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let compute = t0.elapsed();
    let mut files = 0;
    for r in &reports {
        files += r.write(&c.out)?.len();
    }
    let header = format!(
        "Made by `operant {}` (seed {}, {} trials per experiment) in {:.1} s of computation.",
        if reproduce { "reproduce" } else { "experiment" },
        c.seed,
        c.trials,
        compute.as_secs_f64()
    );
    if reproduce {
        let md = report::markdown(&reports, &header);
        report::write_atomic(&c.out.join("report.md"), md.as_bytes())?;
        files += 1;
    }
    let doc = if reports.len() == 1 {
        reports[0].document()
    } else {
        serde_json::Value::Object(
            reports
                .iter()
                .map(|r| (r.name.clone(), r.document()))
                .collect(),
        )
    };
    match c.json.as_deref() {
        Some("-") => println!(
            "{}",
            serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?
        ),
        Some(f) => report::write_atomic(
            std::path::Path::new(f),
            serde_json::to_string_pretty(&doc)
                .map_err(|e| e.to_string())?
                .as_bytes(),
        )?,
        None => {}
    }
    let (mut met, mut missed) = (0, Vec::new());
    for r in &reports {
        for cl in &r.claims {
            match cl.pass {
                Some(true) => met += 1,
                Some(false) => missed.push(format!("{}: {} ({})", r.title, cl.what, cl.ours)),
                None => {}
            }
        }
    }
    eprintln!(
        "{} experiment(s), {files} files in {} ({:.1} s); bars met: {met}, missed: {}",
        reports.len(),
        c.out.display(),
        t0.elapsed().as_secs_f64(),
        missed.len()
    );
    for m in &missed {
        eprintln!("  missed: {m}");
    }
    if reproduce {
        eprintln!("report: {}", c.out.join("report.md").display());
    }
    Ok(missed.is_empty())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Reproduce { common } => {
            run(&NAMES, vec![Robot::Khepera, Robot::Pioneer], common, true)
                .map(|ok| ok || !common.check)
        }
        Command::Experiment {
            name,
            robot,
            common,
        } => run(&[name.as_str()], vec![*robot], common, false).map(|ok| ok || !common.check),
        Command::List => {
            println!("experiments: {}", NAMES.join(", "));
            println!(
                "scenarios: {}",
                operant_sim::Scenario::builtin_names()
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(true)
        }
    };
    match result {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::from(2),
        Err(e) => {
            eprintln!("operant: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
