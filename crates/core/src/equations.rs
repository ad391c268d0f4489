//! The paper's equations as small pure functions, each named by its number.
//!
//! The controller is built from these; the unit tests check each against
//! hand-computed values. Node indices run 0..N-1 from the fastest clockwise
//! turn to the fastest counter-clockwise turn, with the centre at (N-1)/2:
//! eqs 6 and 10 are printed for a map centred on N/2, and we read them with
//! N/2 as the centre and N as the span (N-1 here), which keeps them exact
//! inverses and puts the outer nodes at +-w_m / (2 a_w).

/// Eq 1 in Grossberg's shunting form, x_i = I_i / (A + sum_j I_j); A = 0 is eq 1.
/// An all-zero input gives x = 0 (eq 1 itself is 0/0 there).
#[inline]
pub fn eq1_stm(inputs: &[f64], a: f64, x: &mut [f64]) -> f64 {
    let total = inputs.iter().sum::<f64>();
    eq1_stm_with_total(inputs, total, a, x);
    total
}

/// Eq 1 with sum_j I_j already known (`eq1_stm` returns it: the light CSs'
/// total is also the brightness the reward compares).
#[inline]
fn eq1_stm_with_total(inputs: &[f64], total: f64, a: f64, x: &mut [f64]) {
    let denom = a + total;
    if denom > 0.0 {
        let inv = 1.0 / denom;
        let n = x.len().min(inputs.len());
        let (x, inputs) = (&mut x[..n], &inputs[..n]);
        for i in 0..n {
            x[i] = inputs[i] * inv;
        }
    } else {
        x.iter_mut().for_each(|xi| *xi = 0.0);
    }
}

/// The CS nodes' threshold-linear output signal, x <- [x - gamma]+ (the
/// `cs_threshold` option; not one of the paper's numbered equations).
#[inline]
pub fn threshold_signal(x: &mut [f64], gamma: f64) {
    for v in x.iter_mut() {
        *v = (*v - gamma).max(0.0);
    }
}

/// Eq 2: drive activation y = sum_i x_i z_i - T_y + UCS.
#[inline]
pub fn eq2_drive(x: &[f64], z: &[f64], t_y: f64, ucs: f64) -> f64 {
    dot(x, z) - t_y + ucs
}

/// Eq 4: the drive's output signal, 1 when y > 0.
#[inline]
pub fn eq4_f(y: f64) -> f64 {
    if y > 0.0 { 1.0 } else { 0.0 }
}

/// Eq 3: polyvalent cells x2_i = x1_i f(y).
#[inline]
pub fn eq3_polyvalent(x1: &[f64], fy: f64, x2: &mut [f64]) {
    for (o, &i) in x2.iter_mut().zip(x1) {
        *o = i * fy;
    }
}

/// Eq 5: z_i <- L z_i + P x_i f(y).
#[inline]
pub fn eq5_drive_learning(z: &mut [f64], x: &[f64], l: f64, p: f64, fy: f64) {
    let g = p * fy;
    let n = z.len().min(x.len());
    let (z, x) = (&mut z[..n], &x[..n]);
    for i in 0..n {
        z[i] = l * z[i] + g * x[i];
    }
}

/// Geometry of the angular-velocity map (Fig 3): eqs 6 and 10.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapGeometry {
    /// N, the number of nodes.
    pub nodes: usize,
    /// a_w, slope of the sigmoid.
    pub a_w: f64,
    /// w_m, maximum angular velocity constant.
    pub w_m: f64,
}

impl MapGeometry {
    /// The centre (N-1)/2: straight ahead.
    #[inline]
    pub fn centre(&self) -> f64 {
        (self.nodes as f64 - 1.0) * 0.5
    }

    /// N(a_w + 0.5 w_m) of eqs 6 and 10, with N read as the span N-1.
    #[inline]
    fn c(&self) -> f64 {
        (self.nodes as f64 - 1.0) * (self.a_w + 0.5 * self.w_m)
    }

    /// The fastest turn the map codes, w_m / (2 a_w), at the outer nodes.
    pub fn max_angular_velocity(&self) -> f64 {
        self.w_m / (2.0 * self.a_w)
    }

    /// Eq 6: the (fractional) node n_d for a desired angular velocity alpha,
    /// clamped to the map. Finite for every alpha, infinities included.
    #[inline]
    pub fn eq6_node(&self, alpha: f64) -> f64 {
        self.eq6_node_scaled(alpha, self.eq6_scale())
    }

    /// N(a_w + 0.5 w_m) / w_m of eq 6: a constant of the map, for callers that
    /// keep it (`eq6_node_scaled`) rather than divide on every step.
    pub fn eq6_scale(&self) -> f64 {
        self.c() / self.w_m
    }

