//! A Braitenberg avoider (vehicle 3b style): each wheel slows with the
//! proximity readings on the opposite side. The hand-wired reference the
//! learned controller is compared against, and the controller of the Enki
//! benchmark harness (`benches/enki`).

use operant_core::SensorFrame;

/// Wheel speeds (left, right) from normalised proximities `p` (0 far, 1 touching),
/// with each CS's heading in degrees (left positive).
pub fn wheels(p: &[f64], headings_deg: &[f64], cruise: f64) -> (f64, f64) {
    let (mut left, mut right) = (0.0, 0.0);
    for (&x, &h) in p.iter().zip(headings_deg) {
        let w = (1.0 - h.abs() / 180.0).max(0.0);
        if h > 0.0 {
            left += w * x;
        } else if h < 0.0 {
            right += w * x;
        } else {
            left += 0.5 * w * x;
        }
    }
    // An obstacle on the left speeds the left wheel and slows the right: turn right.
    (
        cruise * (1.0 + 2.0 * left - 2.0 * right),
        cruise * (1.0 + 2.0 * right - 2.0 * left - 1.5 * left.min(right)),
    )
}

/// Normalise a frame's proximity readings for `wheels` with the body's layout.
pub fn normalised(frame: &SensorFrame, layout: &operant_core::SensorLayout, out: &mut Vec<f64>) {
    out.clear();
    for (&r, pol) in frame.proximity.iter().zip(&layout.proximity) {
        let (g, o) = pol.affine();
        out.push((o + g * r).clamp(0.0, 1.0));
    }
}

/// Run the avoider for `steps` steps from a random start: (collision steps,
/// cells of one body diameter visited), as `learning_curve::evaluate` counts them.
pub fn evaluate(
    body: &crate::Body,
    scenario: &crate::Scenario,
    steps: usize,
    seed: u64,
) -> crate::learning_curve::Eval {
    run(body, scenario, steps, seed).0
}

/// `evaluate` and the path it drove.
pub fn run(
    body: &crate::Body,
    scenario: &crate::Scenario,
    steps: usize,
    seed: u64,
) -> (crate::learning_curve::Eval, Vec<[f64; 2]>) {
    let (layout, _) = body.layout();
    let headings = body.used_headings();
    let mut world = crate::World::new(body.clone(), scenario, seed);
    let mut frame = SensorFrame::default();
    let mut p = Vec::with_capacity(headings.len());
    let mut tally = crate::learning_curve::Tally::new(body, steps);
    let mut path = Vec::with_capacity(steps + 1);
    path.push([world.pose.x, world.pose.y]);
    for _ in 0..steps {
        world.sense(&mut frame);
        normalised(&frame, &layout, &mut p);
        let (l, r) = wheels(&p, &headings, body.cruise_speed);
        let collided = world.drive(l, r);
        path.push([world.pose.x, world.pose.y]);
        tally.step(&world, collided);
    }
    (tally.eval(), path)
}
