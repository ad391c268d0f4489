//! The service without the network: robots by id, each with its controller,
//! counters and watchdog; every input is bytes and the time, every output a
//! message to publish. The zenoh layer (`net`) is a thin shell around this.

use crate::messages::{Cmd, ErrorMsg, LayoutDecl, Sense, Status, TrainRequest, Training};
use operant_core::{Controller, Params, SensorLayout, Trainer, Wheels};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// How the service runs.
#[derive(Debug, Clone)]
pub struct Config {
    /// Params for new robots.
    pub params: Params,
    /// Layout for robots that declare none (None: they must declare one).
    pub default_layout: Option<(SensorLayout, Wheels)>,
    /// Frames stop for longer than this (s): one stop command, marked stale.
    pub watchdog: f64,
    /// Where learned states live (`<dir>/<robot>.json`), if anywhere.
    pub state_dir: Option<PathBuf>,
    /// At most this many robots: a frame from one more is refused with an
    /// error (bounding what stray or hostile keys can make the service hold).
    pub max_robots: usize,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            params: Params::default(),
            default_layout: Some(preset("khepera").expect("preset")),
            watchdog: 0.5,
            state_dir: None,
            max_robots: 10_000,
        }
    }
}

/// A layout preset: `khepera` (8 IR + 8 light, as the FMUs), `khepera6` (the
/// paper's six front sensors, as `operant reproduce`), `pioneer` (7 sonars).
pub fn preset(name: &str) -> Option<(SensorLayout, Wheels)> {
    let b = match name {
        "khepera" | "khepera6" => operant_sim::Body::khepera(),
        "pioneer" => operant_sim::Body::pioneer(),
        _ => return None,
    };
    let b = if name == "khepera" {
        b.all_sensors()
    } else {
        b
    };
    Some(b.layout())
}

/// One robot.
pub struct Robot {
    /// Its controller.
    pub ctl: Controller,
    frames: u64,
    malformed: u64,
    collisions: u64,
    last_seq: u64,
    last_frame: f64,
    stale: bool,
    format: Format,
    /// Section 5's protocol, while the service trains this robot, and the
    /// request that started it; no request: `control` `wander`, the
    /// protocol's get-free manoeuvre around the controller's own driving.
    trainer: Option<(Option<TrainRequest>, Trainer)>,
}

impl Robot {
    fn training(&self) -> Option<Training> {
        self.trainer.as_ref().map(|(_, t)| {
            let c = t.counts();
            Training {
                phase: t.phase(),
                node: t.node(),
                training_collisions: c.training_collisions,
                manoeuvre_contacts: c.manoeuvre_contacts,
                cycles: c.cycles,
            }
        })
    }

    /// Start (or restart) the protocol.
    fn train(&mut self, req: TrainRequest) -> Result<(), String> {
        let t =
            Trainer::new(req.config.clone(), &self.ctl, req.period).map_err(|e| e.to_string())?;
        self.trainer = Some((Some(req), t));
        Ok(())
    }

    /// Wander (or seek the frames' targets) with the get-free manoeuvre on
    /// every contact: a trainer whose training is over (`Trainer::driving`),
    /// with the protocol's defaults and a 0.1 s period.
    fn wander(&mut self) -> Result<(), String> {
        let req = TrainRequest::default();
        let t = Trainer::driving(req.config, &self.ctl, req.period).map_err(|e| e.to_string())?;
        self.trainer = Some((None, t));
        Ok(())
    }
}

/// A payload format, declared in the zenoh encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// application/json (the default).
    Json,
    /// application/cbor.
    Cbor,
}

impl Format {
    /// Decode a message.
    pub fn decode<T: serde::de::DeserializeOwned>(self, bytes: &[u8]) -> Result<T, String> {
        match self {
            Format::Json => serde_json::from_slice(bytes).map_err(|e| e.to_string()),
            // Through a JSON value: CBOR writers send 0 as an integer, and a
            // float field should take it as JSON's does.
            Format::Cbor => {
                let v: serde_json::Value =
                    ciborium::from_reader(bytes).map_err(|e| e.to_string())?;
                serde_json::from_value(v).map_err(|e| e.to_string())
            }
        }
    }

    /// Encode a message.
    pub fn encode<T: serde::Serialize>(self, value: &T) -> Result<Vec<u8>, String> {
        match self {
            Format::Json => serde_json::to_vec(value).map_err(|e| e.to_string()),
            Format::Cbor => {
                let mut out = Vec::new();
                ciborium::into_writer(value, &mut out).map_err(|e| e.to_string())?;
                Ok(out)
            }
        }
    }
}

