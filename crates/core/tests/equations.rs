//! Each equation of section 4 against values computed by hand.

use operant_core::equations::*;

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-12, "{a} != {b}");
}

#[test]
fn eq1_shunting_stm_normalises_and_a_zero_is_eq1() {
    let mut x = [0.0; 2];
    eq1_stm(&[1.0, 3.0], 0.0, &mut x);
    close(x[0], 0.25);
    close(x[1], 0.75);
    eq1_stm(&[1.0, 3.0], 4.0, &mut x);
    close(x[0], 1.0 / 8.0);
    close(x[1], 3.0 / 8.0);
    // Eq 1 is scale-invariant; the shunting form with A > 0 is not.
    let mut far = [0.0; 2];
    eq1_stm(&[0.1, 0.3], 4.0, &mut far);
    assert!(far[1] < x[1] / 5.0);
    eq1_stm(&[0.0, 0.0], 0.0, &mut x);
    assert_eq!(x, [0.0, 0.0]);
}

#[test]
fn eq2_drive_sums_weighted_cs_minus_threshold_plus_ucs() {
    close(eq2_drive(&[0.5, 0.25], &[0.2, 0.4], 0.1, 1.0), 1.1);
    close(eq2_drive(&[0.5, 0.25], &[0.2, 0.4], 0.1, 0.0), 0.1);
}

#[test]
fn eq3_eq4_polyvalent_cells_need_the_drive() {
    assert_eq!(eq4_f(0.3), 1.0);
    assert_eq!(eq4_f(0.0), 0.0);
    assert_eq!(eq4_f(-1.0), 0.0);
    let mut x2 = [9.0; 2];
    eq3_polyvalent(&[0.5, 0.25], eq4_f(0.3), &mut x2);
    assert_eq!(x2, [0.5, 0.25]);
    eq3_polyvalent(&[0.5, 0.25], eq4_f(-0.3), &mut x2);
    assert_eq!(x2, [0.0, 0.0]);
}

#[test]
fn eq5_drive_learning_decays_and_grows_with_firing() {
    let mut z = [0.5];
    eq5_drive_learning(&mut z, &[0.4], 0.9, 0.5, 1.0);
    close(z[0], 0.65);
    eq5_drive_learning(&mut z, &[0.4], 0.9, 0.5, 0.0);
    close(z[0], 0.585);
}

fn map11() -> MapGeometry {
    MapGeometry {
        nodes: 11,
        a_w: 0.5,
        w_m: 8.0,
    }
}

#[test]
fn eq6_node_from_desired_angular_velocity() {
    let m = map11(); // centre 5, N(a_w + 0.5 w_m) = 10 * 4.5 = 45
    close(m.eq6_node(0.0), 5.0);
    close(m.eq6_node(1.0), 5.0 + 45.0 * 0.5 / 8.0);
    close(m.eq6_node(-1.0), 5.0 - 45.0 * 0.5 / 8.0);
    close(m.eq6_node(1e9), 10.0); // clamped to the map
    close(m.eq6_node(f64::NEG_INFINITY), 0.0);
}

#[test]
fn eq10_angular_velocity_from_winning_node() {
    let m = map11();
    close(m.eq10_angular_velocity(5), 0.0);
    close(m.eq10_angular_velocity(6), 8.0 / 37.0);
    close(m.eq10_angular_velocity(4), -8.0 / 37.0);
    close(m.eq10_angular_velocity(10), 8.0); // w_m / (2 a_w)
    close(m.eq10_angular_velocity(0), -8.0);
    close(m.max_angular_velocity(), 8.0);
}

#[test]
fn eq6_and_eq10_invert_each_other() {
    let m = map11();
    for j in 0..11 {
        close(m.eq6_node(m.eq10_angular_velocity(j)), j as f64);
    }
}

#[test]
fn eq8_gaussian_value_and_whole_map() {
    close(eq8_gaussian(3, 2.0, 2.0), (-0.25f64).exp());
    let mut gx = [0.0; 11];
    GaussianKernel::new(1.5).map(6.3, &mut gx);
    for (j, g) in gx.iter().enumerate() {
        close(*g, eq8_gaussian(j, 6.3, 1.5));
    }
    assert_eq!(argmax(&gx), 6); // G(t), the node nearest n_d
}

