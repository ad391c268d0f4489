//! The service without the network: robots by id, each with its controller,
//! counters and watchdog; every input is bytes and the time, every output a
//! message to publish. The zenoh layer (`net`) is a thin shell around this.

use crate::fleet::Fleet;
use operant_core::{Controller, Params, SensorLayout, Trainer, Wheels};
pub use operant_zenoh_wire::Format;
use operant_zenoh_wire::messages::{
    Cmd, ErrorMsg, LayoutDecl, Sense, SharedState, Status, TrainRequest, Training,
};
use std::collections::{BTreeMap, HashMap};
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
    /// At most this many live robots: a frame from one more is refused with
    /// an error (bounding what stray or hostile keys can make the service hold).
    pub max_robots: usize,
    /// A robot silent for longer than this (s) is forgotten: its state kept
    /// as a snapshot (and saved, with a state directory) and its controller
    /// dropped, restored on its next frame. Infinite: never.
    pub forget_after: f64,
    /// Seconds between saves of every robot's state (0: only on exit).
    pub save_every: f64,
    /// Seconds the saves on the way out may take at most (the most
    /// recently changed states first; the rest keep their last save).
    pub save_budget: f64,
    /// Share the robots with the other services of a fleet, under this
    /// fleet id (empty: the zenoh session's id); None: standalone, every
    /// robot's frames answered here. See [`crate::fleet`].
    pub fleet: Option<String>,
}

/// How long a robot's new owner waits for its old owner, alive, to let it
/// go (s); past it the new owner takes the robot from its last shared state
/// (an old owner that never saw the change then drops its copy when it
/// sees the newer one, [`Service::on_shared`]).
pub const HANDOFF_WAIT: f64 = 1.5;

/// How far behind a hand-off's last seq a frame may be and still count as
/// answered by the old owner (5 s at 20 Hz); a robot whose seq started
/// again from 0 after a restart is answered.
pub const HANDED_SEQS: u64 = 100;

