//! The control loop every link runs: read a frame, plan the behaviour's
//! cycle, step the controller, drive, at a set period; save the learned
//! state; and whatever ends the loop (the end of the run, Ctrl-C, SIGTERM,
//! a link error, a timeout), send a stop last and say why.

use crate::LinkError;
use crate::behaviour::{Plan, State};
use crate::brain::{Brain, TrainSpec};
use crate::options::LinkArgs;
use crate::robot::{Reading, Robot};
use crate::stats::{Series, Summary};
use operant_core::{Controller, MotorCommand, Params, Phase, SensorFrame, Trainer, TrainingConfig};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Each link's defaults for what depends on the robot's size and speed.
#[derive(Debug, Clone, Copy)]
pub struct Defaults {
    /// The link binary's name, for messages.
    pub name: &'static str,
    /// Control period.
    pub period: Duration,
    /// Explore: the longest backing after a collision, m (the simulator's:
    /// a body diameter); the sensed manoeuvre stops sooner once clear.
    pub escape_back: f64,
    /// Explore: seconds a node stays on without a collision.
    pub node_time: f64,
    /// Explore: wheel speed of the turns in place, in cruise speeds.
    pub turn_speed: f64,
}

impl Defaults {
    /// A link's defaults from a platform (its body file): its control
    /// period `dt` and its `[door]`.
    pub fn of(name: &'static str, p: &crate::platform::Platform) -> Self {
        Self {
            name,
            period: Duration::from_secs_f64(p.dt),
            escape_back: p.door.escape_back,
            node_time: p.door.node_time,
            turn_speed: p.door.turn_speed,
        }
    }

    /// A Khepera II's (`bodies/khepera.toml`).
    pub fn khepera(name: &'static str) -> Self {
        Self::of(name, crate::platform::khepera())
    }

    /// A Pioneer 1's, and a Pioneer-sized rover's (`bodies/pioneer.toml`).
    pub fn pioneer(name: &'static str) -> Self {
        Self::of(name, crate::platform::pioneer())
    }
}

/// Why the loop ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Cause {
    /// `--steps`, `--collisions` or the goal: a normal exit.
    Finished(String),
    /// SIGINT (Ctrl-C).
    Interrupted,
    /// SIGTERM.
    Terminated,
    /// The link failed.
    Error(LinkError),
}

impl Cause {
    /// The process exit code: 0 for a normal exit, 130 and 143 for the
    /// signals (128 + signal number, the shell's convention), 2 for a
    /// configuration error, 1 for a link failure.
    pub fn exit_code(&self) -> i32 {
        match self {
            Cause::Finished(_) => 0,
            Cause::Interrupted => 130,
            Cause::Terminated => 143,
            Cause::Error(LinkError::Config(_)) => 2,
            Cause::Error(_) => 1,
        }
    }
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cause::Finished(m) => write!(f, "finished: {m}"),
            Cause::Interrupted => write!(f, "interrupted (SIGINT)"),
            Cause::Terminated => write!(f, "terminated (SIGTERM)"),
            Cause::Error(e) => write!(f, "{e}"),
        }
    }
}

/// SIGINT and SIGTERM as flags the loop polls (no work in the handler).
pub struct Signals {
    int: Arc<AtomicBool>,
    term: Arc<AtomicBool>,
}

impl Signals {
    /// Register the handlers.
    pub fn install() -> Result<Self, LinkError> {
        let (int, term) = (
            Arc::new(AtomicBool::new(false)),
            Arc::new(AtomicBool::new(false)),
        );
        for (sig, flag) in [
            (signal_hook::consts::SIGINT, &int),
            (signal_hook::consts::SIGTERM, &term),
        ] {
            signal_hook::flag::register(sig, Arc::clone(flag))
                .map_err(|e| LinkError::Config(format!("signal handler: {e}")))?;
        }
        Ok(Self { int, term })
    }

