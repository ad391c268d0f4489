//! The key space: `<prefix>/<robot>/{sense,cmd,status,state,params,control,alive,error}`.

/// Key expressions under one prefix (default `operant`).
#[derive(Debug, Clone)]
pub struct Keys {
    /// The prefix, without a trailing slash.
    pub prefix: String,
}

impl Keys {
    /// Keys under `prefix`.
    pub fn new(prefix: &str) -> Self {
        Self {
            prefix: prefix.trim_end_matches('/').to_string(),
        }
    }

    /// `<prefix>/<robot>/<leaf>`.
    pub fn key(&self, robot: &str, leaf: &str) -> String {
        format!("{}/{robot}/{leaf}", self.prefix)
    }

    /// Every robot's `leaf` (`<prefix>/*/<leaf>`).
    pub fn all(&self, leaf: &str) -> String {
        format!("{}/*/{leaf}", self.prefix)
    }

    /// The robot id in `<prefix>/<robot>/<leaf>`, if the key has that shape.
    pub fn robot_of<'a>(&self, key: &'a str, leaf: &str) -> Option<&'a str> {
        let rest = key.strip_prefix(&self.prefix)?.strip_prefix('/')?;
        let id = rest.strip_suffix(leaf)?.strip_suffix('/')?;
        valid_robot_id(id).then_some(id)
    }

    /// The service's own liveliness token.
    pub fn service_alive(&self) -> String {
        format!("{}/@service/alive", self.prefix)
    }
}

/// A robot id is one non-empty key chunk without wildcards or `@`.
pub fn valid_robot_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 128
        && !id.starts_with('@')
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}
