//! Fig 12: the learned proximity-CS-to-angular-map weights and their sign pattern.

use operant_core::State;

/// How much more each proximity CS inhibits turns toward its own side than
/// turns away from it, summed over CSs: for a CS on the left (heading > 0),
/// the inhibition of left-turn (counter-clockwise) nodes minus that of
/// right-turn nodes; mirrored on the right; front-centre CSs (heading 0) count
/// nothing. Positive is Fig 12's pattern.
pub fn selectivity(state: &State, headings_deg: &[f64]) -> f64 {
    side_contrasts(state, headings_deg).iter().sum()
}

/// Each proximity CS's contrast (see `selectivity`), in layout order.
pub fn side_contrasts(state: &State, headings_deg: &[f64]) -> Vec<f64> {
    let zm = &state.zm_fear;
    let n = zm.nrows();
    let c = (n as f64 - 1.0) / 2.0;
    headings_deg
        .iter()
        .enumerate()
        .map(|(i, &h)| {
            let side = if h > 0.0 {
                1.0
            } else if h < 0.0 {
                -1.0
            } else {
                0.0
            };
            let (mut left, mut right) = (0.0, 0.0);
            for j in 0..n {
                let inhibition = -zm[(j, i)];
                if j as f64 > c {
                    left += inhibition;
                } else if (j as f64) < c {
                    right += inhibition;
                }
            }
            side * (left - right)
        })
        .collect()
}

/// Does every side CS show the pattern (contrast > 0)?
pub fn every_side_cs_selective(state: &State, headings_deg: &[f64]) -> bool {
    side_contrasts(state, headings_deg)
        .iter()
        .zip(headings_deg)
        .all(|(&s, &h)| h == 0.0 || s > 0.0)
}

/// The contrast summed over the left CSs and over the right CSs (heading > 0,
/// < 0): "sensors on the right inhibit right-turn nodes more than left-turn
/// nodes and vice versa", side by side.
pub fn side_groups(state: &State, headings_deg: &[f64]) -> (f64, f64) {
    side_contrasts(state, headings_deg)
        .iter()
        .zip(headings_deg)
        .fold((0.0, 0.0), |(l, r), (&s, &h)| {
            if h > 0.0 {
                (l + s, r)
            } else if h < 0.0 {
                (l, r + s)
            } else {
                (l, r)
            }
        })
}

/// Do the left CSs together and the right CSs together show the pattern?
pub fn each_side_selective(state: &State, headings_deg: &[f64]) -> bool {
    let (l, r) = side_groups(state, headings_deg);
    l > 0.0 && r > 0.0
}
