//! Hand-written multilayer perceptron: batched forward and manual backward over
//! `matrixmultiply::sgemm`, f32, parameters in one flat slice, no allocation after the
//! workspace has grown to the largest batch.
//!
//! Parameter layout, per layer `l` with `n_in -> n_out`: weight `W` (`n_out x n_in`,
//! row-major, PyTorch's `nn.Linear.weight` layout) followed by bias `b` (`n_out`).
//! Hidden layers apply the activation; the output layer is linear.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::Activation;

/// A fully connected network `sizes[0] -> sizes[1] -> ... -> sizes[last]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    activation: Activation,
}

/// Scratch memory of one [`Mlp`]: activations and deltas of every layer for a batch.
#[derive(Debug, Default, Clone)]
pub struct MlpWorkspace {
    /// `acts[l]`: output of layer `l` (post-activation for hidden layers), `batch x sizes[l+1]`.
    acts: Vec<Vec<f32>>,
    /// `deltas[l]`: gradient w.r.t. the pre-activation of layer `l`.
    deltas: Vec<Vec<f32>>,
    batch: usize,
}

impl MlpWorkspace {
    /// Output of the last forward pass (`batch x output_dim`, row-major).
    pub fn output(&self) -> &[f32] {
        match self.acts.last() {
            Some(a) => &a[..],
            None => &[],
        }
    }
    /// Gradient of the loss w.r.t. the network output, to fill before
    /// [`Mlp::backward`] (`batch x output_dim`).
    pub fn output_grad_mut(&mut self) -> &mut [f32] {
        match self.deltas.last_mut() {
            Some(d) => &mut d[..],
            None => &mut [],
        }
    }
}

impl Mlp {
    /// A network with `input` inputs, `hidden` hidden layers and `output` linear outputs.
    pub fn new(input: usize, hidden: &[usize], output: usize, activation: Activation) -> Mlp {
        let mut sizes = Vec::with_capacity(hidden.len() + 2);
        sizes.push(input);
        sizes.extend_from_slice(hidden);
        sizes.push(output);
        Mlp { sizes, activation }
    }