    /// Flags not tied to process signals (tests).
    pub fn none() -> Self {
        Self {
            int: Arc::new(AtomicBool::new(false)),
            term: Arc::new(AtomicBool::new(false)),
        }
    }

    /// The interrupt flag, to raise from elsewhere.
    pub fn interrupt_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.int)
    }

    /// True once SIGINT or SIGTERM arrived.
    pub fn raised(&self) -> bool {
        self.pending().is_some()
    }

    fn pending(&self) -> Option<Cause> {
        if self.int.load(Ordering::Relaxed) {
            Some(Cause::Interrupted)
        } else if self.term.load(Ordering::Relaxed) {
            Some(Cause::Terminated)
        } else {
            None
        }
    }
}

/// Build the controller the options ask for: `--weights` when the file
/// exists (its layout must be this robot's), else fresh from `--params`.
pub fn embedded(robot: &dyn Robot, args: &LinkArgs) -> Result<Controller, LinkError> {
    let (layout, wheels) = robot.layout();
    if let Some(w) = &args.weights
        && w.exists()
    {
        let s = operant_store::load(w).map_err(LinkError::Config)?;
        if s.layout != layout {
            return Err(LinkError::Config(format!(
                "{}: learned with {} proximity and {} light CSs of other polarities; this robot has {} and {}",
                w.display(),
                s.layout.proximity.len(),
                s.layout.light.len(),
                layout.proximity.len(),
                layout.light.len()
            )));
        }
        return Controller::from_snapshot(s)
            .map_err(|e| LinkError::Config(format!("{}: {e}", w.display())));
    }
    let params = match &args.params {
        Some(p) => operant_store::load_params(p).map_err(LinkError::Config)?,
        None => Params::default(),
    };
    Controller::new(params, layout, wheels).map_err(|e| LinkError::Config(e.to_string()))
}

/// The brain the options ask for.
pub fn brain(robot: &dyn Robot, args: &LinkArgs) -> Result<Brain, LinkError> {
    if args.zenoh {
        #[cfg(feature = "zenoh")]
        {
            if args.weights.is_some() {
                return Err(LinkError::Config(
                    "--weights with --zenoh: the service keeps the learned state (its --state-dir)"
                        .into(),
                ));
            }
            let params = match &args.params {
                Some(p) => operant_store::load_params(p).map_err(LinkError::Config)?,
                None => Params::default(),
            };
            let (layout, wheels) = robot.layout();
            let o = args.zenoh_options();
            let r = crate::remote::Remote::open(
                &o,
                &args.robot_id,
                layout,
                wheels,
                params.nodes,
                Duration::from_secs(2),
            )?;
            return Ok(Brain::Remote(Box::new(r)));
        }
        #[cfg(not(feature = "zenoh"))]
        return Err(LinkError::Config(
            "--zenoh: this build has no zenoh (feature `zenoh`)".into(),
        ));
    }
    Ok(Brain::Embedded(Box::new(embedded(robot, args)?)))
}

