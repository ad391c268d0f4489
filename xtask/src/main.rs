//! `cargo xtask fmu [--state FILE] [--out DIR]`: build the FMU library in release and pack
//! one `<modelIdentifier>.fmu` per model into DIR (default `dist/`) (modelDescription.xml,
//! binaries/linux64/<modelIdentifier>.so, documentation/index.html, and for
//! the controllers, with `--state`, resources/start_state.json).
//! `cargo xtask model-description`: rewrite `modelDescription/*.xml`.

use operant_fmu::vars::{Causality, xml_escape};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

fn root() -> PathBuf {
    let r = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    r.canonicalize().unwrap_or(r)
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from)
}

fn doc_html(d: &operant_fmu::model::Description, guid: &str) -> String {
    let mut s = format!(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n<h1>{id}</h1>\n<p>{}</p>\n<p>GUID {guid}. Built by operant-fmu {}. One network cycle (or one simulator step) per fmi2DoStep; choose the communication step size as the control period ({} s by default).</p>\n<table border=\"1\"><tr><th>vr</th><th>name</th><th>causality</th><th>type</th><th>start</th><th>unit</th><th>description</th></tr>\n",
        xml_escape(d.header.description),
        env!("CARGO_PKG_VERSION"),
        d.header.step_size,
        id = d.header.model_identifier
    );
    for (i, v) in d.vars.iter().enumerate() {
        s.push_str(&format!(
            "<tr><td>{i}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            xml_escape(&v.name),
            v.causality,
            v.start.type_name(),
            if v.causality == Causality::Output { String::new() } else { xml_escape(&format!("{:?}", v.start)) },
            v.unit.unwrap_or(""),
            xml_escape(&v.description)
        ));
    }
    s.push_str("</table></body></html>\n");
    s
}

fn write_model_descriptions() -> Result<(), String> {
    let dir = root().join("modelDescription");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    for (d, _) in operant_fmu::descriptions() {
        let f = dir.join(format!("{}.xml", d.header.model_identifier));
        std::fs::write(&f, d.xml()).map_err(|e| format!("{}: {e}", f.display()))?;
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn fmu(state: Option<PathBuf>, dist: PathBuf) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let ok = Command::new(cargo)
        .args(["build", "--profile", "fmu", "-p", "operant-fmu"])
        .current_dir(root())
        .status()
        .map_err(|e| e.to_string())?
        .success();
    if !ok {
        return Err("cargo build --profile fmu -p operant-fmu failed".into());
    }
    let lib = target_dir().join("fmu").join("liboperant_fmu.so");
    let so = std::fs::read(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    let start = match &state {
        Some(f) => Some(std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?),
        None => None,
    };
    std::fs::create_dir_all(&dist).map_err(|e| e.to_string())?;
    for (d, guid) in operant_fmu::descriptions() {
        let id = d.header.model_identifier;
        let out = dist.join(format!("{id}.fmu"));
        let tmp = dist.join(format!("{id}.fmu.tmp"));
        let file = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let mut z = zip::ZipWriter::new(file);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored)
            .unix_permissions(0o644);
        let mut add = |name: &str, bytes: &[u8], mode: u32| -> Result<(), String> {
            z.start_file(name, opts.unix_permissions(mode))
                .map_err(|e| e.to_string())?;
            z.write_all(bytes).map_err(|e| e.to_string())
        };
        add("modelDescription.xml", d.xml().as_bytes(), 0o644)?;
        add(&format!("binaries/linux64/{id}.so"), &so, 0o755)?;
        add(
            "documentation/index.html",
            doc_html(d, guid).as_bytes(),
            0o644,
        )?;
        if let (Some(s), true) = (&start, id.starts_with("OperantController")) {
            add(
                &format!("resources/{}", operant_fmu::controller::START_STATE),
                s,
                0o644,
            )?;
        }
        z.finish().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, &out).map_err(|e| e.to_string())?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("fmu") => {
            let flag = |f: &str| {
                args.iter()
                    .position(|a| a == f)
                    .and_then(|k| args.get(k + 1))
                    .map(PathBuf::from)
            };
            fmu(
                flag("--state"),
                flag("--out").unwrap_or_else(|| root().join("dist")),
            )
        }
        Some("model-description") => write_model_descriptions(),
        _ => Err(
            "usage: cargo xtask fmu [--state SNAPSHOT.json] | cargo xtask model-description".into(),
        ),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