    /// Eq 6 with `scale` = `eq6_scale()`.
    #[inline]
    pub fn eq6_node_scaled(&self, alpha: f64, scale: f64) -> f64 {
        if alpha.is_nan() {
            return self.centre();
        }
        // alpha / (1 + |alpha|), written so that alpha = +-inf gives +-1.
        let r = if alpha.abs() > 1.0 {
            alpha.signum() / (1.0 / alpha.abs() + 1.0)
        } else {
            alpha / (1.0 + alpha.abs())
        };
        let n = self.centre() + scale * r;
        n.clamp(0.0, self.nodes as f64 - 1.0)
    }

    /// Eq 10: the angular velocity coded by node j (rad/s, counter-clockwise positive).
    #[inline]
    pub fn eq10_angular_velocity(&self, j: usize) -> f64 {
        let k = j as f64 - self.centre();
        self.w_m * k / (self.c() - self.w_m * k.abs())
    }
}

/// Eq 8: the Gaussian gx_j = exp(-(j - n_d)^2 / sigma^2), one value.
#[inline]
pub fn eq8_gaussian(j: usize, n_d: f64, sigma: f64) -> f64 {
    let d = j as f64 - n_d;
    (-(d * d) / (sigma * sigma)).exp()
}

/// Precomputed constants of eq 8 for one sigma: evaluating the whole map
/// then takes two exponentials instead of N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianKernel {
    /// 1 / sigma^2: the exponents are products, not divisions.
    inv_s2: f64,
    k: f64,
    q: f64,
}

/// exp(x) for |x| <= 2^-8 by its Taylor polynomial of degree 5 (the first
/// term left out, x^6/720, is below 5e-18: within an ulp of libm's exp), so
/// that a step with a new target angle needs no libm call (BENCHMARKS.md).
#[inline]
fn exp_small(x: f64) -> f64 {
    const SMALL: f64 = 1.0 / 256.0;
    if x.abs() > SMALL {
        return x.exp();
    }
    let p = 1.0 / 120.0;
    let p = p * x + 1.0 / 24.0;
    let p = p * x + 1.0 / 6.0;
    let p = p * x + 0.5;
    let p = p * x + 1.0;
    p * x + 1.0
}

impl GaussianKernel {
    /// Constants for sigma.
    pub fn new(sigma: f64) -> Self {
        let s2 = sigma * sigma;
        Self {
            inv_s2: 1.0 / s2,
            k: (-1.0 / s2).exp(),
            q: (-2.0 / s2).exp(),
        }
    }

    /// G: the node where the Gaussian centred on n_d peaks, the nearest node
    /// (the lower one when n_d lies exactly half-way, as `argmax` takes the
    /// first of equal values). n_d is clamped to the map.
    #[inline]
    pub fn peak(n_d: f64, nodes: usize) -> usize {
        let top = nodes.saturating_sub(1);
        let n_d = n_d.clamp(0.0, top as f64);
        // n_d >= 0, so the cast truncates toward the floor (no libm round).
        let c = ((n_d + 0.5) as usize).min(top);
        if c > 0 && c as f64 - n_d == 0.5 {
            c - 1
        } else {
            c
        }
    }

    /// Eq 8 over the whole map; returns G (`peak`). Outward from G each value
    /// is the last times a ratio that itself shrinks by exp(-2 / sigma^2) per
    /// node; with delta = G - n_d the first ratios are exp(-1/sigma^2) times
    /// exp(-+2 delta / sigma^2). Agrees with `eq8_gaussian` to a few ulp.
    pub fn map(&self, n_d: f64, gx: &mut [f64]) -> usize {
        let n = gx.len();
        if n == 0 {
            return 0;
        }
        let c0 = Self::peak(n_d, n);
        let delta = c0 as f64 - n_d;
        let e = exp_small(2.0 * delta * self.inv_s2);
        // 1/e as its own exponential: independent of e, so no division waits on it.
        let e_inv = exp_small(-2.0 * delta * self.inv_s2);
        let peak = exp_small(-(delta * delta) * self.inv_s2);
        gx[c0] = peak;
        let (mut g, mut ratio) = (peak, self.k * e_inv);
        for v in gx.iter_mut().skip(c0 + 1) {
            g *= ratio;
            ratio *= self.q;
            *v = g;
        }
        let (mut g, mut ratio) = (peak, self.k * e);
        for v in gx[..c0].iter_mut().rev() {
            g *= ratio;
            ratio *= self.q;
            *v = g;
        }
        c0
    }
}