/// Run the loop until something ends it; the robot is stopped on the way out.
pub fn run(robot: &mut dyn Robot, args: &LinkArgs, d: &Defaults, signals: &Signals) -> Summary {
    let behaviour = args.behaviour().map_err(LinkError::Config);
    let mut brain = behaviour.clone().and_then(|_| brain(robot, args));
    if let Ok(b) = &mut brain
        && let Err(e) = b.set_learning(args.learn)
    {
        brain = Err(e);
    }
    let mut s = Summary {
        link: d.name.into(),
        behaviour: args.behaviour.join(" "),
        learning: args.learn,
        cycles: 0,
        period: Default::default(),
        busy: Default::default(),
        collision_cycles: 0,
        collision_events: 0,
        training_collisions: 0,
        manoeuvre_contacts: 0,
        wire: Default::default(),
        bytes_per_cycle: 0.0,
        cause: String::new(),
        notes: Vec::new(),
        exit_code: 0,
    };
    let cause = match (behaviour, brain) {
        (Ok(b), Ok(mut brain)) => {
            let c = cycles(robot, &mut brain, b, args, d, signals, &mut s);
            // With learning off the file is an evaluation's input, left as it was.
            if let Some(w) = &args.weights
                && args.learn
                && let Some(snap) = brain.snapshot()
                && let Err(e) = operant_store::save(w, &snap)
            {
                eprintln!("{}: could not save {}: {e}", d.name, w.display());
            }
            c
        }
        (Err(e), _) | (_, Err(e)) => Cause::Error(e),
    };
    // The fail-safe: whatever ended the loop, a stop goes out last.
    let stopped = robot.stop();
    s.wire = robot.counters();
    s.notes = robot.notes();
    s.bytes_per_cycle = if s.cycles > 0 {
        (s.wire.bytes_out + s.wire.bytes_in) as f64 / s.cycles as f64
    } else {
        0.0
    };
    s.exit_code = cause.exit_code();
    s.cause = match &stopped {
        Ok(()) => format!("{cause}; stop sent"),
        Err(e) => format!("{cause}; the stop could not be confirmed: {e}"),
    };
    if stopped.is_err() && s.exit_code == 0 {
        s.exit_code = 1;
    }
    s
}

