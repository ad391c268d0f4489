//! The `operant` binary as a user runs it: files written, JSON on stdout,
//! determinism, and clear errors for bad input.

use std::path::PathBuf;
use std::process::Command;

fn operant() -> Command {
    Command::new(env!("CARGO_BIN_EXE_operant"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("operant-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn learning_curve_json_on_stdout_and_files_on_disk_same_seed_same_bytes() {
    let out = tmp("lc");
    let run = || {
        operant()
            .args([
                "experiment",
                "learning-curve",
                "--trials",
                "2",
                "--json",
                "-",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let a = run();
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).expect("JSON on stdout");
    let pts = v["points"].as_array().expect("points");
    assert_eq!(pts.len(), 17, "0, 5, ..., 80 training collisions");
    for p in pts {
        for k in ["training_collisions", "median", "min", "max"] {
            assert!(p[k].is_number(), "{k} in {p}");
        }
    }
    let png = std::fs::read(out.join("learning_curve_khepera.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("learning_curve_khepera.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("training collisions"));
    let csv = std::fs::read_to_string(out.join("learning_curve_khepera.csv")).unwrap();
    assert!(csv.starts_with("training_collisions,median,min,max"));
    assert_eq!(csv.lines().count(), 18);
    let b = run();
    assert_eq!(a.stdout, b.stdout, "same seed, same JSON, bit for bit");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn reproduce_writes_a_report_that_shows_every_figure() {
    let out = tmp("all");
    let r = operant()
        .args([
            "reproduce",
            "--trials",
            "1",
            "--wander-trials",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let mut pngs = 0;
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if let Some(stem) = name.strip_suffix(".png") {
            pngs += 1;
            assert!(
                md.contains(&format!("]({stem}.png)")),
                "report lacks {name}"
            );
            assert!(out.join(format!("{stem}.svg")).exists());
        }
        assert!(!name.contains(".tmp"), "temporary file left: {name}");
    }
    assert_eq!(
        pngs, 17,
        "figures: Fig 11 and its paths x2, Fig 13 x2, Fig 12 and drive x2, approach x2, multi-drive, hunger x2, target, sweep"
    );
    assert!(out.join("sweep.csv").exists());
    for exp in [
        "Fig 11",
        "Fig 12",
        "Fig 13: wandering after training, khepera2",
        "Fig 13: wandering after training, pioneer1",
        "Fig 9",
        "Figs 5, 15",
        "section 4.2",
        "section 5",
    ] {
        assert!(md.contains(exp), "report lacks {exp}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn unknown_experiment_and_bad_params_are_clear_errors() {
    let r = operant().args(["experiment", "nope"]).output().unwrap();
    assert!(!r.status.success());
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(e.contains("learning-curve") && e.contains("sweep"), "{e}");

    let dir = tmp("params");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "nodez = 7\n").unwrap();
    let r = operant()
        .args(["experiment", "hunger", "--params"])
        .arg(&bad)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(e.contains("bad.toml") && e.contains("nodez"), "{e}");
    std::fs::write(&bad, "m = 3.0\n").unwrap();
    let r = operant()
        .args(["experiment", "hunger", "--params"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("m"));
    assert!(
        !dir.join("hunger.json").exists(),
        "nothing written on error"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_flag_exits_2_when_a_bar_is_missed_and_0_when_all_are_met() {
    let out = tmp("check");
    let ok = operant()
        .args(["experiment", "hunger", "--check", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert_eq!(ok.code(), Some(0));
    // One trial of 5 collisions cannot reach the Fig 11 bars.
    let dir = out.join("p");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("slow.toml");
    std::fs::write(&f, "m = 0.0\n").unwrap();
    let missed = operant()
        .args([
            "experiment",
            "learning-curve",
            "--trials",
            "1",
            "--check",
            "--params",
        ])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert_eq!(missed.code(), Some(2));
    let _ = std::fs::remove_dir_all(&out);
}