impl Default for Config {
    fn default() -> Self {
        Self {
            params: Params::default(),
            default_layout: Some(preset("khepera").expect("preset")),
            watchdog: 0.5,
            state_dir: None,
            max_robots: 10_000,
            forget_after: 60.0,
            save_every: 10.0,
            save_budget: 5.0,
            fleet: None,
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
    /// Restored from a hand-off: the last seq its old owner answered.
    handed: Option<u64>,
    last_frame: f64,
    /// When anything (a frame, parsed or not) last came for it.
    seen: f64,
    /// `frames` at the last save (equal: nothing new to save).
    saved_frames: u64,
    /// `frames` when its state was last shared with the fleet.
    shared_frames: u64,
    stale: bool,
    format: Format,
    /// Section 5's protocol, while the service trains this robot, and the
    /// request that started it; no request: `control` `wander`, the
    /// protocol's get-free manoeuvre around the controller's own driving.
    trainer: Option<(Option<TrainRequest>, Trainer)>,
    /// The command that answered `last_seq`: a frame sent again (its
    /// answer lost or late) gets it again rather than a second step.
    last_cmd: Option<Cmd>,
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

/// What a frame produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// Publish on `cmd`.
    Cmd(Cmd),
    /// Publish on `error`.
    Error(ErrorMsg),
    /// Nothing to publish: the robot's old owner answered this frame
    /// before it handed the robot over ([`SharedState::last_seq`]).
    Answered,
}

/// The service's state.
pub struct Service {
    /// Its configuration.
    pub config: Config,
    /// Live robots by id.
    pub robots: BTreeMap<String, Robot>,
    /// Forgotten robots' states not yet on disk (all of them without a state
    /// directory): restored before any file on the robot's next frame.
    dormant: HashMap<String, operant_core::Snapshot>,
    /// New robots admitted but not made yet, with their frames queued for
    /// the maker (they count toward `max_robots`).
    reserved: HashMap<String, usize>,
    /// The fleet as this service sees it (None: standalone).
    fleet: Option<Fleet>,
    /// Robots this service owns but whose old owner, alive, has not let
    /// them go yet: since when (s).
    waiting: HashMap<String, f64>,
    /// In a fleet, robots whose frames came back after the watchdog marked
    /// them stale, held aside until claimed again through the storages:
    /// another member may have answered them meanwhile (a partition that
    /// healed), and answering from this copy would answer frames twice.
    resumed: HashMap<String, Robot>,
}

/// What claiming a robot in a fleet decided ([`Service::claim`]).
pub enum Claim {
    /// Make it from this (the newest shared state, or none).
    Make(Box<Maker>),
    /// It is held here again, as it was: nobody answered it meanwhile.
    Kept,
    /// Its old owner, alive, still holds it, or another member owns it
    /// now: not answered here; its next frame asks again.
    Wait,
}

/// What forgetting silent robots produced ([`Service::forget`]).
#[derive(Debug, Default)]
pub struct Forgotten {
    /// The robots forgotten.
    pub ids: Vec<String>,
    /// Their states to write (with a state directory).
    pub pending: Vec<Pending>,
    /// Their states to share, released (in a fleet).
    pub released: Vec<SharedState>,
}

/// What making a robot needs ([`Service::maker`]).
pub struct Maker {
    saved: Option<operant_core::Snapshot>,
    /// The frames the robot had with that state (a fleet's shared state).
    frames: u64,
    /// A released shared state's last seq answered ([`Robot`]'s `handed`).
    handed: Option<u64>,
    file: Option<PathBuf>,
    params: Params,
    default_layout: Option<(SensorLayout, Wheels)>,
}

impl Maker {
    /// Whether `newest`, a state put since this maker's was fetched, is
    /// newer than it (more frames; of equal frames, released beats held):
    /// the old owner let the robot go, or answered it further, while this
    /// one was being made (a partition that heals), so the robot is made
    /// again from `newest` on its next frame instead.
    pub fn superseded_by(&self, newest: Option<&SharedState>) -> bool {
        newest.is_some_and(|s| (s.frames, s.released) > (self.frames, self.handed.is_some()))
    }

    /// The robot: from its saved state (memory, then its file), else a new
    /// controller with the frame's declared layout or the default one.
    pub fn make(&self, decl: Option<&LayoutDecl>) -> Result<Robot, String> {
        let saved = match (&self.saved, &self.file) {
            (Some(s), _) => Some(s.clone()),
            (None, Some(f)) if f.exists() => Some(load(f)?),
            _ => None,
        };
        let params = || self.params.clone();
        let ctl = match (saved, decl) {
            (Some(s), _) => Controller::from_snapshot(s).map_err(|e| e.to_string())?,
            (None, Some(LayoutDecl::Preset(name))) => {
                let (l, w) = preset(name).ok_or_else(|| {
                    format!("unknown layout preset {name:?} (khepera, khepera6, pioneer)")
                })?;
                Controller::new(params(), l, w).map_err(|e| e.to_string())?
            }
            (None, Some(LayoutDecl::Full { layout, wheels })) => {
                Controller::new(params(), layout.clone(), *wheels).map_err(|e| e.to_string())?
            }
            (None, None) => {
                let (l, w) = self.default_layout.clone().ok_or(
                    "no layout configured: declare one in the first frame (\"layout\": \"khepera\")",
                )?;
                Controller::new(params(), l, w).map_err(|e| e.to_string())?
            }
        };
        Ok(Robot {
            ctl,
            frames: self.frames,
            malformed: 0,
            collisions: 0,
            last_seq: 0,
            handed: self.handed,
            last_frame: f64::NAN,
            seen: f64::NAN,
            saved_frames: self.frames,
            shared_frames: self.frames,
            last_cmd: None,
            stale: false,
            format: Format::Json,
            trainer: None,
        })
    }
}

/// How a frame is to be handled (see [`Service::admit`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Admission {
    /// A live robot: handle it now.
    Live,
    /// A new robot, or one still being made: queue the frame for the maker,
    /// which calls `on_sense_as` and then [`Service::made`].
    Queue,
    /// Refused: the service is full with this many robots ([`refusal`]
    /// makes the error, outside the lock).
    Refused(usize),
    /// Another service of the fleet owns the robot: not answered here.
    Elsewhere,
}

/// A state to write.
#[derive(Debug, Clone)]
pub struct Pending {
    /// The robot.
    pub robot: String,
    /// Its file.
    pub file: PathBuf,
    /// Its state.
    pub snap: operant_core::Snapshot,
    /// Its frame count then (the state is current while the count is).
    pub frames: u64,
}

impl Service {
    /// A service with no robots yet (states in `state_dir` load on first frame).
    pub fn new(config: Config) -> Self {
        Self {
            fleet: config.fleet.as_deref().map(Fleet::new),
            config,
            robots: BTreeMap::new(),
            dormant: HashMap::new(),
            reserved: HashMap::new(),
            waiting: HashMap::new(),
            resumed: HashMap::new(),
        }
    }

