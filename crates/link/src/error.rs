//! What can end a link's loop, each with enough context for a good message.

use std::fmt;

/// A link failure.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkError {
    /// Opening or using the port or socket failed.
    Io(String),
    /// The far end closed the connection.
    Closed(String),
    /// The robot stopped answering.
    Timeout(String),
    /// The robot sent something the protocol does not allow, beyond retries.
    Protocol(String),
    /// The robot reported a fault (e-stop, motor error, ...).
    Robot(String),
    /// Options, files or layouts that do not fit.
    Config(String),
    /// The remote controller (zenoh) failed.
    Remote(String),
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::Io(m) => write!(f, "I/O error: {m}"),
            LinkError::Closed(m) => write!(f, "connection closed: {m}"),
            LinkError::Timeout(m) => write!(f, "timeout: {m}"),
            LinkError::Protocol(m) => write!(f, "protocol error: {m}"),
            LinkError::Robot(m) => write!(f, "robot fault: {m}"),
            LinkError::Config(m) => write!(f, "{m}"),
            LinkError::Remote(m) => write!(f, "remote controller: {m}"),
        }
    }
}

impl std::error::Error for LinkError {}

impl LinkError {
    /// The same error with `what` in front of its message.
    pub fn context(self, what: impl fmt::Display) -> Self {
        self.map_message(|m| format!("{what}: {m}"))
    }

    /// The same error with `then` after its message (what followed it).
    pub fn then(self, then: impl fmt::Display) -> Self {
        self.map_message(|m| format!("{m}; {then}"))
    }

    fn map_message(self, f: impl FnOnce(String) -> String) -> Self {
        match self {
            LinkError::Io(m) => LinkError::Io(f(m)),
            LinkError::Closed(m) => LinkError::Closed(f(m)),
            LinkError::Timeout(m) => LinkError::Timeout(f(m)),
            LinkError::Protocol(m) => LinkError::Protocol(f(m)),
            LinkError::Robot(m) => LinkError::Robot(f(m)),
            LinkError::Config(m) => LinkError::Config(f(m)),
            LinkError::Remote(m) => LinkError::Remote(f(m)),
        }
    }

    /// An I/O error with what was being done.
    pub fn io(what: impl fmt::Display, e: std::io::Error) -> Self {
        LinkError::Io(format!("{what}: {e}"))
    }
}
