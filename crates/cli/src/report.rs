//! What one experiment produced: JSON, CSV tables, figures, and claims set
//! beside the paper's; and writing it all to the output directory.

use crate::plot::{self, Figure};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One of the paper's claims, our number, and whether our bar was met.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// What is compared.
    pub what: String,
    /// What the paper reports or shows.
    pub paper: String,
    /// What we measured.
    pub ours: String,
    /// Our bar: met, missed, or none set (informational).
    pub pass: Option<bool>,
}

impl Claim {
    /// A claim with a bar.
    pub fn bar(what: &str, paper: &str, ours: String, pass: bool) -> Self {
        Self {
            what: what.into(),
            paper: paper.into(),
            ours,
            pass: Some(pass),
        }
    }

    /// A number reported beside the paper's, with no bar.
    pub fn info(what: &str, paper: &str, ours: String) -> Self {
        Self {
            what: what.into(),
            paper: paper.into(),
            ours,
            pass: None,
        }
    }
}

/// A figure and its caption.
#[derive(Debug, Clone)]
pub struct Plot {
    /// File stem under the output directory (`stem.svg`, `stem.png`).
    pub stem: String,
    /// The figure.
    pub figure: Figure,
    /// One line for the report.
    pub caption: String,
}

/// Everything one experiment produced.
#[derive(Debug, Clone)]
pub struct Report {
    /// File stem and subcommand-like name, e.g. `learning_curve_khepera`.
    pub name: String,
    /// Heading in the report.
    pub title: String,
    /// The experiment's JSON (documented in docs/cli.md).
    pub json: serde_json::Value,
    /// Data files beside the JSON (CSV tables, saved controllers): (file name, contents).
    pub data: Vec<(String, String)>,
    /// Figures.
    pub plots: Vec<Plot>,
    /// Claims beside the paper's.
    pub claims: Vec<Claim>,
}

pub use operant_store::write_atomic;

impl Report {
    /// The JSON document written to `<name>.json`: the experiment's own fields
    /// plus `claims`.
    pub fn document(&self) -> serde_json::Value {
        let mut v = self.json.clone();
        if let serde_json::Value::Object(m) = &mut v {
            m.insert(
                "claims".into(),
                serde_json::to_value(&self.claims).unwrap_or_default(),
            );
        }
        v
    }

    /// Write JSON, CSVs and figures under `dir`; returns the files written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let mut files = Vec::new();
        let json = dir.join(format!("{}.json", self.name));
        let text = serde_json::to_string_pretty(&self.document()).map_err(|e| e.to_string())?;
        write_atomic(&json, text.as_bytes())?;
        files.push(json);
        for (name, body) in &self.data {
            let p = dir.join(name);
            write_atomic(&p, body.as_bytes())?;
            files.push(p);
        }
        for plot in &self.plots {
            let stem = dir.join(&plot.stem);
            plot::save(&plot.figure, &stem)?;
            files.push(stem.with_extension("svg"));
            files.push(stem.with_extension("png"));
        }
        Ok(files)
    }
}

/// A CSV table from a header and rows (numbers written with `{}`: round-trip exact).
pub fn csv(header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.join(","));
        s.push('\n');
    }
    s
}

/// `report.md`: every figure beside the paper's claim and our number.
pub fn markdown(reports: &[Report], header: &str) -> String {
    let mut s = String::from("# operant: the paper's results, reproduced\n\n");
    s.push_str(header);
    s.push_str("\n\n| Experiment | Claim | Paper | Ours | Bar |\n|---|---|---|---|---|\n");
    for r in reports {
        for c in &r.claims {
            let bar = match c.pass {
                Some(true) => "met",
                Some(false) => "**missed**",
                None => "-",
            };
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} |\n",
                r.title, c.what, c.paper, c.ours, bar
            ));
        }
    }
    for r in reports {
        s.push_str(&format!("\n## {}\n\n", r.title));
        for c in &r.claims {
            s.push_str(&format!(
                "- {}: paper {}; ours {}{}\n",
                c.what,
                c.paper,
                c.ours,
                match c.pass {
                    Some(true) => " (bar met)",
                    Some(false) => " (**bar missed**)",
                    None => "",
                }
            ));
        }
        for p in &r.plots {
            s.push_str(&format!(
                "\n![{}]({}.png)\n\n{} ([SVG]({}.svg))\n",
                p.caption, p.stem, p.caption, p.stem
            ));
        }
        let files: Vec<String> = std::iter::once(format!("`{}.json`", r.name))
            .chain(r.data.iter().map(|(n, _)| format!("`{n}`")))
            .collect();
        s.push_str(&format!("\nData: {}.\n", files.join(", ")));
    }
    s
}
