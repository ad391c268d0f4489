//! Property tests: bounds that hold for any input sequence.

mod common;
use operant_core::equations::*;
use operant_core::{
    Controller, Credit, Error, MapLearning, Params, SensorFrame, SensorLayout, Wheels,
};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0..1100.0f64,
        1 => -1e300..1e300f64,
        1 => Just(0.0),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN),
    ]
}

fn frame() -> impl Strategy<Value = SensorFrame> {
    (
        prop::collection::vec(finite(), 8),
        prop::collection::vec(finite(), 8),
        any::<bool>(),
        finite(),
    )
        .prop_map(|(proximity, light, collision, target_angle)| SensorFrame {
            proximity,
            light,
            collision,
            target_angle,
        })
}

fn params() -> impl Strategy<Value = Params> {
    (
        prop_oneof![Just(MapLearning::UcsOnly), Just(MapLearning::DriveFiring)],
        prop_oneof![
            Just(Credit::Desired),
            Just(Credit::Executed),
            Just(Credit::Both)
        ],
        0.0..0.95f64,
        0.0..=1.0f64,
        any::<bool>(),
        2usize..16,
    )
        .prop_map(
            |(map_learning, credit, stm_trace, m, hunger_cycle, nodes)| Params {
                map_learning,
                credit,
                stm_trace,
                m,
                hunger_cycle,
                nodes,
                t_y: -0.01, // drives fire on anything: the weights move every step
                p: 1.0,
                l: 1.0,
                ..Params::default()
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn eq1_x_in_unit_interval_and_sums_to_at_most_one(
        inputs in prop::collection::vec(0.0..1e6f64, 1..32),
        a in 0.0..10.0f64,
    ) {
        let mut x = vec![0.0; inputs.len()];
        eq1_stm(&inputs, a, &mut x);
        prop_assert!(x.iter().all(|v| (0.0..=1.0).contains(v)));
        prop_assert!(x.iter().sum::<f64>() <= 1.0 + 1e-12);
    }

    #[test]
    fn eq7_and_eq11_keep_weights_bounded_for_any_sequence(
        p in params(),
        frames in prop::collection::vec(frame(), 1..60),
    ) {
        let mut c = Controller::new(p, SensorLayout::khepera(), Wheels::khepera()).unwrap();
        for f in &frames {
            c.step(f).unwrap();
            let s = c.state();
            prop_assert!(s.zm_fear.iter().all(|z| (-1.0..=0.0).contains(z)), "eq 7: {:?}", s.zm_fear);
            prop_assert!(s.zm_pleasure.iter().all(|z| (0.0..=1.0).contains(z)), "eq 11: {:?}", s.zm_pleasure);
            prop_assert!(c.stm().iter().all(|x| (0.0..=1.0).contains(x)));
        }
    }

    #[test]
    fn no_nan_or_infinity_from_finite_input(
        p in params(),
        frames in prop::collection::vec(frame(), 1..40),
    ) {
        let mut c = Controller::new(p, SensorLayout::khepera(), Wheels::khepera()).unwrap();
        for f in &frames {
            let cmd = c.step(f).unwrap();
            for v in [cmd.omega, cmd.wheel_left, cmd.wheel_right, cmd.fear, cmd.pleasure, cmd.hunger] {
                prop_assert!(v.is_finite(), "{cmd:?}");
            }
            prop_assert!((cmd.winner as usize) < c.params().nodes);
        }
        prop_assert!(c.state().check(16, c.params().nodes).is_ok());
    }

    #[test]
    fn eq6_and_eq10_invert_on_node_centres(
        nodes in 2usize..200,
        a_w in 0.05..5.0f64,
        w_m in 0.1..50.0f64,
    ) {
        let m = MapGeometry { nodes, a_w, w_m };
        for j in 0..nodes {
            let w = m.eq10_angular_velocity(j);
            prop_assert!(w.is_finite() && w.abs() <= m.max_angular_velocity() * (1.0 + 1e-12));
            prop_assert!((m.eq6_node(w) - j as f64).abs() < 1e-9, "node {j}: {}", m.eq6_node(w));
        }
    }

    #[test]
    fn eq8_whole_map_matches_the_definition(n_d in 0.0..100.0f64, sigma in 0.3..30.0f64) {
        let mut gx = vec![0.0; 101];
        let g = GaussianKernel::new(sigma).map(n_d, &mut gx);
        for (j, v) in gx.iter().enumerate() {
            prop_assert!((v - eq8_gaussian(j, n_d, sigma)).abs() < 1e-12);
        }
        // G, the returned peak, is the exact Gaussian's largest value.
        let exact: Vec<f64> = (0..101).map(|j| eq8_gaussian(j, n_d, sigma)).collect();
        prop_assert!(exact[g] >= exact[argmax(&exact)] * (1.0 - 1e-12), "G {g} for n_d {n_d}");
    }

    #[test]
    fn non_finite_or_wrong_length_input_is_a_typed_error(
        f in frame(),
        bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        index in 0usize..8,
        which in 0u8..3,
        extra in 1usize..4,
    ) {
        let mut c = Controller::new(Params::default(), SensorLayout::khepera(), Wheels::khepera()).unwrap();
        let mut g = f.clone();
        let field = match which {
            0 => { g.proximity[index] = bad; "proximity" }
            1 => { g.light[index] = bad; "light" }
            _ => { g.target_angle = bad; "target_angle" }
        };
        match c.step(&g) {
            Err(Error::NonFinite { field: got, .. }) => prop_assert_eq!(got, field),
            other => prop_assert!(false, "expected NonFinite, got {:?}", other),
        }
        let mut g = f;
        g.light.extend(std::iter::repeat_n(1.0, extra));
        prop_assert_eq!(
            c.step(&g),
            Err(Error::Length { field: "light", expected: 8, got: 8 + extra })
        );
        prop_assert_eq!(c.state().steps, 0);
    }
}
