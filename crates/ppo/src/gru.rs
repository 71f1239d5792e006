//! A one-layer gated recurrent unit (the equations of PyTorch's `nn.GRU`) with a manual
//! backward through time, for a recurrent actor: its state carries what one observation
//! cannot show, such as how a return a beam keeps meeting moves from step to step.
//!
//! With input `x`, previous state `h` and `sigma` the logistic function:
//!
//! ```text
//! r  = sigma(W_ir x + b_ir + W_hr h + b_hr)
//! z  = sigma(W_iz x + b_iz + W_hz h + b_hz)
//! n  = tanh(W_in x + b_in + r * (W_hn h + b_hn))
//! h' = (1 - z) * n + z * h
//! ```
//!
//! Parameter layout (PyTorch's `weight_ih_l0`, `weight_hh_l0`, `bias_ih_l0`,
//! `bias_hh_l0`, gates in the order r, z, n): `W_ih` (`3H x I`, row-major), `W_hh`
//! (`3H x H`), `b_ih` (`3H`), `b_hh` (`3H`).

use rand::Rng;

/// Largest hidden state [`Gru`] allows (validated with the config).
pub const MAX_HIDDEN: usize = 256;

/// A GRU cell with `input` inputs and `hidden` state units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gru {
    /// Input size.
    pub input: usize,
    /// State size.
    pub hidden: usize,
}

/// Per-row values of a forward pass over rows, kept for [`Gru::backward`].
#[derive(Debug, Default, Clone)]
pub struct GruTape {
    rows: usize,
    /// The state each row started from (`rows x H`).
    h_prev: Vec<f32>,
    /// Gates r, z, candidate n and `W_hn h + b_hn` (`rows x H` each).
    r: Vec<f32>,
    z: Vec<f32>,
    n: Vec<f32>,
    hn: Vec<f32>,
    /// The new states (`rows x H`).
    h: Vec<f32>,
    /// Scratch: the gates' input and hidden pre-activations of one row (`3H` each), and
    /// the gradient passed to the previous row's state (`H`).
    gi: Vec<f32>,
    gh: Vec<f32>,
    d_prev: Vec<f32>,
}

impl GruTape {
    /// The new state of every row of the last forward pass (`rows x H`).
    pub fn output(&self) -> &[f32] {
        &self.h[..]
    }
}

#[inline]
fn sigmoid(v: f32) -> f32 {
    1.0 / (1.0 + (-v).exp())
}

impl Gru {
    /// Parameter count: `3H (I + H + 2)`.
    pub fn param_count(&self) -> usize {
        3 * self.hidden * (self.input + self.hidden + 2)
    }

    fn offsets(&self) -> (usize, usize, usize, usize) {
        let (i, h) = (self.input, self.hidden);
        let w_hh = 3 * h * i;
        let b_ih = w_hh + 3 * h * h;
        (0, w_hh, b_ih, b_ih + 3 * h)
    }

    /// PyTorch's default initialisation: every weight and bias uniform in
    /// `[-1/sqrt(H), 1/sqrt(H)]`.
    pub fn init_default<R: Rng>(&self, params: &mut [f32], rng: &mut R) {
        let k = 1.0 / (self.hidden as f64).sqrt();
        for p in params.iter_mut() {
            *p = rng.random_range(-k..k) as f32;
        }
    }

    /// A tape able to hold `rows` rows (grows on demand).
    pub fn tape(&self, rows: usize) -> GruTape {
        let mut t = GruTape::default();
        self.ensure(&mut t, rows);
        t
    }

    fn ensure(&self, t: &mut GruTape, rows: usize) {
        let n = rows * self.hidden;
        for v in [&mut t.h_prev, &mut t.r, &mut t.z, &mut t.n, &mut t.hn, &mut t.h] {
            if v.len() != n {
                v.resize(n, 0.0);
            }
        }
        t.gi.resize(3 * self.hidden, 0.0);
        t.gh.resize(3 * self.hidden, 0.0);
        t.d_prev.resize(self.hidden, 0.0);
        t.rows = rows;
    }

