//! A zenoh router running zenohd's own storage manager
//! (`zenoh-plugin-storage-manager`, the crate zenohd loads, built in here as
//! a static plugin): `operant-zenoh store --storage-manager`. It reads the
//! `plugins/storage_manager` section of the configuration as zenohd does, so
//! one file serves both; without one it holds `<prefix>/*/snapshot` in a
//! memory volume aligned with every other router's storage of that key
//! (the plugin's replication), so a router that starts late, or comes back,
//! fills in the copies it missed.

use zenoh::Wait;
use zenoh::internal::plugins::{PluginsManager, RunningPlugin};
use zenoh::internal::runtime::{DynamicRuntime, Runtime, RuntimeBuilder, ZRuntime};
use zenoh_plugin_storage_manager::StoragesPlugin;
use zenoh_plugin_trait::Plugin;

/// The plugin's name in the configuration (`plugins/storage_manager`).
pub const PLUGIN: &str = "storage_manager";

/// Seconds between the replicas' digests: a missed copy is filled in a few
/// of these after a router starts.
pub const REPLICATION_INTERVAL_S: f64 = 1.0;

/// The storage held when the configuration names none: every robot's shared
/// state in memory, replicated between the routers holding it.
pub fn default_storages(prefix: &str) -> String {
    format!(
        r#"{{storages: {{operant_snapshots: {{key_expr: "{prefix}/*/snapshot",
            volume: {{id: "memory"}},
            replication: {{interval: {REPLICATION_INTERVAL_S}, sub_intervals: 5, hot: 6, warm: 30, propagation_delay: 250}}}}}}}}"#
    )
}

/// A running router with the storage manager: dropped, it closes.
pub struct ManagedRouter {
    _plugin: RunningPlugin,
    _session: zenoh::Session,
    runtime: Runtime,
}

impl Drop for ManagedRouter {
    fn drop(&mut self) {
        // A session made from a runtime leaves the runtime open.
        let _ = self.runtime.close().wait();
    }
}

/// Open a router with `o`'s endpoints and configuration, start the storage
/// manager on it (`default_storages` unless the file configures it), and
/// start routing. A configuration the plugin refuses, or a configured
/// storage it did not start (an unknown volume, say: zenohd only logs
/// that), is an error here, not a panic.
pub fn serve(o: &operant_zenoh_wire::Options) -> Result<ManagedRouter, String> {
    let mut c = crate::share::router_config(o)?;
    // Every sample a storage keeps needs a timestamp: the router stamps
    // those that come without (zenohd's default for routers).
    c.insert_json5("timestamping/enabled", "{router: true}")
        .map_err(|e| e.to_string())?;
    let configured = c
        .get_json(&format!("plugins/{PLUGIN}"))
        .is_ok_and(|j| j != "null");
    if !configured {
        c.insert_json5(&format!("plugins/{PLUGIN}"), &default_storages(&o.prefix))
            .map_err(|e| format!("the storage manager's configuration: {e}"))?;
    }
    let storages = configured_storages(&c)?;
    // No dynamic plugin loading (zenohd's `plugins_loading`): the one
    // plugin is started below, where its errors are ours to report.
    let builder = RuntimeBuilder::new(c).plugins_manager(PluginsManager::static_plugins_only());
    let mut runtime = ZRuntime::Application
        .block_in_place(builder.build())
        .map_err(|e| format!("zenoh: {e}"))?;
    let dynamic: DynamicRuntime = runtime.clone().into();
    let plugin = StoragesPlugin::start(PLUGIN, &dynamic)
        .map_err(|e| format!("zenoh's storage manager: {e}"))?;
    let session = zenoh::session::init(dynamic.clone())
        .wait()
        .map_err(|e| format!("zenoh: {e}"))?;
    ZRuntime::Application
        .block_in_place(runtime.start())
        .map_err(|e| format!("zenoh: {e}"))?;
    let router = ManagedRouter {
        _plugin: plugin,
        _session: session,
        runtime,
    };
    // After start: a storage's status takes about 0.5 s to come, and the
    // router should listen meanwhile. On an error it is closed again.
    let missing = not_started(&router._plugin, &dynamic, &storages)?;
    if !missing.is_empty() {
        return Err(format!(
            "zenoh's storage manager did not start storage(s) {} (its log above says why)",
            missing.join(", ")
        ));
    }
    Ok(router)
}

/// The storages' names in the configuration's `plugins/storage_manager`.
fn configured_storages(c: &zenoh::Config) -> Result<Vec<String>, String> {
    let json = c
        .get_json(&format!("plugins/{PLUGIN}/storages"))
        .unwrap_or_else(|_| "null".into());
    match serde_json::from_str::<serde_json::Value>(&json) {
        Ok(serde_json::Value::Object(m)) => Ok(m.keys().cloned().collect()),
        Ok(serde_json::Value::Null) => Ok(Vec::new()),
        Ok(_) => Err(format!(
            "plugins/{PLUGIN}/storages must be an object of storages"
        )),
        Err(e) => Err(format!("plugins/{PLUGIN}/storages: {e}")),
    }
}

/// Those of `storages` that the running plugin does not list in its admin
/// space (`.../status/plugins/storage_manager/storages/<name>`).
fn not_started(
    plugin: &RunningPlugin,
    runtime: &DynamicRuntime,
    storages: &[String],
) -> Result<Vec<String>, String> {
    let status = format!(
        "@/{}/{}/status/plugins/{PLUGIN}",
        runtime.zid(),
        runtime.whatami().to_str()
    );
    let query = zenoh::key_expr::KeyExpr::try_from(format!("{status}/storages/*"))
        .map_err(|e| e.to_string())?;
    let listed = plugin
        .adminspace_getter(&query, &status)
        .map_err(|e| format!("zenoh's storage manager: {e}"))?;
    let prefix = format!("{status}/storages/");
    Ok(storages
        .iter()
        .filter(|s| {
            !listed
                .iter()
                .any(|r| r.key.strip_prefix(&prefix) == Some(s.as_str()))
        })
        .cloned()
        .collect())
}