    /// Decide at once what becomes of a frame from `robot`, so that a
    /// refusal never waits behind the making of other new robots (a
    /// controller, perhaps a state file to read): live robots are handled
    /// where they arrive, new ones (and frames behind them) are queued for
    /// a maker, and one more than `max_robots` is refused.
    pub fn admit(&mut self, robot: &str) -> Admission {
        if self.fleet.as_ref().is_some_and(|f| !f.owns(robot)) {
            return Admission::Elsewhere;
        }
        if self.fleet.is_some()
            && self.robots.get(robot).is_some_and(|r| r.stale)
            && let Some(r) = self.robots.remove(robot)
        {
            // Back after a silence: claimed again through the storages,
            // from the maker, like a new robot.
            self.resumed.insert(robot.to_string(), r);
            *self.reserved.entry(robot.to_string()).or_insert(0) += 1;
            return Admission::Queue;
        }
        if let Some(n) = self.reserved.get_mut(robot) {
            *n += 1;
            return Admission::Queue;
        }
        if self.robots.contains_key(robot) {
            return Admission::Live;
        }
        let served = self.robots.len() + self.reserved.len();
        if served >= self.config.max_robots {
            return Admission::Refused(served);
        }
        self.reserved.insert(robot.to_string(), 1);
        Admission::Queue
    }

    /// A queued frame of `robot` was handled (`on_sense_as`).
    pub fn made(&mut self, robot: &str) {
        if let Some(n) = self.reserved.get_mut(robot) {
            *n -= 1;
            if *n == 0 {
                self.reserved.remove(robot);
            }
        }
    }

    /// Live robots with at least `frames` frames handled: the ones worth
    /// declaring keys for.
    pub fn settled(&self, frames: u64) -> impl Iterator<Item = &String> {
        self.robots
            .iter()
            .filter(move |(_, r)| r.frames >= frames)
            .map(|(id, _)| id)
    }

    /// Forgotten robots whose state is held in memory.
    pub fn dormant(&self) -> usize {
        self.dormant.len()
    }

    /// Forget robots silent for longer than `forget_after`: their ids, and
    /// the states to write (with a state directory). Every forgotten state
    /// that learned anything stays in memory until [`Service::written`]
    /// says its file is on disk, so a robot back before that loses nothing;
    /// one that never stepped is dropped.
    pub fn forget(&mut self, now: f64) -> Forgotten {
        let t = self.config.forget_after;
        let mut out = Forgotten::default();
        if t.is_nan() || t == f64::INFINITY {
            return out;
        }
        let ids: Vec<String> = self
            .robots
            .iter()
            .filter(|(_, r)| now - r.seen > t)
            .map(|(id, _)| id.clone())
            .collect();
        for id in &ids {
            let Some(r) = self.robots.remove(id) else {
                continue;
            };
            if r.frames == 0 {
                continue;
            }
            // In a fleet the robot is let go: any service may restore it.
            if let Some(s) = self.shared_state(id, &r, true) {
                out.released.push(s);
            }
            let file = self.state_file(id);
            if file.is_some() && r.frames == r.saved_frames {
                continue; // its file is current
            }
            let snap = r.ctl.snapshot();
            if let Some(file) = file {
                out.pending.push(Pending {
                    robot: id.clone(),
                    file,
                    snap: snap.clone(),
                    frames: r.frames,
                });
            }
            self.dormant.insert(id.clone(), snap);
        }
        out.ids = ids;
        out
    }

    /// `r`'s state as the fleet keeps it (None: standalone).
    fn shared_state(&self, id: &str, r: &Robot, released: bool) -> Option<SharedState> {
        Some(SharedState {
            robot: id.to_string(),
            service: self.fleet.as_ref()?.me().to_string(),
            frames: r.frames,
            released,
            last_seq: Some(r.last_seq),
            state: r.ctl.snapshot(),
        })
    }

