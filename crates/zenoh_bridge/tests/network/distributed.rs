//! The whole loop over zenoh on loopback: a simulated Khepera learns to avoid
//! obstacles through the service (Fig 11's bar, through the network).

use operant_zenoh::net::serve_loopback;
use operant_zenoh::robot::{Client, SimRobot};
use operant_zenoh::service::Config;

#[test]
fn a_sim_robot_learns_to_avoid_obstacles_through_the_service() {
    let (running, client_opts) = serve_loopback(Config::default()).unwrap();
    let body = operant_sim::Body::khepera().all_sensors();
    let sc = operant_sim::Scenario::builtin("khepera_cluttered").unwrap();
    let mut c = Client::open(&client_opts, "k1").unwrap();
    // Subscriptions take a moment to reach the other side.
    let config = operant_sim::training::protocol(&body, 1);
    let mut sim = SimRobot::new(body, &sc, 1, config);
    let mut ready = false;
    for _ in 0..50 {
        c.timeout = std::time::Duration::from_millis(200);
        if sim.run(&mut c, 1).is_ok() {
            ready = true;
            break;
        }
    }
    assert!(ready, "the service answered");
    c.timeout = std::time::Duration::from_secs(5);
    c.control("learn_off").unwrap();
    let before = sim.run(&mut c, 500).unwrap();
    c.control("learn_on").unwrap();
    sim.train(&mut c, 80).unwrap();
    c.control("learn_off").unwrap();
    let after = sim.run(&mut c, 500).unwrap();
    assert!(before >= 400, "untrained: {before} collision steps of 500");
    assert!(after <= 10, "after 80 training collisions: {after} of 500");
    let st = running.service.lock().unwrap().status("k1", 0.0).unwrap();
    assert!(st.collisions >= 80 && st.malformed == 0, "{st:?}");
    running.stop().unwrap();
}

/// Section 5's protocol run by the service for a simulated robot gives, bit
/// for bit, the learned state the simulator gives when it trains the same
/// robot (same seed, same settings) itself: one protocol, two doors.
#[test]
fn training_through_the_service_learns_what_the_simulator_learns_bit_for_bit() {
    use operant_core::{Controller, Params};
    use operant_sim::training::{Explorer, protocol};
    let (running, client_opts) = serve_loopback(Config::default()).unwrap();
    let body = operant_sim::Body::khepera().all_sensors();
    let sc = operant_sim::Scenario::builtin("khepera_cluttered").unwrap();
    let (seed, collisions) = (4, 20);
    let cfg = protocol(&body, seed);
    let mut c = Client::open(&client_opts, "twin").unwrap();
    // Wait until the service answers (its control queryable replies even
    // before the robot exists), so that no training frame is lost.
    let ready = (0..50).any(|_| {
        c.timeout = std::time::Duration::from_millis(200);
        match c.control("train_off") {
            Ok(_) => true,
            Err(e) => e.contains("no robot"),
        }
    });
    assert!(ready, "the service answered");
    c.timeout = std::time::Duration::from_secs(5);
    let mut sim = SimRobot::new(body.clone(), &sc, seed, cfg.clone());
    let steps = sim.train(&mut c, collisions).unwrap();
    let remote = running.service.lock().unwrap().robots["twin"]
        .ctl
        .snapshot();
    running.stop().unwrap();

    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let mut world = operant_sim::World::new(body.clone(), &sc, seed);
    let mut ex = Explorer::new(&ctl, &body, cfg).unwrap();
    let mut direct = 0;
    while ex.trainer.counts().training_collisions < collisions {
        ex.step(&mut ctl, &mut world);
        direct += 1;
    }
    assert_eq!(steps, direct, "the same number of protocol cycles");
    assert_eq!(
        serde_json::to_string(&remote).unwrap(),
        serde_json::to_string(&ctl.snapshot()).unwrap()
    );
    assert!(remote.state.zm_fear.iter().any(|&w| w < 0.0), "it learned");
}

/// A robot that starts before its service (both behind one router): its
/// first frame is dropped, as no subscriber has heard of it yet, and is
/// sent again until the service, once up, answers it.
#[test]
fn a_robot_started_before_its_service_is_answered_once_the_service_is_up() {
    use operant_zenoh::messages::Sense;
    use operant_zenoh::net::{free_loopback_endpoint, serve};
    use operant_zenoh_wire::{Options, options::zenoh_config};
    use zenoh::Wait;
    let endpoint = free_loopback_endpoint().unwrap();
    let hub = Options {
        listen: vec![endpoint.clone()],
        ..Options::default()
    };
    let mut c = zenoh_config(&hub).unwrap();
    c.insert_json5("mode", "\"router\"").unwrap();
    let router = zenoh::open(c).wait().unwrap();
    let peer = Options {
        connect: vec![endpoint],
        ..Options::default()
    };
    let mut robot = Client::open(&peer, "early").unwrap();
    robot.timeout = std::time::Duration::from_secs(8);
    let exchange = std::thread::spawn(move || {
        let sense = Sense {
            proximity: vec![0.0; 8],
            light: vec![500.0; 8],
            layout: Some(operant_zenoh::messages::LayoutDecl::Preset(
                "khepera".into(),
            )),
            ..Sense::default()
        };
        robot.exchange(sense)
    });
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let running = serve(&peer, Config::default()).unwrap();
    let cmd = exchange
        .join()
        .unwrap()
        .expect("answered once the service is up");
    assert_eq!(cmd.seq, 1);
    let st = running
        .service
        .lock()
        .unwrap()
        .status("early", 0.0)
        .unwrap();
    assert_eq!(st.frames, 1, "the frame sent again was stepped once");
    running.stop().unwrap();
    drop(router);
}
