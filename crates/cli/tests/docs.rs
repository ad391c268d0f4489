//! The documents a user reads: the README is short and starts with the two
//! commands, every relative link in README.md and docs/ (and the other
//! top-level documents) resolves to a file and, with a `#fragment`, to a
//! heading in it; no document names an issue number, and nothing in the
//! repository points to the shared folder outside it.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn documents() -> Vec<PathBuf> {
    let r = root();
    let mut v: Vec<PathBuf> = [
        "README.md",
        "BENCHMARKS.md",
        "RELIABILITY.md",
        "CHANGELOG.md",
    ]
    .iter()
    .map(|f| r.join(f))
    .collect();
    for e in std::fs::read_dir(r.join("docs")).expect("docs/") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "md") {
            v.push(p);
        }
    }
    v.sort();
    v
}

/// GitHub's anchor for a heading: lower case, punctuation but `-` and `_`
/// dropped, spaces to `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> HashSet<String> {
    let mut in_code = false;
    let mut out = HashSet::new();
    for l in text.lines() {
        if l.trim_start().starts_with("```") {
            in_code = !in_code;
        } else if !in_code && l.starts_with('#') {
            out.insert(slug(l.trim_start_matches('#')));
        }
    }
    out
}

/// `(text, target)` of every inline link outside code blocks and spans.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_code = false;
    for l in text.lines() {
        if l.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        // Drop code spans.
        let mut clean = String::new();
        for (i, part) in l.split('`').enumerate() {
            if i % 2 == 0 {
                clean.push_str(part);
            }
        }
        let b = clean.as_bytes();
        let mut i = 0;
        while let Some(k) = clean[i..].find("](") {
            let start = i + k + 2;
            let Some(end) = clean[start..].find(')') else {
                break;
            };
            out.push(clean[start..start + end].to_string());
            i = start + end;
            if i >= b.len() {
                break;
            }
        }
    }
    out
}

#[test]
fn every_relative_link_resolves_to_a_file_and_a_heading() {
    let mut bad = Vec::new();
    let docs = documents();
    assert!(
        docs.len() >= 10,
        "README, BENCHMARKS, RELIABILITY, CHANGELOG and docs/ ({})",
        docs.len()
    );
    for d in &docs {
        let text = std::fs::read_to_string(d).expect("read");
        for target in links(&text) {
            if target.starts_with("http://")
                || target.starts_with("https://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            let (file, frag) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            let path = if file.is_empty() {
                d.clone()
            } else {
                d.parent().expect("dir").join(file)
            };
            if !path.exists() {
                bad.push(format!("{}: {target}: no such file", d.display()));
                continue;
            }
            if let Some(a) = frag {
                let t = std::fs::read_to_string(&path).unwrap_or_default();
                if !anchors(&t).contains(a) {
                    bad.push(format!("{}: {target}: no heading #{a}", d.display()));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_readme_is_short_and_starts_with_the_two_commands() {
    let text = std::fs::read_to_string(root().join("README.md")).expect("README");
    let n = text.lines().count();
    assert!(n <= 200, "README.md is {n} lines");
    let first = text
        .lines()
        .find(|l| l.starts_with("## "))
        .expect("a section");
    assert_eq!(first, "## The two commands");
    assert!(text.contains("cargo run --release -p operant -- reproduce"));
    assert!(text.contains("bash tests/run_all.sh"));
    let ci = std::fs::read_to_string(root().join(".ci/run")).expect(".ci/run");
    assert!(
        ci.contains("tests/run_all.sh"),
        ".ci/run calls the test command"
    );
}

#[test]
fn no_document_names_an_issue_and_nothing_points_outside_the_repository() {
    for d in documents() {
        let text = std::fs::read_to_string(&d).expect("read");
        let lower = text.to_lowercase();
        assert!(!lower.contains("issue #"), "{} names an issue", d.display());
    }
    let mut files = Vec::new();
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).expect("dir") {
            let p = e.expect("entry").path();
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if p.is_dir() {
                if !name.starts_with('.')
                    && !["target", "corpus", "artifacts", "out", "dist"].contains(&name)
                {
                    walk(&p, out);
                }
            } else {
                out.push(p);
            }
        }
    }
    walk(&root(), &mut files);
    let needle = ["..", "/shared"].concat();
    let mut bad = Vec::new();
    for f in files {
        if let Ok(text) = std::fs::read_to_string(&f)
            && text.contains(&needle)
        {
            bad.push(f.display().to_string());
        }
    }
    assert!(bad.is_empty(), "point outside the repository: {bad:?}");
}

#[test]
fn the_checks_catch_what_they_are_for() {
    assert_eq!(
        slug("## 1. Khepera I and II (K-Team serial protocol)".trim_start_matches('#')),
        "1-khepera-i-and-ii-k-team-serial-protocol"
    );
    assert_eq!(links("see [a](b.md#c) and `[x](y)`"), vec!["b.md#c"]);
    assert!(anchors("# A b\n```\n# not\n```\n").contains("a-b"));
    assert!(!anchors("# A b\n```\n# not\n```\n").contains("not"));
}