    /// The fleet as this service sees it (None: standalone).
    pub fn fleet(&self) -> Option<&Fleet> {
        self.fleet.as_ref()
    }

    /// A fleet member's token appeared (`alive`) or went: the robots this
    /// service holds but no longer owns are let go, their states released
    /// for the new owners to take (the caller shares them, then undeclares
    /// their keys).
    pub fn member(&mut self, service: &str, alive: bool) -> Vec<SharedState> {
        let Some(f) = self.fleet.as_mut() else {
            return Vec::new();
        };
        let changed = if alive {
            f.join(service)
        } else {
            f.leave(service)
        };
        if !changed {
            return Vec::new();
        }
        let f = f.clone();
        self.dormant.retain(|id, _| f.owns(id));
        self.waiting.retain(|id, _| f.owns(id));
        // The robots held, and those held aside after a silence.
        let ids: Vec<String> = self
            .robots
            .keys()
            .filter(|id| !f.owns(id))
            .cloned()
            .collect();
        let gone: Vec<(String, Robot)> = ids
            .iter()
            .filter_map(|id| self.robots.remove_entry(id))
            .chain(self.resumed.extract_if(|id, _| !f.owns(id)))
            .collect();
        gone.iter()
            .filter(|(_, r)| r.frames > 0)
            .filter_map(|(id, r)| self.shared_state(id, r, true))
            .collect()
    }

    /// A robot held aside after a silence ([`Service::admit`]): its state
    /// as held here, to weigh against the storages' copies.
    pub fn resumed_state(&self, robot: &str) -> Option<SharedState> {
        let r = self.resumed.get(robot)?;
        self.shared_state(robot, r, false)
    }

    /// What making `robot` needs in a fleet, given the newest state the
    /// storages hold for it ([`SharedState::newest`], this service's own
    /// copy of a robot back after a silence among them): a maker that
    /// restores that state; the robot held here again if that newest state
    /// is this service's own; or waiting while its old owner, alive, still
    /// holds it (for at most [`HANDOFF_WAIT`] from the first frame that
    /// waited; the frame is not answered, and the robot's next one asks
    /// again).
    pub fn claim(&mut self, robot: &str, shared: Option<SharedState>, now: f64) -> Claim {
        // Owned when admitted, perhaps not now: a member joined since.
        if self.fleet.as_ref().is_some_and(|f| !f.owns(robot)) {
            return Claim::Wait;
        }
        // A member back from a silence may not have heard the holder's
        // token again yet: the holder is waited for as if alive.
        let back = self.resumed.contains_key(robot);
        if let (Some(f), Some(s)) = (&self.fleet, &shared)
            && !s.released
            && s.service != f.me()
            && (back || f.is_live(&s.service))
        {
            let since = *self.waiting.entry(robot.to_string()).or_insert(now);
            if now - since < HANDOFF_WAIT {
                return Claim::Wait;
            }
        }
        // Waited for, and this fetch found nothing: still waited for (a
        // fetch that timed out is no sign that the holder let go).
        if shared.is_none()
            && let Some(since) = self.waiting.get(robot)
            && now - since < HANDOFF_WAIT
        {
            return Claim::Wait;
        }
        self.waiting.remove(robot);
        if let Some(r) = self.resumed.remove(robot) {
            let mine = |s: &SharedState| self.fleet.as_ref().is_some_and(|f| s.service == f.me());
            let ours = shared
                .as_ref()
                .is_none_or(|s| mine(s) && s.frames <= r.frames);
            if ours {
                // Claimed: its next frames are a live robot's again.
                let r = Robot { stale: false, ..r };
                self.robots.insert(robot.to_string(), r);
                return Claim::Kept;
            }
        }
        let mut m = self.maker(robot);
        if let Some(s) = shared {
            m.saved = Some(s.state);
            m.frames = s.frames;
            m.handed = s.last_seq.filter(|_| s.released);
        }
        Claim::Make(Box::new(m))
    }

    /// Another service shared `s`: a robot held here with fewer frames is
    /// stale (the other has been answering it, as after a partition heals),
    /// so it is dropped, and its next frame here, if one comes, restores
    /// the newer state. True if it was dropped (its keys go too).
    pub fn on_shared(&mut self, s: &SharedState) -> bool {
        let Some(f) = &self.fleet else { return false };
        if s.service == f.me() {
            return false;
        }
        self.dormant.remove(&s.robot);
        let stale = self
            .robots
            .get(&s.robot)
            .is_some_and(|r| r.frames < s.frames);
        if stale {
            self.robots.remove(&s.robot);
        }
        if self
            .resumed
            .get(&s.robot)
            .is_some_and(|r| r.frames < s.frames)
        {
            self.resumed.remove(&s.robot);
        }
        stale
    }