    /// The gates of one row from `x` and `h` into `r`, `z`, `n`, `hn` and the new state
    /// into `out` (each `H` long).
    #[allow(clippy::too_many_arguments)]
    fn cell(
        &self,
        p: &[f32],
        x: &[f32],
        h: &[f32],
        (gi, gh): (&mut [f32], &mut [f32]),
        r: &mut [f32],
        z: &mut [f32],
        n: &mut [f32],
        hn: &mut [f32],
        out: &mut [f32],
    ) {
        let (ni, nh) = (self.input, self.hidden);
        let (o_wih, o_whh, o_bih, o_bhh) = self.offsets();
        let (w_ih, w_hh) = (&p[o_wih..o_whh], &p[o_whh..o_bih]);
        let (b_ih, b_hh) = (&p[o_bih..o_bhh], &p[o_bhh..o_bhh + 3 * nh]);
        for g in 0..3 * nh {
            gi[g] = b_ih[g] + dot(&w_ih[g * ni..(g + 1) * ni], x);
            gh[g] = b_hh[g] + dot(&w_hh[g * nh..(g + 1) * nh], h);
        }
        for j in 0..nh {
            r[j] = sigmoid(gi[j] + gh[j]);
            z[j] = sigmoid(gi[nh + j] + gh[nh + j]);
            hn[j] = gh[2 * nh + j];
            n[j] = (gi[2 * nh + j] + r[j] * hn[j]).tanh();
            out[j] = (1.0 - z[j]) * n[j] + z[j] * h[j];
        }
    }

    /// One step of one row: the new state from input `x` and previous state `h`, into
    /// `out`; `scratch` is resized to the `10H` values it needs.
    pub fn step(&self, p: &[f32], x: &[f32], h: &[f32], scratch: &mut Vec<f32>, out: &mut [f32]) {
        let nh = self.hidden;
        scratch.resize(10 * nh, 0.0);
        let (gi, rest) = scratch.split_at_mut(3 * nh);
        let (gh, rest) = rest.split_at_mut(3 * nh);
        let (r, rest) = rest.split_at_mut(nh);
        let (z, rest) = rest.split_at_mut(nh);
        let (n, hn) = rest.split_at_mut(nh);
        self.cell(p, x, h, (gi, gh), r, z, n, &mut hn[..nh], out);
    }

    /// Forward over `rows` rows of `x` (`rows x I`): row `k` starts from the previous
    /// row's new state when `carry[k]`, else from `h_init`'s row `k` (`rows x H`; a stored
    /// state, or zeros at an episode's start). `carry[0]` must be false.
    pub fn forward(&self, p: &[f32], x: &[f32], h_init: &[f32], carry: &[bool], t: &mut GruTape) {
        let (ni, nh) = (self.input, self.hidden);
        let rows = carry.len();
        debug_assert_eq!(x.len(), rows * ni);
        debug_assert_eq!(h_init.len(), rows * nh);
        debug_assert!(rows == 0 || !carry[0]);
        self.ensure(t, rows);
        let GruTape { h_prev, r, z, n, hn, h, gi, gh, .. } = t;
        for k in 0..rows {
            let row = k * nh..(k + 1) * nh;
            if carry[k] {
                let (before, _) = h.split_at(k * nh);
                h_prev[row.clone()].copy_from_slice(&before[(k - 1) * nh..]);
            } else {
                h_prev[row.clone()].copy_from_slice(&h_init[row.clone()]);
            }
            self.cell(
                p,
                &x[k * ni..(k + 1) * ni],
                &h_prev[row.clone()],
                (gi, gh),
                &mut r[row.clone()],
                &mut z[row.clone()],
                &mut n[row.clone()],
                &mut hn[row.clone()],
                &mut h[row],
            );
        }
    }

    /// Backward through time after [`Gru::forward`] on the same `x` and `carry`: `dh`
    /// (`rows x H`) is the loss's gradient with respect to each row's new state from
    /// outside the cell; the gradient flows on to earlier rows through `carry` and stops
    /// at the initial states. Writes (overwrites) the parameter gradient into `grads`.
    pub fn backward(
        &self,
        p: &[f32],
        x: &[f32],
        carry: &[bool],
        t: &mut GruTape,
        dh: &[f32],
        grads: &mut [f32],
    ) {
        let (ni, nh) = (self.input, self.hidden);
        let rows = t.rows;
        let (o_wih, o_whh, o_bih, o_bhh) = self.offsets();
        grads.fill(0.0);
        let (g_wih, rest) = grads.split_at_mut(o_whh - o_wih);
        let (g_whh, rest) = rest.split_at_mut(o_bih - o_whh);
        let (g_bih, g_bhh) = rest.split_at_mut(o_bhh - o_bih);
        let w_hh = &p[o_whh..o_bih];
        let GruTape { h_prev, r, z, n, hn, gi: dgi, gh: dgh, d_prev, .. } = t;
        d_prev.fill(0.0);
        for k in (0..rows).rev() {
            let base = k * nh;
            let from_next = k + 1 < rows && carry[k + 1];
            for j in 0..nh {
                let g = dh[base + j] + if from_next { d_prev[j] } else { 0.0 };
                let (rj, zj, nj, hp) = (r[base + j], z[base + j], n[base + j], h_prev[base + j]);
                let dan = g * (1.0 - zj) * (1.0 - nj * nj);
                let daz = g * (hp - nj) * zj * (1.0 - zj);
                let dar = dan * hn[base + j] * rj * (1.0 - rj);
                dgi[j] = dar;
                dgi[nh + j] = daz;
                dgi[2 * nh + j] = dan;
                dgh[j] = dar;
                dgh[nh + j] = daz;
                dgh[2 * nh + j] = dan * rj;
                // The direct path h' = ... + z h; W_hh's path is added below.
                d_prev[j] = g * zj;
            }
            let xk = &x[k * ni..(k + 1) * ni];
            let hk = &h_prev[base..base + nh];
            for gate in 0..3 * nh {
                let (a, b) = (dgi[gate], dgh[gate]);
                g_bih[gate] += a;
                g_bhh[gate] += b;
                for (w, xi) in g_wih[gate * ni..(gate + 1) * ni].iter_mut().zip(xk) {
                    *w += a * xi;
                }
                let wr = &w_hh[gate * nh..(gate + 1) * nh];
                for ((w, hi), (dp, wv)) in
                    g_whh[gate * nh..(gate + 1) * nh].iter_mut().zip(hk).zip(d_prev.iter_mut().zip(wr))
                {
                    *w += b * hi;
                    *dp += b * wv;
                }
            }
        }
    }
}

