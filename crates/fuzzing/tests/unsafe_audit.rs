//! No `unsafe` in the workspace without its reason: every unsafe block has a
//! `// SAFETY:` comment on it or just above it, every unsafe function a
//! `# Safety` section in its doc comment.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("dir") {
        let p = e.expect("entry").path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            if ![
                "target",
                ".git",
                ".venv",
                ".venv-enki",
                "corpus",
                "artifacts",
            ]
            .contains(&name)
            {
                rust_files(&p, out);
            }
        } else if name.ends_with(".rs") {
            out.push(p);
        }
    }
}

/// The problems in one file's text.
fn audit(text: &str) -> Vec<(usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut bad = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let code = l.split("//").next().unwrap_or("");
        let above = |n: usize| {
            lines[i.saturating_sub(n)..=i]
                .iter()
                .any(|x| x.contains("SAFETY:"))
        };
        if code.contains("unsafe {") && !above(3) {
            bad.push((
                i + 1,
                format!("unsafe block without a SAFETY comment: {}", l.trim()),
            ));
        }
        if code.contains("unsafe fn")
            || code.contains("unsafe extern \"C\" fn")
            || code.contains("unsafe impl")
        {
            if code.contains("unsafe impl") {
                if !above(3) {
                    bad.push((
                        i + 1,
                        format!("unsafe impl without a SAFETY comment: {}", l.trim()),
                    ));
                }
                continue;
            }
            // The doc comment above (skipping attributes).
            let mut j = i;
            let mut ok = false;
            while j > 0 {
                j -= 1;
                let t = lines[j].trim();
                if t.starts_with("#[") || t.starts_with("#![") || t.starts_with(')') {
                    continue;
                }
                if !t.starts_with("///") {
                    break;
                }
                if t.contains("# Safety") {
                    ok = true;
                    break;
                }
            }
            // Types of function pointers (`Option<unsafe extern "C" fn ...>`) are not functions.
            let is_type = code.contains("Option<")
                || code.trim_start().starts_with("unsafe extern \"C\" fn(");
            if !ok && !is_type {
                bad.push((
                    i + 1,
                    format!("unsafe fn without a # Safety doc: {}", l.trim()),
                ));
            }
        }
    }
    bad
}

#[test]
fn every_unsafe_in_the_workspace_says_why_it_is_sound() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    rust_files(&root.join("crates"), &mut files);
    rust_files(&root.join("fuzz"), &mut files);
    rust_files(&root.join("xtask"), &mut files);
    let mut problems = Vec::new();
    for f in &files {
        if f.ends_with("unsafe_audit.rs") {
            continue;
        }
        let text = std::fs::read_to_string(f).expect("read");
        for (n, p) in audit(&text) {
            problems.push(format!("{}:{n}: {p}", f.display()));
        }
    }
    assert!(files.len() > 50, "found the sources ({})", files.len());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_audit_catches_what_it_is_for() {
    assert_eq!(audit("fn f() { unsafe { g() } }").len(), 1);
    assert!(audit("// SAFETY: g has no preconditions.\nunsafe { g() }").is_empty());
    assert_eq!(audit("/// Does f.\npub unsafe fn f() {}").len(), 1);
    assert!(
        audit("/// Does f.\n///\n/// # Safety\n/// None.\n#[inline]\npub unsafe fn f() {}")
            .is_empty()
    );
    assert!(audit("pub logger: Option<unsafe extern \"C\" fn(i32)>,").is_empty());
}