    /// Layer widths including input and output.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }
    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }
    /// Output width.
    pub fn output_dim(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }
    /// Hidden activation.
    pub fn activation(&self) -> Activation {
        self.activation
    }
    /// Number of linear layers.
    pub fn n_layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Total parameters (weights + biases).
    pub fn param_count(&self) -> usize {
        self.sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Offset of layer `l`'s weight in the flat parameters; its bias follows at
    /// `offset + n_out * n_in`.
    pub fn layer_offset(&self, l: usize) -> usize {
        self.sizes.windows(2).take(l).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Orthogonal init (PyTorch `orthogonal_` semantics: QR of a Gaussian matrix with the
    /// sign of R's diagonal fixed), gain `hidden_gain` for hidden layers and `output_gain`
    /// for the output layer; biases zero (SB3 `ortho_init`).
    pub fn init_orthogonal<R: Rng>(
        &self,
        params: &mut [f32],
        hidden_gain: f64,
        output_gain: f64,
        rng: &mut R,
    ) {
        for l in 0..self.n_layers() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let off = self.layer_offset(l);
            let gain = if l + 1 == self.n_layers() { output_gain } else { hidden_gain };
            let w = orthogonal(n_out, n_in, gain, rng);
            for (p, v) in params[off..off + n_out * n_in].iter_mut().zip(&w) {
                *p = *v as f32;
            }
            params[off + n_out * n_in..off + n_out * n_in + n_out].fill(0.0);
        }
    }

    /// PyTorch's default `nn.Linear` init: weights and biases uniform in
    /// `+-1/sqrt(n_in)`.
    pub fn init_default<R: Rng>(&self, params: &mut [f32], rng: &mut R) {
        for l in 0..self.n_layers() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let off = self.layer_offset(l);
            let bound = 1.0 / (n_in as f64).sqrt();
            for p in &mut params[off..off + n_out * n_in + n_out] {
                *p = rng.random_range(-bound..bound) as f32;
            }
        }
    }

    /// A workspace able to hold `batch` rows (grows later on demand).
    pub fn workspace(&self, batch: usize) -> MlpWorkspace {
        let mut ws = MlpWorkspace::default();
        self.ensure(&mut ws, batch);
        ws
    }

    fn ensure(&self, ws: &mut MlpWorkspace, batch: usize) {
        if ws.acts.len() != self.n_layers() {
            ws.acts = vec![Vec::new(); self.n_layers()];
            ws.deltas = vec![Vec::new(); self.n_layers()];
        }
        for l in 0..self.n_layers() {
            let n = batch * self.sizes[l + 1];
            // Resizing within capacity does not allocate; it only happens when the batch changes.
            if ws.acts[l].len() != n {
                ws.acts[l].resize(n, 0.0);
                ws.deltas[l].resize(n, 0.0);
            }
        }
        ws.batch = batch;
    }

    /// Forward pass of `batch` rows of `x` (`batch x input_dim`); the result is
    /// [`MlpWorkspace::output`].
    pub fn forward(&self, params: &[f32], x: &[f32], batch: usize, ws: &mut MlpWorkspace) {
        debug_assert_eq!(params.len(), self.param_count());
        debug_assert_eq!(x.len(), batch * self.input_dim());
        self.ensure(ws, batch);
        let n_layers = self.n_layers();
        for l in 0..n_layers {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let off = self.layer_offset(l);
            let w = &params[off..off + n_out * n_in];
            let b = &params[off + n_out * n_in..off + n_out * n_in + n_out];
            let (before, rest) = ws.acts.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &before[l - 1] };
            let y = &mut rest[0][..];
            linear(input, batch, n_in, w, b, n_out, y);
            if l + 1 < n_layers {
                activate(self.activation, y);
            }
        }
    }

    /// Backward pass after [`Mlp::forward`] on the same `x`, with the output gradient in
    /// [`MlpWorkspace::output_grad_mut`]. Writes (overwrites) the parameter gradient into
    /// `grads` (same layout as the parameters).
    pub fn backward(&self, params: &[f32], x: &[f32], ws: &mut MlpWorkspace, grads: &mut [f32]) {
        self.backward_impl(params, x, ws, grads, None);
    }

    /// [`Mlp::backward`], also writing the gradient with respect to the input `x` into
    /// `dx` (`batch x input_dim`), for a network fed by another one (the recurrent
    /// actor's state).
    pub fn backward_input(
        &self,
        params: &[f32],
        x: &[f32],
        ws: &mut MlpWorkspace,
        grads: &mut [f32],
        dx: &mut [f32],
    ) {
        self.backward_impl(params, x, ws, grads, Some(dx));
    }

    fn backward_impl(
        &self,
        params: &[f32],
        x: &[f32],
        ws: &mut MlpWorkspace,
        grads: &mut [f32],
        mut dx: Option<&mut [f32]>,
    ) {
        let batch = ws.batch;
        let n_layers = self.n_layers();
        for l in (0..n_layers).rev() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let off = self.layer_offset(l);
            let (gw, gb) = grads[off..off + n_out * n_in + n_out].split_at_mut(n_out * n_in);
            let (d_before, d_rest) = ws.deltas.split_at_mut(l);
            let delta = &d_rest[0][..];
            let input: &[f32] = if l == 0 { x } else { &ws.acts[l - 1] };
            // dW = delta^T * input  (n_out x n_in)
            unsafe {
                matrixmultiply::sgemm(
                    n_out,
                    batch,
                    n_in,
                    1.0,
                    delta.as_ptr(),
                    1,
                    n_out as isize,
                    input.as_ptr(),
                    n_in as isize,
                    1,
                    0.0,
                    gw.as_mut_ptr(),
                    n_in as isize,
                    1,
                );
            }
            gb.fill(0.0);
            for row in delta.chunks_exact(n_out) {
                for (g, d) in gb.iter_mut().zip(row) {
                    *g += *d;
                }
            }
            let w = &params[off..off + n_out * n_in];
            if l == 0 {
                if let Some(dx) = dx.as_deref_mut() {
                    debug_assert_eq!(dx.len(), batch * n_in);
                    back_through_weights(delta, w, batch, n_out, n_in, dx);
                }
            } else {
                let d_prev = &mut d_before[l - 1][..];
                // d_prev = delta * W, then times the activation derivative.
                back_through_weights(delta, w, batch, n_out, n_in, d_prev);
                let a_prev = &ws.acts[l - 1];
                match self.activation {
                    Activation::Tanh => {
                        for (d, a) in d_prev.iter_mut().zip(a_prev) {
                            *d *= 1.0 - a * a;
                        }
                    }
                    Activation::Relu => {
                        for (d, a) in d_prev.iter_mut().zip(a_prev) {
                            if *a <= 0.0 {
                                *d = 0.0;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// `out = delta W` (`batch x n_in`): a layer's output gradient `delta` (`batch x n_out`)
/// carried back through its weights `W` (`n_out x n_in`) to its input.
fn back_through_weights(delta: &[f32], w: &[f32], batch: usize, n_out: usize, n_in: usize, out: &mut [f32]) {
    debug_assert!(delta.len() >= batch * n_out && w.len() >= n_out * n_in && out.len() >= batch * n_in);
    // Safety: the three slices hold the rows and columns sgemm reads and writes (above).
    unsafe {
        matrixmultiply::sgemm(
            batch,
            n_out,
            n_in,
            1.0,
            delta.as_ptr(),
            n_out as isize,
            1,
            w.as_ptr(),
            n_in as isize,
            1,
            0.0,
            out.as_mut_ptr(),
            n_in as isize,
            1,
        );
    }
}

/// `y = x W^T + b` for `batch` rows.
fn linear(x: &[f32], batch: usize, n_in: usize, w: &[f32], b: &[f32], n_out: usize, y: &mut [f32]) {
    if batch == 1 {
        // A single row: a plain matrix-vector product beats sgemm's packing.
        for ((yo, wr), bo) in y.iter_mut().zip(w.chunks_exact(n_in)).zip(b) {
            *yo = dot(wr, x) + bo;
        }
        return;
    }
    for row in y.chunks_exact_mut(n_out) {
        row.copy_from_slice(b);
    }
    unsafe {
        matrixmultiply::sgemm(
            batch,
            n_in,
            n_out,
            1.0,
            x.as_ptr(),
            n_in as isize,
            1,
            w.as_ptr(),
            1,
            n_in as isize,
            1.0,
            y.as_mut_ptr(),
            n_out as isize,
            1,
        );
    }
}

/// Dot product with 8 independent accumulators (vectorises; fixed summation order).
#[inline]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

fn activate(act: Activation, y: &mut [f32]) {
    match act {
        Activation::Tanh => {
            for v in y.iter_mut() {
                *v = fast_tanh(*v);
            }
        }
        Activation::Relu => {
            for v in y.iter_mut() {
                *v = v.max(0.0);
            }
        }
    }
}

/// Rational (13/6) approximation of tanh on `[-7.905, 7.905]`, saturating outside
/// (the form used by Eigen's `ptanh_float`); max abs error a few 1e-7 against `f64::tanh`
/// (tested), branch-free so the loops above vectorise.
#[inline]
pub fn fast_tanh(x: f32) -> f32 {
    const A1: f32 = 4.893_524_6e-3;
    const A3: f32 = 6.372_619_3e-4;
    const A5: f32 = 1.485_722_4e-5;
    const A7: f32 = 5.122_297e-8;
    const A9: f32 = -8.604_672e-11;
    const A11: f32 = 2.000_188e-13;
    const A13: f32 = -2.760_768_5e-16;
    const B0: f32 = 4.893_525e-3;
    const B2: f32 = 2.268_434_6e-3;
    const B4: f32 = 1.185_347e-4;
    const B6: f32 = 1.198_258_4e-6;
    let x = x.clamp(-7.905_311, 7.905_311);
    let x2 = x * x;
    let p = ((((((A13 * x2 + A11) * x2 + A9) * x2 + A7) * x2 + A5) * x2 + A3) * x2 + A1) * x;
    let q = ((B6 * x2 + B4) * x2 + B2) * x2 + B0;
    p / q
}

/// A `rows x cols` matrix (row-major) with orthonormal rows or columns (whichever are
/// fewer), times `gain`.
fn orthogonal<R: Rng>(rows: usize, cols: usize, gain: f64, rng: &mut R) -> Vec<f64> {
    // Work on the tall orientation p x q (p >= q) and orthonormalise its q columns with
    // modified Gram-Schmidt, which equals QR with a positive diagonal of R.
    let transpose = rows < cols;
    let (p, q) = if transpose { (cols, rows) } else { (rows, cols) };
    let mut a: Vec<f64> = (0..p * q).map(|_| StandardNormal.sample(rng)).collect();
    for j in 0..q {
        for k in 0..j {
            let mut d = 0.0;
            for i in 0..p {
                d += a[i * q + j] * a[i * q + k];
            }
            for i in 0..p {
                a[i * q + j] -= d * a[i * q + k];
            }
        }
        let n = (0..p).map(|i| a[i * q + j] * a[i * q + j]).sum::<f64>().sqrt().max(1e-300);
        for i in 0..p {
            a[i * q + j] /= n;
        }
    }
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            out[r * cols + c] = gain * if transpose { a[c * q + r] } else { a[r * q + c] };
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn fast_tanh_is_accurate() {
        let mut max_err = 0.0f64;
        let mut x = -12.0f32;
        while x <= 12.0 {
            let e = (fast_tanh(x) as f64 - (x as f64).tanh()).abs();
            max_err = max_err.max(e);
            x += 1e-3;
        }
        assert!(max_err < 1e-6, "max error {max_err}");
        assert_eq!(fast_tanh(0.0), 0.0);
        assert!(fast_tanh(100.0) <= 1.0 && fast_tanh(-100.0) >= -1.0);
    }

    #[test]
    fn orthogonal_init_is_orthogonal() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for (rows, cols) in [(64, 68), (64, 64), (1, 64), (70, 10)] {
            let g = 2f64.sqrt();
            let w = orthogonal(rows, cols, g, &mut rng);
            let (n, small) = if rows <= cols { (rows, true) } else { (cols, false) };
            for i in 0..n {
                for j in 0..n {
                    let mut d = 0.0;
                    if small {
                        for k in 0..cols {
                            d += w[i * cols + k] * w[j * cols + k];
                        }
                    } else {
                        for k in 0..rows {
                            d += w[k * cols + i] * w[k * cols + j];
                        }
                    }
                    let expect = if i == j { g * g } else { 0.0 };
                    assert!((d - expect).abs() < 1e-9, "{rows}x{cols} ({i},{j}) = {d}");
                }
            }
        }
    }

    /// Every parameter gradient of a sum-of-weighted-outputs loss against central
    /// finite differences (f64 accumulation of the loss).
    fn check_gradients(act: Activation) {
        let mlp = Mlp::new(5, &[7, 6], 3, act);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut params = vec![0.0f32; mlp.param_count()];
        mlp.init_orthogonal(&mut params, 1.0, 1.0, &mut rng);
        for p in params.iter_mut() {
            *p += rng.random_range(-0.3..0.3);
        }
        let batch = 4;
        let x: Vec<f32> = (0..batch * 5).map(|_| rng.random_range(-1.5..1.5)).collect();
        let coef: Vec<f32> = (0..batch * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let loss = |p: &[f32]| -> f64 {
            let mut ws = mlp.workspace(batch);
            mlp.forward(p, &x, batch, &mut ws);
            ws.output()
                .iter()
                .zip(&coef)
                .map(|(o, c)| (*o as f64) * (*c as f64) + 0.5 * (*o as f64).powi(2))
                .sum()
        };
        let mut ws = mlp.workspace(batch);
        mlp.forward(&params, &x, batch, &mut ws);
        let out: Vec<f32> = ws.output().to_vec();
        for ((g, o), c) in ws.output_grad_mut().iter_mut().zip(&out).zip(&coef) {
            *g = c + o;
        }
        let mut grads = vec![0.0f32; mlp.param_count()];
        let mut dx = vec![0.0f32; x.len()];
        mlp.backward_input(&params, &x, &mut ws, &mut grads, &mut dx);
        let mut plain = vec![0.0f32; mlp.param_count()];
        let mut ws2 = mlp.workspace(batch);
        mlp.forward(&params, &x, batch, &mut ws2);
        for ((g, o), c) in ws2.output_grad_mut().iter_mut().zip(&out).zip(&coef) {
            *g = c + o;
        }
        mlp.backward(&params, &x, &mut ws2, &mut plain);
        assert_eq!(plain, grads, "backward_input changes the parameter gradient");
        let loss_x = |xv: &[f32]| -> f64 {
            let mut ws = mlp.workspace(batch);
            mlp.forward(&params, xv, batch, &mut ws);
            ws.output()
                .iter()
                .zip(&coef)
                .map(|(o, c)| (*o as f64) * (*c as f64) + 0.5 * (*o as f64).powi(2))
                .sum()
        };
        let eps_x = if act == Activation::Relu { 2e-3f32 } else { 1e-2f32 };
        for i in 0..x.len() {
            let mut xv = x.clone();
            xv[i] += eps_x;
            let lp = loss_x(&xv);
            xv[i] -= 2.0 * eps_x;
            let lm = loss_x(&xv);
            let fd = (lp - lm) / (2.0 * eps_x as f64);
            let g = dx[i] as f64;
            assert!((fd - g).abs() <= 2e-3 + 1e-2 * g.abs(), "input {i}: analytic {g} vs fd {fd}");
        }
        // ReLU kinks: a smaller step keeps the perturbation on one side of the kink.
        let eps = if act == Activation::Relu { 2e-3f32 } else { 1e-2f32 };
        for i in 0..params.len() {
            let mut p = params.clone();
            p[i] += eps;
            let lp = loss(&p);
            p[i] -= 2.0 * eps;
            let lm = loss(&p);
            let fd = (lp - lm) / (2.0 * eps as f64);
            let g = grads[i] as f64;
            assert!((fd - g).abs() <= 2e-3 + 1e-2 * g.abs(), "param {i}: analytic {g} vs fd {fd}");
        }
    }

    #[test]
    fn gradients_match_finite_differences_tanh() {
        check_gradients(Activation::Tanh);
    }

    #[test]
    fn gradients_match_finite_differences_relu() {
        check_gradients(Activation::Relu);
    }

    #[test]
    fn single_row_path_matches_batched_path() {
        let mlp = Mlp::new(68, &[64, 64], 2, Activation::Tanh);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut params = vec![0.0f32; mlp.param_count()];
        mlp.init_orthogonal(&mut params, 2f64.sqrt(), 1.0, &mut rng);
        let x: Vec<f32> = (0..3 * 68).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut ws = mlp.workspace(3);
        mlp.forward(&params, &x, 3, &mut ws);
        let batched = ws.output().to_vec();
        let mut ws1 = mlp.workspace(1);
        for r in 0..3 {
            mlp.forward(&params, &x[r * 68..(r + 1) * 68], 1, &mut ws1);
            for k in 0..2 {
                assert!((ws1.output()[k] - batched[r * 2 + k]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn paper_network_sizes() {
        let a = Mlp::new(68, &[64, 64], 1, Activation::Tanh);
        assert_eq!(a.param_count(), 8641);
    }
}
