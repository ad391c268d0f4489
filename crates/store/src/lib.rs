//! # operant-store
//!
//! Learned state is precious: this crate is the one place that writes it.
//! [`write_atomic`] goes through a temporary file, fsync and rename, so a crash
//! at any moment leaves the old file or the new one, never half of either;
//! [`save`] and [`load`] put a controller [`Snapshot`] (the format the CLI, the
//! FMU, the zenoh service and the links share) through it; [`load_params`]
//! reads a Params file.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use operant_core::{Params, SNAPSHOT_FORMAT, Snapshot};
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically: a temporary file beside it, fsync,
/// rename, then fsync of the directory (so the rename itself survives a crash).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?
        .to_os_string();
    name.push(".tmp");
    let tmp = dir.join(name);
    let mut f = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    f.write_all(bytes)
        .and_then(|()| f.sync_all())
        .map_err(|e| format!("{}: {e}", tmp.display()))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Save a controller snapshot as JSON, atomically.
pub fn save(path: &Path, s: &Snapshot) -> Result<(), String> {
    let text = serde_json::to_vec(s).map_err(|e| e.to_string())?;
    write_atomic(path, &text)
}

/// Read a controller snapshot; a file that is not one is refused with a
/// message naming the file and what was wrong.
pub fn load(path: &Path) -> Result<Snapshot, String> {
    let text = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let s: Snapshot =
        serde_json::from_slice(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if s.format != SNAPSHOT_FORMAT {
        return Err(format!(
            "{}: format {:?}, expected {SNAPSHOT_FORMAT:?}",
            path.display(),
            s.format
        ));
    }
    Ok(s)
}

/// Read Params from a TOML or JSON file (by extension; TOML otherwise), validated.
pub fn load_params(path: &Path) -> Result<Params, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let p: Params = if path.extension().is_some_and(|e| e == "json") {
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
    } else {
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
    };
    p.validate()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use operant_core::{Controller, Params, SensorLayout, Wheels};

    #[test]
    fn a_saved_snapshot_loads_back_equal_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/controller.json");
        let c = Controller::new(
            Params::default(),
            SensorLayout::khepera(),
            Wheels::khepera(),
        )
        .unwrap();
        save(&path, &c.snapshot()).unwrap();
        assert_eq!(load(&path).unwrap(), c.snapshot());
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("controller.json")]);
    }

    #[test]
    fn a_file_that_is_not_a_snapshot_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.json");
        std::fs::write(&path, b"{\"a\": 1}").unwrap();
        let e = load(&path).unwrap_err();
        assert!(e.contains("x.json"), "{e}");
        let c = Controller::new(
            Params::default(),
            SensorLayout::khepera(),
            Wheels::khepera(),
        )
        .unwrap();
        let mut s = c.snapshot();
        s.format = "something-else".into();
        save(&path, &s).unwrap();
        assert!(load(&path).unwrap_err().contains("expected"));
    }

    #[test]
    fn overwriting_replaces_the_whole_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.txt");
        write_atomic(&path, b"a much longer first version").unwrap();
        write_atomic(&path, b"short").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"short");
    }
}
