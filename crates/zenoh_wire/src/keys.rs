//! The key space: `<prefix>/<robot>/{sense,cmd,status,state,params,control,alive,error,snapshot}`,
//! and the services' own tokens (`<prefix>/@service/alive`, `<prefix>/@fleet/<service>`).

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

    /// A fleet member's liveliness token (`<prefix>/@fleet/<service>`): the
    /// services that share the robots are the live tokens under it.
    pub fn fleet_member(&self, service: &str) -> String {
        format!("{}/@fleet/{service}", self.prefix)
    }

    /// Every fleet member's token (`<prefix>/@fleet/*`).
    pub fn fleet_members(&self) -> String {
        format!("{}/@fleet/*", self.prefix)
    }

    /// The service id in a fleet member's token key.
    pub fn member_of<'a>(&self, key: &'a str) -> Option<&'a str> {
        let id = key.strip_prefix(&self.prefix)?.strip_prefix("/@fleet/")?;
        valid_robot_id(id).then_some(id)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fleet_member_keys_round_trip_and_refuse_other_shapes() {
        let k = Keys::new("operant/");
        assert_eq!(k.fleet_member("s1"), "operant/@fleet/s1");
        assert_eq!(k.member_of(&k.fleet_member("s1")), Some("s1"));
        assert_eq!(k.member_of("operant/@fleet/a/b"), None);
        assert_eq!(k.member_of("operant/@fleet/*"), None);
        assert_eq!(k.member_of("other/@fleet/s1"), None);
        assert_eq!(k.robot_of(&k.key("r7", "snapshot"), "snapshot"), Some("r7"));
    }
}