/// What a frame produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// Publish on `cmd`.
    Cmd(Cmd),
    /// Publish on `error`.
    Error(ErrorMsg),
}

/// The service's state.
pub struct Service {
    /// Its configuration.
    pub config: Config,
    /// Robots by id.
    pub robots: BTreeMap<String, Robot>,
}

impl Service {
    /// A service with no robots yet (states in `state_dir` load on first frame).
    pub fn new(config: Config) -> Self {
        Self {
            config,
            robots: BTreeMap::new(),
        }
    }

    fn state_file(&self, robot: &str) -> Option<PathBuf> {
        self.config
            .state_dir
            .as_ref()
            .map(|d| d.join(format!("{robot}.json")))
    }

    fn make_robot(&self, id: &str, decl: Option<&LayoutDecl>) -> Result<Robot, String> {
        let saved = match self.state_file(id) {
            Some(f) if f.exists() => Some(load(&f)?),
            _ => None,
        };
        let ctl = match (saved, decl) {
            (Some(s), _) => Controller::from_snapshot(s).map_err(|e| e.to_string())?,
            (None, Some(LayoutDecl::Preset(name))) => {
                let (l, w) = preset(name).ok_or_else(|| {
                    format!("unknown layout preset {name:?} (khepera, khepera6, pioneer)")
                })?;
                Controller::new(self.config.params.clone(), l, w).map_err(|e| e.to_string())?
            }
            (None, Some(LayoutDecl::Full { layout, wheels })) => {
                Controller::new(self.config.params.clone(), layout.clone(), *wheels)
                    .map_err(|e| e.to_string())?
            }
            (None, None) => {
                let (l, w) = self.config.default_layout.clone().ok_or(
                    "no layout configured: declare one in the first frame (\"layout\": \"khepera\")",
                )?;
                Controller::new(self.config.params.clone(), l, w).map_err(|e| e.to_string())?
            }
        };
        Ok(Robot {
            ctl,
            frames: 0,
            malformed: 0,
            collisions: 0,
            last_seq: 0,
            last_frame: f64::NAN,
            stale: false,
            format: Format::Json,
            trainer: None,
        })
    }

    /// A JSON frame for `robot` at time `now` (s): a command, or an error saying why not.
    pub fn on_sense(&mut self, robot: &str, bytes: &[u8], now: f64) -> Answer {
        self.on_sense_as(robot, bytes, Format::Json, now)
    }

    /// A frame in `format`.
    pub fn on_sense_as(&mut self, robot: &str, bytes: &[u8], format: Format, now: f64) -> Answer {
        let parsed: Result<Sense, String> = format
            .decode(bytes)
            .map_err(|e| format!("not a sense frame: {e}"));
        if !self.robots.contains_key(robot) {
            if self.robots.len() >= self.config.max_robots {
                return Answer::Error(ErrorMsg {
                    seq: parsed.ok().map(|s| s.seq),
                    error: format!(
                        "robot {robot:?} refused: this service already serves {} robots \
                         (--max-robots)",
                        self.robots.len()
                    ),
                });
            }
            let decl = parsed.as_ref().ok().and_then(|s| s.layout.clone());
            match self.make_robot(robot, decl.as_ref()) {
                Ok(r) => {
                    self.robots.insert(robot.to_string(), r);
                }
                Err(e) => {
                    return Answer::Error(ErrorMsg {
                        seq: parsed.ok().map(|s| s.seq),
                        error: e,
                    });
                }
            }
        }
        let r = self.robots.get_mut(robot).expect("inserted above");
        r.format = format;
        let s = match parsed {
            Ok(s) => s,
            Err(e) => {
                r.malformed += 1;
                return Answer::Error(ErrorMsg {
                    seq: None,
                    error: e,
                });
            }
        };
        let refuse = |r: &mut Robot, error: String| {
            r.malformed += 1;
            Answer::Error(ErrorMsg {
                seq: Some(s.seq),
                error,
            })
        };
        if let Some(req) = &s.train
            && r.trainer
                .as_ref()
                .is_none_or(|(old, _)| old.as_ref() != Some(req))
            && let Err(e) = r.train(req.clone())
        {
            return refuse(r, format!("train: {e}"));
        }
        let frame = s.frame();
        let result = match (&mut r.trainer, s.explore_node) {
            (Some(_), Some(_)) => {
                return refuse(
                    r,
                    "explore_node while the service trains this robot: send one or the \
                     other (control train_off ends the protocol)"
                        .into(),
                );
            }
            (Some(_), None) if s.collision.is_none() => {
                return refuse(
                    r,
                    "collision missing: while the service trains this robot every frame \
                     must say whether it is in collision (the protocol turns on it)"
                        .into(),
                );
            }
            (Some((_, t)), None) => t
                .step(&mut r.ctl, &frame)
                .map(|x| (x.cmd, x.training_collision)),
            (None, k) => match k {
                Some(k) => r.ctl.step_node(&frame, k),
                None => r.ctl.step(&frame),
            }
            .map(|c| (c, r.ctl.diagnostics().collision_ucs)),
        };
        match result {
            Ok((c, ucs)) => {
                r.frames += 1;
                r.collisions += u64::from(ucs);
                r.last_seq = s.seq;
                r.last_frame = now;
                r.stale = false;
                let mut cmd = Cmd::from_core(s.seq, &c);
                cmd.training = r.training();
                Answer::Cmd(cmd)
            }
            Err(e) => refuse(r, e.to_string()),
        }
    }

