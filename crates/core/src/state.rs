//! Learned state: everything that carries over from one step to the next.
//!
//! Versioned with serde; restoring a state and continuing gives results
//! bit-identical to never having stopped (floats must be written with a
//! round-tripping serializer, e.g. serde_json's `float_roundtrip`).

use crate::{Error, HungerCycle, Params, SensorLayout, Wheels};
use nalgebra::{DMatrix, DVector};

/// How nalgebra writes a vector: [data, rows, null].
#[cfg(feature = "schemars")]
type VectorJson = (Vec<f64>, usize, Option<()>);
/// How nalgebra writes a matrix: [column-major data, rows, columns].
#[cfg(feature = "schemars")]
type MatrixJson = (Vec<f64>, usize, usize);
use serde::{Deserialize, Serialize};

/// Version of the `State` and `Snapshot` formats.
pub const STATE_VERSION: u32 = 1;

/// The network's memory: weights, traces, transmitter gates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct State {
    /// Format version, `STATE_VERSION`.
    pub version: u32,
    /// z_1i of the fear drive (eqs 2, 5), one per CS.
    #[cfg_attr(feature = "schemars", schemars(with = "VectorJson"))]
    pub z_fear: DVector<f64>,
    /// z_1i of the pleasure drive (eqs 2, 5), one per CS.
    #[cfg_attr(feature = "schemars", schemars(with = "VectorJson"))]
    pub z_pleasure: DVector<f64>,
    /// zm_ij from P- to the map (eq 7, in [-1, 0]): rows nodes, columns CSs.
    #[cfg_attr(feature = "schemars", schemars(with = "MatrixJson"))]
    pub zm_fear: DMatrix<f64>,
    /// zm_ij from P+ to the map (eq 11, in [0, 1]): rows nodes, columns CSs.
    #[cfg_attr(feature = "schemars", schemars(with = "MatrixJson"))]
    pub zm_pleasure: DMatrix<f64>,
    /// STM trace of x1 (equal to x1 when `stm_trace` = 0).
    #[cfg_attr(feature = "schemars", schemars(with = "VectorJson"))]
    pub trace: DVector<f64>,
    /// Trace of the largest proximity input, held in contact (`a_adapt`).
    #[serde(default)]
    pub lead: f64,
    /// Mean of `lead` at collision UCSs, and how many (`a_adapt`).
    #[serde(default)]
    pub lead_level: f64,
    /// Collision UCSs in `lead_level`.
    #[serde(default)]
    pub lead_count: u64,
    /// Summed light input of the last step, for the reward UCS.
    pub last_brightness: Option<f64>,
    /// The last frame's collision flag, for collision onsets.
    pub last_collision: bool,
    /// J of the last step, for `Credit::Executed`.
    pub last_winner: Option<u32>,
    /// Contact steps in a row the `escape_persist` escape has run (which
    /// escape comes next).
    #[serde(default)]
    pub escape_steps: u32,
    /// The hunger cycle's dipoles.
    pub hunger: HungerCycle,
    /// Steps taken.
    pub steps: u64,
}

impl State {
    /// Zero weights, an empty trace, dipoles at rest.
    pub fn new(params: &Params, cs: usize) -> Self {
        Self {
            version: STATE_VERSION,
            z_fear: DVector::zeros(cs),
            z_pleasure: DVector::zeros(cs),
            zm_fear: DMatrix::zeros(params.nodes, cs),
            zm_pleasure: DMatrix::zeros(params.nodes, cs),
            trace: DVector::zeros(cs),
            lead: 0.0,
            lead_level: 0.0,
            lead_count: 0,
            last_brightness: None,
            last_collision: false,
            last_winner: None,
            escape_steps: 0,
            hunger: HungerCycle::new(&params.hunger),
            steps: 0,
        }
    }

    /// Check that this state fits `cs` CSs and `nodes` nodes and this format version.
    pub fn check(&self, cs: usize, nodes: usize) -> Result<(), Error> {
        if self.version != STATE_VERSION {
            return Err(Error::State(format!(
                "format version {} is not the supported version {STATE_VERSION}",
                self.version
            )));
        }
        let vecs = [
            ("z_fear", &self.z_fear),
            ("z_pleasure", &self.z_pleasure),
            ("trace", &self.trace),
        ];
        for (name, v) in vecs {
            if v.len() != cs {
                return Err(Error::State(format!(
                    "{name} has {} entries, the layout has {cs} CSs",
                    v.len()
                )));
            }
        }
        for (name, m) in [
            ("zm_fear", &self.zm_fear),
            ("zm_pleasure", &self.zm_pleasure),
        ] {
            if m.shape() != (nodes, cs) {
                return Err(Error::State(format!(
                    "{name} is {:?}, expected {nodes} nodes x {cs} CSs",
                    m.shape()
                )));
            }
        }
        if let Some(w) = self.last_winner
            && w as usize >= nodes
        {
            return Err(Error::State(format!(
                "last_winner {w} is outside the map of {nodes} nodes"
            )));
        }
        let all = self
            .z_fear
            .iter()
            .chain(self.z_pleasure.iter())
            .chain(self.zm_fear.iter())
            .chain(self.zm_pleasure.iter())
            .chain(self.trace.iter())
            .chain(self.last_brightness.iter())
            .chain([&self.lead, &self.lead_level]);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(Error::State("a weight or trace is not finite".into()));
        }
        // Traces of inputs in [0, 1] stay there; outside, eq 1's A would be
        // negative (`a_adapt`).
        for (name, v) in [("lead", self.lead), ("lead_level", self.lead_level)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::State(format!(
                    "{name} {v} is outside 0..1 (a trace of eq 1's inputs)"
                )));
            }
        }
        Ok(())
    }
}

/// A whole controller in one document: the format the CLI, the FMU, the zenoh
/// service and the links save and load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Snapshot {
    /// Always "operant-controller", so a stray JSON file is refused clearly.
    pub format: String,
    /// Format version, `STATE_VERSION`.
    pub version: u32,
    /// The constants the state was learned with.
    pub params: Params,
    /// The sensor layout the state was learned with.
    pub layout: SensorLayout,
    /// The wheel geometry.
    pub wheels: Wheels,
    /// The learned state.
    pub state: State,
}

/// The `format` value of every snapshot.
pub const SNAPSHOT_FORMAT: &str = "operant-controller";