fn cycles(
    robot: &mut dyn Robot,
    brain: &mut Brain,
    behaviour: crate::behaviour::Behaviour,
    args: &LinkArgs,
    d: &Defaults,
    signals: &Signals,
    s: &mut Summary,
) -> Cause {
    let period = args.period.unwrap_or(d.period);
    let (_, wheels) = robot.layout();
    let tick = period.as_secs_f64().max(1e-3);
    let speed = wheels.cruise_speed.abs().max(1e-3);
    let back = args.escape_back.unwrap_or(d.escape_back) / speed;
    let spec = TrainSpec {
        config: TrainingConfig {
            back_max: back,
            back_time: back,
            rear: robot.rear_css(),
            turn_speed: args.turn_speed.unwrap_or(d.turn_speed),
            seed: args.seed,
            node_time: args.node_time.unwrap_or(d.node_time),
            ..TrainingConfig::default()
        },
        period: tick,
    };
    let mut trainer = None;
    // `wander` and `goal` get free as training does: a trainer whose training
    // is over, with a controller of the robot's layout it only reads the
    // layout and wheels of (the brain, here or remote, drives).
    let mut unstuck = if args.no_unstuck {
        None
    } else {
        let (layout, wheels) = robot.layout();
        let shadow = Controller::new(Params::default(), layout, wheels)
            .map_err(|e| LinkError::Config(e.to_string()));
        match shadow.and_then(|c| {
            Trainer::driving(spec.config.clone(), &c, spec.period)
                .map(|t| (t, c))
                .map_err(|e| LinkError::Config(e.to_string()))
        }) {
            Ok(u) => Some(u),
            Err(e) => return Cause::Error(e),
        }
    };
    let mut state = State::new(behaviour, args.goal_tolerance);
    let mut reading = Reading::default();
    let mut frame = SensorFrame::default();
    let (mut periods, mut busy) = (Series::default(), Series::default());
    let (mut last_collision, mut last_seen) = (false, false);
    let mut last_save = Instant::now();
    let mut cycle_start = Instant::now();
    let mut previous_start: Option<Instant> = None;
    let cause = loop {
        if let Some(c) = signals.pending() {
            break c;
        }
        if let Some(n) = args.steps
            && s.cycles >= n
        {
            break Cause::Finished(format!("{n} cycles"));
        }
        if let Some(n) = args.collisions
            && s.training_collisions >= n
        {
            break Cause::Finished(format!("{n} collisions"));
        }
        if let Some(p) = previous_start {
            periods.push(cycle_start.duration_since(p).as_secs_f64());
        }
        previous_start = Some(cycle_start);
        if let Err(e) = robot.read(&mut reading) {
            break Cause::Error(e);
        }
        s.cycles += 1;
        s.collision_cycles += u64::from(reading.collision);
        s.collision_events += u64::from(reading.collision && !last_collision);
        last_collision = reading.collision;
        frame.proximity.clone_from(&reading.proximity);
        frame.light.clone_from(&reading.light);
        frame.collision = reading.collision;
        let wheels_out = match state.plan(&reading) {
            Err(e) => break Cause::Error(LinkError::Config(e)),
            Ok(Plan::Done) => break Cause::Finished("goal reached".into()),
            Ok(Plan::Train) => {
                frame.target_angle = 0.0;
                match brain.train(&frame, &spec, &mut trainer) {
                    Ok(t) => {
                        s.training_collisions += u64::from(t.training_collision);
                        s.manoeuvre_contacts += u64::from(t.manoeuvre_contact);
                        (t.cmd.left, t.cmd.right)
                    }
                    Err(e) => break Cause::Error(e),
                }
            }
            Ok(Plan::Control { target_angle }) => {
                frame.target_angle = target_angle;
                // While the get-free manoeuvre runs the controller is not stepped.
                let free = unstuck.as_ref().is_none_or(|u| u.0.phase() == Phase::Done);
                let c = if free {
                    match brain.step(&frame) {
                        Ok(c) => c,
                        Err(e) => break Cause::Error(e),
                    }
                } else {
                    // The manoeuvre's own wheels replace it below.
                    crate::brain::Command {
                        left: 0.0,
                        right: 0.0,
                        omega: 0.0,
                        collision_ucs: Some(false),
                    }
                };
                let ucs = free && c.collision_ucs.unwrap_or(frame.collision && !last_seen);
                // With learning off a UCS teaches nothing: not a training collision.
                s.training_collisions += u64::from(ucs && s.learning);
                last_seen = frame.collision;
                match unstuck.as_mut() {
                    // Getting unstuck is a behaviour: a stall or a touch runs
                    // the training protocol's get-free manoeuvre.
                    Some((t, shadow)) => {
                        let cmd = MotorCommand {
                            omega: c.omega,
                            wheel_left: c.left,
                            wheel_right: c.right,
                            ..MotorCommand::default()
                        };
                        match t.drive(shadow, &frame, cmd) {
                            Ok(step) => {
                                s.manoeuvre_contacts += u64::from(step.manoeuvre_contact);
                                (step.cmd.wheel_left, step.cmd.wheel_right)
                            }
                            Err(e) => break Cause::Error(LinkError::Config(e.to_string())),
                        }
                    }
                    None => (c.left, c.right),
                }
            }
        };
        let sent = if args.dry_run {
            use std::io::Write;
            let mut o = std::io::stdout();
            let _ = writeln!(o, "{}", robot.describe_drive(wheels_out.0, wheels_out.1));
            robot.idle()
        } else {
            robot.drive(wheels_out.0, wheels_out.1)
        };
        if let Err(e) = sent {
            break Cause::Error(e);
        }
        if args.save_every > 0.0
            && args.learn
            && last_save.elapsed().as_secs_f64() >= args.save_every
            && let (Some(w), Some(snap)) = (&args.weights, brain.snapshot())
        {
            if let Err(e) = operant_store::save(w, &snap) {
                eprintln!("{}: could not save {}: {e}", d.name, w.display());
            }
            last_save = Instant::now();
        }
        busy.push(cycle_start.elapsed().as_secs_f64());
        if !args.free_run {
            let due = cycle_start + period;
            // Sleep in short slices so a signal ends the wait promptly.
            let mut idle = Ok(());
            while let Some(left) = due.checked_duration_since(Instant::now()) {
                if left.is_zero() || signals.pending().is_some() {
                    break;
                }
                std::thread::sleep(left.min(Duration::from_millis(10)));
                idle = robot.idle();
                if idle.is_err() {
                    break;
                }
            }
            if let Err(e) = idle {
                break Cause::Error(e);
            }
        }
        cycle_start = Instant::now();
    };
    s.period = periods.timing();
    s.busy = busy.timing();
    cause
}