/// Index of the largest value, the first one on ties: G(t) of eq 7 on gx, J(t)
/// of eq 10 on xm.
#[inline]
pub fn argmax(v: &[f64]) -> usize {
    let Some(&first) = v.first() else { return 0 };
    // Selects, not jumps: which node wins changes from step to step, and a
    // mispredicted branch per node costs more than the comparison.
    let (mut best, mut top) = (0, first);
    for (j, &x) in v.iter().enumerate().skip(1) {
        let better = x > top;
        best = if better { j } else { best };
        top = if better { x } else { top };
    }
    best
}

/// The node whose conditioned input (eq 9's xm less its excitatory part
/// `gx`) is the largest, the first on ties; None when it is the same on
/// every node (nothing learned to tell them apart). `scratch` holds it.
#[inline]
pub fn least_inhibited(xm: &[f64], gx: &[f64], scratch: &mut [f64]) -> Option<usize> {
    let n = xm.len().min(gx.len()).min(scratch.len());
    let s = &mut scratch[..n];
    for (o, (&x, &g)) in s.iter_mut().zip(xm.iter().zip(gx)) {
        *o = x - g;
    }
    let learned = s.first().is_some_and(|&f| s.iter().any(|&v| v != f));
    learned.then(|| argmax(s))
}

/// The credit profile inside eqs 7 and 11: gx_j / (1 + (j - G)^2).
#[inline]
pub fn credit_profile(gx: &[f64], g: usize, out: &mut [f64]) {
    for (j, (o, &v)) in out.iter_mut().zip(gx).enumerate() {
        let d = j as f64 - g as f64;
        *o = v / (1.0 + d * d);
    }
}

/// Eq 9: xm_j = gx_j + sum_i x2_i zm_ij. `zm` is stored one column per CS
/// (node index fastest), so each CS adds its learned Gaussian in one pass.
#[inline]
pub fn eq9_map(gx: &[f64], x2: &[f64], zm: &[f64], xm: &mut [f64]) {
    let n = gx.len();
    let xm = &mut xm[..n];
    let cs = x2.len().min(zm.len() / n.max(1));
    // Four CSs per pass over the map: a quarter of the loads and stores of xm.
    // The first pass starts from gx (xm = gx + ..., the same sums as copying
    // gx first), which saves a copy.
    let quads = cs / 4;
    let quad = |q: usize| {
        let i = 4 * q;
        let block = &zm[i * n..(i + 4) * n];
        let (a, rest) = block.split_at(n);
        let (b, rest) = rest.split_at(n);
        let (c, d) = rest.split_at(n);
        (&x2[i..i + 4], a, b, c, d)
    };
    if quads == 0 {
        xm.copy_from_slice(gx);
    } else {
        let (x, a, b, c, d) = quad(0);
        for j in 0..n {
            xm[j] = gx[j] + ((x[0] * a[j] + x[1] * b[j]) + (x[2] * c[j] + x[3] * d[j]));
        }
    }
    for q in 1..quads {
        let (x, a, b, c, d) = quad(q);
        for j in 0..n {
            xm[j] += (x[0] * a[j] + x[1] * b[j]) + (x[2] * c[j] + x[3] * d[j]);
        }
    }
    for i in 4 * quads..cs {
        let x = x2[i];
        let col = &zm[i * n..(i + 1) * n];
        for j in 0..n {
            xm[j] += x * col[j];
        }
    }
}

/// Eq 7 (inhibitory, avoidance): zm_ij <- zm_ij - M x2_i (target_j + zm_ij).
/// With M x2_i in [0, 1] and target in [0, 1], zm stays in [-1, 0].
#[inline]
pub fn eq7_inhibitory(zm: &mut [f64], x2: &[f64], target: &[f64], m: f64) {
    for (col, &x) in zm.chunks_exact_mut(target.len()).zip(x2) {
        let r = m * x;
        for (z, &t) in col.iter_mut().zip(target) {
            *z -= r * (t + *z);
        }
    }
}

/// Eq 11 (excitatory, approach): zm_ij <- zm_ij + M x2_i (target_j - zm_ij).
/// With M x2_i in [0, 1] and target in [0, 1], zm stays in [0, 1].
#[inline]
pub fn eq11_excitatory(zm: &mut [f64], x2: &[f64], target: &[f64], m: f64) {
    for (col, &x) in zm.chunks_exact_mut(target.len()).zip(x2) {
        let r = m * x;
        for (z, &t) in col.iter_mut().zip(target) {
            *z += r * (t - *z);
        }
    }
}

/// Dot product with four accumulators in a fixed order: deterministic, and
/// not bound by the latency of one long chain of additions.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}