/// Dot product in a fixed summation order: four accumulators, not `mlp::dot`'s eight, since
/// the recurrent runs measured in docs/training.md depend on this order bit for bit.
#[inline]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            acc[i] += x[i] * y[i];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// `sum_k c_k . h_k` over rows, the loss of the finite-difference check.
    fn loss(g: &Gru, p: &[f32], x: &[f32], h0: &[f32], carry: &[bool], c: &[f32]) -> f64 {
        let mut t = g.tape(carry.len());
        g.forward(p, x, h0, carry, &mut t);
        t.output().iter().zip(c).map(|(a, b)| (*a as f64) * (*b as f64)).sum()
    }

    #[test]
    fn backward_matches_finite_differences_across_carries_and_resets() {
        let g = Gru { input: 5, hidden: 4 };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut p = vec![0.0f32; g.param_count()];
        g.init_default(&mut p, &mut rng);
        for v in p.iter_mut() {
            *v *= 2.0;
        }
        // Two sequences: rows 0-3 (a reset at row 2) and rows 4-6 from a stored state.
        let carry = [false, true, false, true, false, true, true];
        let rows = carry.len();
        let x: Vec<f32> = (0..rows * 5).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut h0 = vec![0.0f32; rows * 4];
        for v in &mut h0[16..20] {
            *v = rng.random_range(-0.8..0.8);
        }
        let c: Vec<f32> = (0..rows * 4).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut t = g.tape(rows);
        g.forward(&p, &x, &h0, &carry, &mut t);
        let mut grads = vec![0.0f32; g.param_count()];
        g.backward(&p, &x, &carry, &mut t, &c, &mut grads);
        let eps = 1e-3f32;
        let mut worst = 0.0f64;
        for i in 0..p.len() {
            let mut q = p.clone();
            q[i] += eps;
            let up = loss(&g, &q, &x, &h0, &carry, &c);
            q[i] -= 2.0 * eps;
            let down = loss(&g, &q, &x, &h0, &carry, &c);
            let fd = (up - down) / (2.0 * eps as f64);
            worst = worst.max((fd - grads[i] as f64).abs() / (1.0 + fd.abs()));
        }
        assert!(worst < 2e-3, "worst relative gap {worst}");
    }

    #[test]
    fn step_equals_forward_and_carry_chains_states() {
        let g = Gru { input: 3, hidden: 5 };
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut p = vec![0.0f32; g.param_count()];
        g.init_default(&mut p, &mut rng);
        let x: Vec<f32> = (0..9).map(|_| rng.random_range(-1.0..1.0)).collect();
        let carry = [false, true, true];
        let mut t = g.tape(3);
        g.forward(&p, &x, &[0.0; 15], &carry, &mut t);
        let (mut h, mut next, mut s) = (vec![0.0f32; 5], vec![0.0f32; 5], Vec::new());
        for k in 0..3 {
            g.step(&p, &x[k * 3..(k + 1) * 3], &h, &mut s, &mut next);
            assert_eq!(&next[..], &t.output()[k * 5..(k + 1) * 5]);
            h.copy_from_slice(&next);
        }
        // Without the carry, row 2 starts from zeros again and differs.
        g.forward(&p, &x, &[0.0; 15], &[false, true, false], &mut t);
        assert_ne!(&t.output()[10..15], &h[..]);
        assert_eq!(g.param_count(), 3 * 5 * (3 + 5 + 2));
    }
}
