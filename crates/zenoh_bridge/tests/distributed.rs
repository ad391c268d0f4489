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
    let steps = operant_sim::training::diagonal_steps(&body, &sc);
    let config = operant_sim::training::config(
        &body,
        operant_sim::training::Order::Explore,
        steps,
        true,
        operant_sim::training::Manoeuvre::Sensed,
        1,
    );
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
    sim.train(&mut c, 50).unwrap();
    c.control("learn_off").unwrap();
    let after = sim.run(&mut c, 500).unwrap();
    assert!(before >= 400, "untrained: {before} collision steps of 500");
    assert!(after <= 10, "after 50 training collisions: {after} of 500");
    let st = running.service.lock().unwrap().status("k1", 0.0).unwrap();
    assert!(st.collisions >= 50 && st.malformed == 0, "{st:?}");
    running.stop().unwrap();
}