#[test]
#[cfg_attr(
    miri,
    ignore = "Miri perturbs libm's exp on purpose, so libm is no reference there"
)]
fn eq8_kernel_agrees_with_libm_to_a_few_ulp_at_the_default_sigma() {
    // sigma = 20: the kernel's exponentials take the polynomial path.
    let mut gx = [0.0; 11];
    for k in 0..=200 {
        let n_d = k as f64 * 0.05;
        let g = GaussianKernel::new(20.0).map(n_d, &mut gx);
        assert_eq!(g, argmax(&gx), "n_d {n_d}");
        for (j, v) in gx.iter().enumerate() {
            let exact = eq8_gaussian(j, n_d, 20.0);
            assert!(
                (v - exact).abs() <= 8.0 * f64::EPSILON * exact,
                "n_d {n_d}, node {j}: {v} vs {exact}"
            );
        }
    }
}

#[test]
fn eq8_peak_g_is_the_nearest_node_and_the_lower_one_half_way() {
    assert_eq!(GaussianKernel::peak(3.49, 7), 3);
    assert_eq!(GaussianKernel::peak(3.51, 7), 4);
    assert_eq!(GaussianKernel::peak(3.5, 7), 3); // argmax takes the first of equals
    assert_eq!(GaussianKernel::peak(-2.0, 7), 0);
    assert_eq!(GaussianKernel::peak(9.0, 7), 6);
    assert_eq!(GaussianKernel::peak(0.5, 1), 0);
}

#[test]
fn eq7_inhibitory_learning_moves_toward_minus_target() {
    // zm = -0.1, x2 = 0.5, gx = 0.8 one node from G: target 0.8 / 2 = 0.4.
    let mut target = [0.0; 2];
    credit_profile(&[1.0, 0.8], 0, &mut target);
    assert_eq!(target, [1.0, 0.4]);
    let mut zm = [0.0, -0.1]; // one CS, two nodes
    eq7_inhibitory(&mut zm, &[0.5], &target, 0.5);
    close(zm[0], -0.25);
    close(zm[1], -0.1 - 0.25 * (0.4 - 0.1));
}

#[test]
fn eq9_map_adds_learned_gaussians_to_the_desired_one() {
    let gx = [1.0, 0.5];
    let zm = [-0.2, -0.4, 0.0, -0.1]; // CS 0 over nodes 0, 1; then CS 1
    let mut xm = [0.0; 2];
    eq9_map(&gx, &[0.5, 1.0], &zm, &mut xm);
    close(xm[0], 0.9);
    close(xm[1], 0.2);
}

#[test]
fn eq11_excitatory_learning_moves_toward_target() {
    let mut zm = [0.1];
    eq11_excitatory(&mut zm, &[0.5], &[0.4], 0.5);
    close(zm[0], 0.175);
}

#[test]
fn wheels_decompose_forward_speed_and_omega() {
    let w = operant_core::Wheels {
        base: 0.053,
        cruise_speed: 0.04,
        max_speed: 1.0,
    };
    let (l, r) = w.decompose(0.04, 1.0);
    close(l, 0.0135);
    close(r, 0.0665);
    let (l, r) = w.decompose(0.04, 100.0); // scaled to max, curvature kept
    close(r, 1.0);
    close(l, -2.61 / 2.69);
}

#[test]
fn polarity_complements_range_sensors() {
    use operant_core::Polarity;
    close(Polarity::Range { max: 5000.0 }.input(1000.0), 0.8);
    close(
        Polarity::Proximity { full_scale: 1023.0 }.input(1023.0),
        1.0,
    );
    close(Polarity::Proximity { full_scale: 1023.0 }.input(-5.0), 0.0);
    close(Polarity::Range { max: 500.0 }.input(600.0), 0.0);
}

#[test]
fn least_inhibited_is_the_largest_conditioned_input_and_none_when_flat() {
    let gx = [0.1, 0.5, 1.0, 0.5, 0.1];
    // xm = gx + inhibition; node 4 is the least inhibited (-0.1).
    let inh = [-0.6, -0.9, -1.2, -0.5, -0.1];
    let xm: Vec<f64> = gx.iter().zip(&inh).map(|(g, i)| g + i).collect();
    let mut s = [0.0; 5];
    // Eq 9's argmax would be node 3 (0.0); escaping takes node 4.
    assert_eq!(argmax(&xm), 3);
    assert_eq!(least_inhibited(&xm, &gx, &mut s), Some(4));
    // Nothing learned: the same inhibition on every node picks nothing.
    assert_eq!(least_inhibited(&gx, &gx, &mut s), None);
}
