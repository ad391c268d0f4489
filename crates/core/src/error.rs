//! Typed errors: every bad input names the field and says what was wrong.

use thiserror::Error;

/// Why the controller refused an input, a parameter set or a saved state.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A sensor vector of the frame has the wrong number of readings for the layout.
    #[error("{field}: expected {expected} readings for this sensor layout, got {got}")]
    Length {
        /// The frame field.
        field: &'static str,
        /// Readings the layout has.
        expected: usize,
        /// Readings the frame has.
        got: usize,
    },
    /// A reading (or the target angle) is NaN or infinite.
    #[error("{field}[{index}] is {value}: readings must be finite numbers")]
    NonFinite {
        /// The frame field.
        field: &'static str,
        /// Index of the bad reading.
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// A parameter is outside the range where the model is defined.
    #[error("parameter {name} = {value}: {why}")]
    Param {
        /// The parameter's name in `Params`.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        why: &'static str,
    },
    /// The sensor layout or wheel geometry cannot drive the model.
    #[error("layout: {0}")]
    Layout(String),
    /// A node index outside the angular velocity map (section 5's training).
    #[error("node {node}: the angular velocity map has {nodes} nodes (0 to {})", nodes.saturating_sub(1))]
    Node {
        /// The node asked for.
        node: usize,
        /// Nodes in the map.
        nodes: usize,
    },
    /// The training protocol cannot run with these settings or this robot.
    #[error("training: {0}")]
    Training(String),
    /// A saved state does not fit this controller or this version of the format.
    #[error("state: {0}")]
    State(String),
}