    /// The states that changed since they were last shared, each marked
    /// shared: the fleet's periodic put (empty when standalone).
    pub fn to_share(&mut self) -> Vec<SharedState> {
        let Some(me) = self.fleet.as_ref().map(|f| f.me().to_string()) else {
            return Vec::new();
        };
        self.robots
            .iter_mut()
            .filter(|(_, r)| r.frames != r.shared_frames)
            .map(|(id, r)| {
                r.shared_frames = r.frames;
                SharedState {
                    robot: id.clone(),
                    service: me.clone(),
                    frames: r.frames,
                    released: false,
                    last_seq: Some(r.last_seq),
                    state: r.ctl.snapshot(),
                }
            })
            .collect()
    }

    /// Every held robot's state, released, the most recently stepped first
    /// (on the way out of a fleet; empty when standalone).
    pub fn release_all(&self) -> Vec<SharedState> {
        let mut live: Vec<(&String, &Robot)> = self
            .robots
            .iter()
            .chain(&self.resumed)
            .filter(|(_, r)| r.frames > 0)
            .collect();
        live.sort_by(|a, b| b.1.last_frame.total_cmp(&a.1.last_frame));
        live.into_iter()
            .filter_map(|(id, r)| self.shared_state(id, r, true))
            .collect()
    }

    /// These states are on disk: a live robot's is current until its next
    /// frame, a forgotten robot's memory copy goes (unless the robot came
    /// back and took it already).
    pub fn written(&mut self, done: &[Pending]) {
        for p in done {
            match self.robots.get_mut(&p.robot) {
                Some(r) => r.saved_frames = r.saved_frames.max(p.frames),
                None => {
                    self.dormant.remove(&p.robot);
                }
            }
        }
    }

    fn state_file(&self, robot: &str) -> Option<PathBuf> {
        self.config
            .state_dir
            .as_ref()
            .map(|d| d.join(format!("{robot}.json")))
    }

    /// What making `id` needs, taken under the lock (cheap): its saved
    /// state if forgotten, its file, the defaults. [`Maker::make`] then runs
    /// without the lock, and [`Service::adopt`] takes the result.
    pub fn maker(&mut self, id: &str) -> Maker {
        Maker {
            saved: self.dormant.remove(id),
            frames: 0,
            handed: None,
            file: self.state_file(id),
            params: self.config.params.clone(),
            default_layout: self.config.default_layout.clone(),
        }
    }

    /// A robot made by `m`: live from now on (its next frame finds it); on
    /// an error the saved state goes back (the frame's answer says why).
    pub fn adopt(&mut self, id: &str, m: Maker, made: Result<Robot, String>) {
        match made {
            Ok(r) if !self.robots.contains_key(id) => {
                self.robots.insert(id.to_string(), r);
            }
            Ok(_) => {}
            Err(_) => {
                if let Some(s) = m.saved {
                    self.dormant.insert(id.to_string(), s);
                }
            }
        }
    }

    /// A JSON frame for `robot` at time `now` (s): a command, or an error saying why not.
    pub fn on_sense(&mut self, robot: &str, bytes: &[u8], now: f64) -> Answer {
        self.on_sense_as(robot, bytes, Format::Json, now)
    }

    /// A frame in `format`.
    pub fn on_sense_as(&mut self, robot: &str, bytes: &[u8], format: Format, now: f64) -> Answer {
        self.on_parsed(robot, parse(bytes, format), format, now)
    }

