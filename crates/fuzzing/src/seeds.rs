//! A few well-formed inputs per target, to start the fuzzer where the
//! interesting code is (`cargo run -p operant-fuzzing --example seed`
//! writes them into `fuzz/corpus/`; the corpus test replays them too).

use operant_core::{Controller, Params, SensorLayout, Wheels};

/// The seeds of `target`.
pub fn seeds(target: &str) -> Vec<Vec<u8>> {
    match target {
        "khepera_line" => ["n,1,2,3,4,5,6,7,8", "D,10,-10", "e,3,4", "b,5,0"]
            .map(|s| s.as_bytes().to_vec())
            .to_vec(),
        "khepera_session" => vec![session(&[(2, "e,3,4\r\n"), (6, "n,1,2,3,4,5,6,7,8\r\n")])],
        "psos_stream" | "psos_client" => vec![pioneer()],
        "slcan" => vec![
            b"t21131122334\r".to_vec(),
            b"T0000021128AABBCCDD11223344\r\x07\r".to_vec(),
        ],
        "can_feedback" => vec![vec![
            0x21, 0x02, 8, 0, 100, 0, 10, 0, 0, 0, 0, 0x11, 0x02, 8, 1, 2, 3, 4, 5, 6, 7, 8,
        ]],
        "dbc" => {
            let mut d = include_bytes!("../../../tests/can/operant_rover.dbc").to_vec();
            d.push(0);
            d.extend([1, 2, 3, 4, 5, 6, 7, 8]);
            vec![d]
        }
        "mavlink_vehicle" => vec![mavlink()],
        "ros2_cdr" => ros2(),
        "zenoh_sense" => zenoh(),
        "params" => {
            let p = Params::default();
            let mut t = vec![0];
            t.extend(toml::to_string(&p).expect("toml").into_bytes());
            let mut j = vec![1];
            j.extend(serde_json::to_vec(&p).expect("json"));
            vec![t, j]
        }
        "snapshot" => {
            let mut c = Controller::new(
                Params::default(),
                SensorLayout::khepera(),
                Wheels::khepera(),
            )
            .expect("controller");
            crate::model::drive(&mut c, &mut crate::bytes::Bytes(&[]), 30);
            vec![serde_json::to_vec(&c.snapshot()).expect("json")]
        }
        "fmi_deserialize" => fmi_states(),
        "fmi_calls" => vec![
            // model 0, initialised; set reals, step, get a state into slot 0,
            // serialize it, deserialize into slot 1, set it, free both.
            vec![
                0, 0, 10, 0, 2, 0, 0, 1, 0, 40, 0, 40, 23, 0, 0, 1, 14, 0, 0, 1, 0, 18, 0, 0, 1, 0,
                1, 19, 0, 0, 1, 1, 1, 15, 0, 0, 1, 1, 16, 0, 0, 1, 0, 16, 0, 0, 4, 1,
            ],
        ],
        _ => Vec::new(),
    }
}

/// Khepera session input: (command selector, reply) pairs.
fn session(pairs: &[(u8, &str)]) -> Vec<u8> {
    let mut v = Vec::new();
    for (cmd, reply) in pairs {
        v.extend([*cmd, 5, reply.len() as u8]);
        v.extend(reply.as_bytes());
    }
    v
}

/// What the virtual Pioneer sends: the handshake answers and SIPs.
fn pioneer() -> Vec<u8> {
    let s = operant_sim::Scenario::builtin("pioneer_lab").expect("scenario");
    let mut v = pioneer_link::virtual_robot::VirtualPioneer::new(&s, 1, false);
    let mut out = Vec::new();
    for d in [[0u8], [1], [2], [1]] {
        v.handle(&d, 0.0, &mut out);
    }
    v.tick(0.2, &mut out);
    out
}

fn mavlink() -> Vec<u8> {
    use mavlink::dialects::common::*;
    let h = mavlink::MavHeader {
        system_id: 1,
        component_id: 1,
        sequence: 0,
    };
    let msgs = [
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_GROUND_ROVER,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            ..Default::default()
        }),
        MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
            min_distance: 10,
            max_distance: 400,
            current_distance: 120,
            id: 1,
            ..Default::default()
        }),
        MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
            distances: [300; 72],
            increment: 5,
            min_distance: 10,
            max_distance: 500,
            ..Default::default()
        }),
        MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            x: 1.0,
            y: 2.0,
            vx: 0.3,
            ..Default::default()
        }),
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            yaw: 0.5,
            ..Default::default()
        }),
    ];
    let mut out = Vec::new();
    for (i, m) in msgs.iter().enumerate() {
        if i % 2 == 0 {
            let _ = mavlink::write_v2_msg(&mut out, h, m);
        } else {
            let _ = mavlink::write_v1_msg(&mut out, h, m);
        }
    }
    out
}

fn ros2() -> Vec<Vec<u8>> {
    use ros2_link::msgs::*;
    let scan = LaserScan {
        angle_min: -1.0,
        angle_max: 1.0,
        angle_increment: 0.5,
        range_min: 0.1,
        range_max: 5.0,
        ranges: vec![1.0, 2.0, f32::INFINITY, 0.05, 3.0],
        ..LaserScan::default()
    };
    vec![
        scan.encode(),
        Twist {
            linear: [0.2, 0.0, 0.0],
            angular: [0.0, 0.0, 0.5],
        }
        .encode(),
        Odometry::default().encode(),
        Range::default().encode(),
    ]
}

fn zenoh() -> Vec<Vec<u8>> {
    use operant_zenoh::service::Format;
    let frame = serde_json::json!({
        "seq": 1, "time": 0.1,
        "proximity": [0, 100, 900, 0, 0, 0, 0, 0],
        "light": [400, 400, 400, 400, 400, 400, 400, 400],
        "collision": true,
        "train": {"period": 0.1},
    });
    let mut j = vec![0];
    j.extend(serde_json::to_vec(&frame).expect("json"));
    j.push(0);
    j.extend(b"!train_off");
    let sense: operant_zenoh::messages::Sense =
        serde_json::from_value(frame).expect("a sense frame");
    let mut c = vec![1];
    c.extend(Format::Cbor.encode(&sense).expect("cbor"));
    vec![j, c]
}

fn fmi_states() -> Vec<Vec<u8>> {
    use operant_fmu::abi::*;
    use operant_fmu::types::*;
    (0..operant_fmu::descriptions().len())
        .map(|k| {
            let mut v = vec![k as u8];
            let (_, g) = &operant_fmu::descriptions()[k];
            let g = std::ffi::CString::new(g.as_str()).expect("guid");
            // SAFETY: valid strings; a NULL slot; a buffer of the size asked.
            unsafe {
                let c = fmi2Instantiate(
                    c"seed".as_ptr(),
                    FMI2_CO_SIMULATION,
                    g.as_ptr(),
                    std::ptr::null(),
                    std::ptr::null(),
                    0,
                    0,
                );
                fmi2EnterInitializationMode(c);
                fmi2ExitInitializationMode(c);
                for i in 0..5 {
                    fmi2DoStep(c, f64::from(i) * 0.1, 0.1, 1);
                }
                let mut s = std::ptr::null_mut();
                fmi2GetFMUstate(c, &mut s);
                let mut n = 0;
                fmi2SerializedFMUstateSize(c, s, &mut n);
                let mut b = vec![0u8; n];
                fmi2SerializeFMUstate(c, s, b.as_mut_ptr() as *mut Fmi2Byte, n);
                fmi2FreeFMUstate(c, &mut s);
                fmi2FreeInstance(c);
                v.extend(b);
            }
            v
        })
        .collect()
}
