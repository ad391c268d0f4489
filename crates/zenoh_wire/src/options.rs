//! The zenoh session's options and configuration, the same for the service
//! and a robot: a JSON5 file, then explicit endpoints.

use std::path::PathBuf;

/// Where a zenoh session connects and which key prefix it speaks under
/// (the service's and every robot's).
#[derive(Debug, Clone)]
pub struct Options {
    /// Key prefix.
    pub prefix: String,
    /// A zenoh JSON5 configuration file.
    pub config_file: Option<PathBuf>,
    /// Endpoints to listen on (e.g. `tcp/127.0.0.1:7447`).
    pub listen: Vec<String>,
    /// Endpoints to connect to (a peer or a zenohd router).
    pub connect: Vec<String>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            prefix: "operant".into(),
            config_file: None,
            listen: Vec::new(),
            connect: Vec::new(),
        }
    }
}

/// The zenoh configuration for `o`: the file if given, then the endpoints.
/// With explicit endpoints, multicast scouting is switched off (it often
/// fails in containers, and explicit endpoints make it unnecessary).
pub fn zenoh_config(o: &Options) -> Result<zenoh::Config, String> {
    let mut c = match &o.config_file {
        Some(f) => zenoh::Config::from_file(f).map_err(|e| format!("{}: {e}", f.display()))?,
        None => zenoh::Config::default(),
    };
    let json = |v: &[String]| serde_json::to_string(v).unwrap_or_default();
    if !o.listen.is_empty() {
        c.insert_json5("listen/endpoints", &json(&o.listen))
            .map_err(|e| format!("--listen: {e}"))?;
    }
    if !o.connect.is_empty() {
        c.insert_json5("connect/endpoints", &json(&o.connect))
            .map_err(|e| format!("--connect: {e}"))?;
    }
    if o.config_file.is_none() {
        // Express commands take a batch each, and zenoh's default data queue
        // holds 2: a third command in flight made the receive thread wait for
        // the transmit thread (the fleet benchmark, BENCHMARKS.md). 16 is
        // zenoh's maximum. A configuration file given with --config decides
        // this itself.
        c.insert_json5("transport/link/tx/queue/size/data", "16")
            .map_err(|e| e.to_string())?;
    }
    if !o.listen.is_empty() || !o.connect.is_empty() {
        c.insert_json5("scouting/multicast/enabled", "false")
            .map_err(|e| e.to_string())?;
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn queue(c: &zenoh::Config) -> String {
        c.get_json("transport/link/tx/queue/size/data").unwrap()
    }

    #[test]
    fn express_commands_get_zenohs_largest_data_queue_unless_a_file_decides() {
        let ours = zenoh_config(&Options::default()).unwrap();
        assert_eq!(queue(&ours), "16");
        let dir = std::env::temp_dir().join(format!("operant-queue-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("z.json5");
        std::fs::write(
            &file,
            "{ transport: { link: { tx: { queue: { size: { data: 4 } } } } } }",
        )
        .unwrap();
        let theirs = zenoh_config(&Options {
            config_file: Some(file),
            ..Options::default()
        })
        .unwrap();
        assert_eq!(queue(&theirs), "4");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