    /// A frame already parsed ([`parse`], which a caller holding the
    /// service behind a lock does before taking it).
    pub fn on_parsed(
        &mut self,
        robot: &str,
        parsed: Result<Sense, String>,
        format: Format,
        now: f64,
    ) -> Answer {
        if !self.robots.contains_key(robot) {
            let others = self.robots.len() + self.reserved.len()
                - usize::from(self.reserved.contains_key(robot));
            if others >= self.config.max_robots {
                return Answer::Error(refusal(robot, others, &parsed));
            }
            let decl = parsed.as_ref().ok().and_then(|s| s.layout.clone());
            let m = self.maker(robot);
            let made = m.make(decl.as_ref());
            let err = made.as_ref().err().cloned();
            self.adopt(robot, m, made);
            if let Some(e) = err {
                return Answer::Error(ErrorMsg {
                    seq: parsed.ok().map(|s| s.seq),
                    error: e,
                });
            }
        }
        let Some(r) = self.robots.get_mut(robot) else {
            return Answer::Error(ErrorMsg {
                seq: None,
                error: format!("robot {robot:?} could not be made"),
            });
        };
        r.format = format;
        r.seen = now;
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
        // A frame queued during a hand-off that the old owner answered.
        if let Some(t) = r.handed.take()
            && s.seq <= t
            && t - s.seq <= HANDED_SEQS
        {
            r.handed = Some(t);
            return Answer::Answered;
        }
        // The same frame again: the robot resent it (its answer was lost,
        // or late behind the making of its controller). Answered as before.
        if s.seq == r.last_seq
            && let Some(c) = &r.last_cmd
        {
            return Answer::Cmd(*c);
        }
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
                r.last_cmd = Some(cmd);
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
            service: self.fleet.as_ref().map(|f| f.me().to_string()),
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

    /// Save every changed robot's state (with a state directory), the most
    /// recently changed first, within `budget`: (written, left unwritten).
    pub fn save_all(&mut self, budget: std::time::Duration) -> Result<(usize, usize), String> {
        let p = self.snapshots();
        let (done, r) = save_snapshots(&p, budget);
        self.written(&done);
        r.map(|()| (done.len(), p.len() - done.len()))
    }

    /// The states that changed since their last save, live robots' by their
    /// last frame (newest first) and then forgotten ones', copied: a caller
    /// holding the service behind a lock writes them after releasing it, so
    /// the files' fsyncs never hold up the frames.
    pub fn snapshots(&self) -> Vec<Pending> {
        let mut live: Vec<(&String, &Robot)> = self
            .robots
            .iter()
            .chain(&self.resumed)
            .filter(|(_, r)| r.frames != r.saved_frames)
            .collect();
        live.sort_by(|a, b| b.1.last_frame.total_cmp(&a.1.last_frame));
        let mut out: Vec<Pending> = live
            .into_iter()
            .filter_map(|(id, r)| {
                Some(Pending {
                    robot: id.clone(),
                    file: self.state_file(id)?,
                    snap: r.ctl.snapshot(),
                    frames: r.frames,
                })
            })
            .collect();
        out.extend(self.dormant.iter().filter_map(|(id, snap)| {
            Some(Pending {
                robot: id.clone(),
                file: self.state_file(id)?,
                snap: snap.clone(),
                frames: 0,
            })
        }));
        out
    }
}

/// A sense frame from bytes in `format`, or why not.
pub fn parse(bytes: &[u8], format: Format) -> Result<Sense, String> {
    format
        .decode(bytes)
        .map_err(|e| format!("not a sense frame: {e}"))
}

/// The error a robot refused for want of room gets: `served` robots, and
/// the frame's `seq` when it parsed.
pub fn refusal(robot: &str, served: usize, parsed: &Result<Sense, String>) -> ErrorMsg {
    ErrorMsg {
        seq: parsed.as_ref().ok().map(|s| s.seq),
        error: format!(
            "robot {robot:?} refused: this service already serves {served} robots (--max-robots)"
        ),
    }
}

/// Write `pending` (from `Service::snapshots` or `forget`) in order, each
/// atomically, until `budget` has passed: what was written, and the first
/// error (the rest are still tried).
pub fn save_snapshots(
    pending: &[Pending],
    budget: std::time::Duration,
) -> (Vec<Pending>, Result<(), String>) {
    let start = std::time::Instant::now();
    let (mut done, mut err) = (Vec::new(), Ok(()));
    for p in pending {
        if start.elapsed() >= budget {
            break;
        }
        match save(&p.file, &p.snap) {
            Ok(()) => done.push(p.clone()),
            Err(e) if err.is_ok() => err = Err(format!("{}: {e}", p.file.display())),
            Err(_) => {}
        }
    }
    (done, err)
}

pub use operant_store::{load, save};
