//! Bad configuration is a clear message and a nonzero exit before anything is
//! sent; the wire behaviour is tested against pymavlink (tests/python/test_mavlink.py).

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_mavlink-link");

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("mavlink-link runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run with `args`, which must fail; its message.
fn refused(args: &[&str]) -> String {
    let o = run(args);
    assert!(!o.status.success(), "{}", stderr(&o));
    stderr(&o)
}

#[test]
fn a_malformed_target_is_refused_with_its_expected_form() {
    let e = refused(&["udpin:127.0.0.1:0", "--target", "one"]);
    assert!(
        e.contains("--target \"one\"") && e.contains("SYSTEM:COMPONENT"),
        "{e}"
    );
}

#[test]
fn a_signing_key_of_the_wrong_size_is_refused() {
    let dir = std::env::temp_dir().join(format!("mavlink-link-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let key = dir.join("short.key");
    std::fs::write(&key, "0123abcd\n").unwrap();
    let e = refused(&["udpin:127.0.0.1:0", "--signing-key", key.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        e.contains("short.key") && e.contains("32 bytes or 64 hex digits"),
        "{e}"
    );
}

#[test]
fn no_vehicle_is_a_timeout_that_names_the_address_and_the_wait() {
    let o = run(&["udpin:127.0.0.1:0", "--wait", "0.3"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("udpin:127.0.0.1:0") && e.contains("no vehicle heartbeat in 0.3 s"),
        "{e}"
    );
}

#[test]
fn an_unknown_address_scheme_is_refused() {
    let e = refused(&["carrier-pigeon:coop", "--wait", "0.3"]);
    assert!(e.contains("carrier-pigeon:coop"), "{e}");
}