    /// Robots whose frames stopped for longer than the watchdog timeout: one
    /// stop command each, and they are marked stale until their next frame.
    pub fn watchdog(&mut self, now: f64) -> Vec<(String, Cmd)> {
        let t = self.config.watchdog;
        self.robots
            .iter_mut()
            .filter(|(_, r)| !r.stale && r.last_frame.is_finite() && now - r.last_frame > t)
            .map(|(id, r)| {
                r.stale = true;
                (id.clone(), Cmd::stop(r.last_seq))
            })
            .collect()
    }

    /// The format `robot` last spoke (its commands go out in it).
    pub fn format_of(&self, robot: &str) -> Format {
        self.robots.get(robot).map_or(Format::Json, |r| r.format)
    }

    /// A robot's status.
    pub fn status(&self, robot: &str, now: f64) -> Option<Status> {
        self.robots.get(robot).map(|r| Status {
            robot: robot.into(),
            frames: r.frames,
            malformed: r.malformed,
            collisions: r.collisions,
            learning: r.ctl.learning(),
            last_frame_age: if r.last_frame.is_finite() {
                now - r.last_frame
            } else {
                -1.0
            },
            stale: r.stale,
            training: r.training(),
        })
    }

    /// `control` operations: `learn_on`, `learn_off`, `reset`, `save`,
    /// `load`, `train` (section 5's protocol with its defaults and a 0.1 s
    /// period; a frame's `train` field chooses its own), `wander` (the
    /// controller drives, the protocol's get-free manoeuvre on a contact) and
    /// `train_off` (either ends).
    pub fn control(&mut self, robot: &str, op: &str) -> Result<String, String> {
        let file = self.state_file(robot);
        let r = self
            .robots
            .get_mut(robot)
            .ok_or_else(|| format!("no robot {robot:?} (it appears with its first frame)"))?;
        match op {
            "learn_on" | "learn on" => r.ctl.set_learning(true),
            "learn_off" | "learn off" => r.ctl.set_learning(false),
            "reset" => r.ctl.reset(),
            "train" => r.train(TrainRequest::default())?,
            "train_off" | "train off" => r.trainer = None,
            "wander" => r.wander()?,
            "save" => {
                let f = file.ok_or("no --state-dir: nowhere to save")?;
                save(&f, &r.ctl.snapshot())?;
                return Ok(format!("saved {}", f.display()));
            }
            "load" => {
                let f = file.ok_or("no --state-dir: nowhere to load from")?;
                let learning = r.ctl.learning();
                let mut c = Controller::from_snapshot(load(&f)?).map_err(|e| e.to_string())?;
                c.set_learning(learning);
                r.ctl = c;
            }
            other => {
                return Err(format!(
                    "unknown operation {other:?} (learn_on, learn_off, reset, save, load, \
                     train, wander, train_off)"
                ));
            }
        }
        Ok(format!("{op}: ok"))
    }

    /// Save every robot's state (when a state directory is set).
    pub fn save_all(&self) -> Result<usize, String> {
        save_snapshots(&self.snapshots())
    }

    /// Every robot's state file and state, copied: a caller holding the
    /// service behind a lock writes them after releasing it, so the files'
    /// fsyncs never hold up the frames.
    pub fn snapshots(&self) -> Vec<(PathBuf, operant_core::Snapshot)> {
        self.robots
            .iter()
            .filter_map(|(id, r)| Some((self.state_file(id)?, r.ctl.snapshot())))
            .collect()
    }
}

/// Write `snapshots` (from `Service::snapshots`), each atomically.
pub fn save_snapshots(snapshots: &[(PathBuf, operant_core::Snapshot)]) -> Result<usize, String> {
    for (f, snap) in snapshots {
        save(f, snap)?;
    }
    Ok(snapshots.len())
}

pub use operant_store::{load, save};
