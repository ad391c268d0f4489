//! `store --storage-manager` (zenohd's storage manager, built in): without
//! a `plugins` section the router holds `<prefix>/*/snapshot` and answers
//! gets for it; a configured storage the plugin cannot start is an error,
//! not a router quietly running without it.

use operant_zenoh::net::free_loopback_endpoint;
use operant_zenoh::storage_manager::serve;
use operant_zenoh_wire::{Options, zenoh_config};
use std::time::{Duration, Instant};
use zenoh::Wait;

#[test]
fn the_default_storage_holds_a_put_snapshot_and_answers_a_get() {
    let endpoint = free_loopback_endpoint().unwrap();
    let router = serve(&Options {
        listen: vec![endpoint.clone()],
        ..Options::default()
    })
    .unwrap();
    let mut c = zenoh_config(&Options {
        connect: vec![endpoint.clone()],
        ..Options::default()
    })
    .unwrap();
    c.insert_json5("mode", "\"client\"").unwrap();
    let s = zenoh::open(c).wait().unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    let held = loop {
        // Until the router's storage subscriber is known to the client.
        s.put("operant/t1/snapshot", "{\"frames\":7}")
            .wait()
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let replies: Vec<_> = s
            .get("operant/*/snapshot")
            .timeout(Duration::from_secs(1))
            .wait()
            .unwrap()
            .iter()
            .filter_map(|r| r.into_result().ok())
            .map(|s| {
                (
                    s.key_expr().to_string(),
                    s.payload().try_to_string().unwrap().into_owned(),
                )
            })
            .collect();
        if !replies.is_empty() || Instant::now() > deadline {
            break replies;
        }
    };
    assert_eq!(
        held,
        [(
            "operant/t1/snapshot".to_string(),
            "{\"frames\":7}".to_string()
        )]
    );
    // Not every key: a robot's command is no state to keep.
    s.put("operant/t1/cmd", "{}").wait().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let other = s
        .get("operant/t1/cmd")
        .timeout(Duration::from_millis(500))
        .wait()
        .unwrap();
    assert!(other.recv().is_err(), "a cmd was stored");
    // Dropped, the router stops listening.
    drop(router);
    let addr = endpoint.trim_start_matches("tcp/");
    assert!(
        std::net::TcpListener::bind(addr).is_ok(),
        "{addr} still taken"
    );
}

#[test]
fn a_storage_on_an_unknown_volume_is_an_error_naming_it() {
    let dir = std::env::temp_dir().join(format!("operant-sm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("router.json5");
    std::fs::write(
        &file,
        r#"{plugins: {storage_manager: {storages: {
            kept: {key_expr: "operant/*/snapshot", volume: {id: "memory"}},
            lost: {key_expr: "operant/*/other", volume: {id: "no_such_volume"}}}}}}"#,
    )
    .unwrap();
    let endpoint = free_loopback_endpoint().unwrap();
    let err = serve(&Options {
        config_file: Some(file),
        listen: vec![endpoint.clone()],
        ..Options::default()
    })
    .err()
    .expect("a router without its storage");
    assert!(err.contains("lost") && !err.contains("kept"), "{err}");
    // And no router is left listening.
    let addr = endpoint.trim_start_matches("tcp/");
    assert!(
        std::net::TcpListener::bind(addr).is_ok(),
        "{addr} still taken"
    );
    let _ = std::fs::remove_dir_all(dir);
}
