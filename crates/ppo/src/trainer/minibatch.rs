//! The loss and full gradient of one minibatch: clipped surrogate, entropy and the
//! imitation term on the actor, the (clipped) value loss on the critic.

use crate::gru::GruTape;
use crate::loss::{clipped_surrogate, clipped_value, gaussian_entropy, gaussian_log_prob, HALF_LN_2PI};
use crate::mlp::MlpWorkspace;
use crate::model::ActorCritic;

use super::rollout::RolloutBuffer;

/// Loss coefficients for one minibatch.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LossCoefs {
    pub clip: f32,
    pub clip_vf: Option<f32>,
    pub ent_coef: f32,
    pub vf_coef: f32,
    /// Current weight of the imitation term (0: none).
    pub bc: f32,
    /// Weight of the mirror term (0: none).
    pub mirror: f32,
    /// Weight of the anchor term (0: none). With neither term
    /// [`Minibatch::actor_obs`] is unused.
    pub anchor: f32,
    /// The imitation term is the teacher action's negative log-likelihood (else the
    /// squared gap of the mean).
    pub bc_nll: bool,
    /// Weight of the surrogate and entropy terms (1 except while handing over).
    pub ppo_w: f32,
}

/// Per-minibatch statistics (summed over an update's minibatches for its log).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct MbStats {
    pub pg_loss: f64,
    pub value_loss: f64,
    pub entropy_loss: f64,
    pub loss: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
    pub bc_loss: f64,
    pub mirror_loss: f64,
    pub anchor_loss: f64,
}

impl MbStats {
    /// Adds `s`'s statistics (not the total loss, which the log takes from the last
    /// minibatch).
    pub fn accumulate(&mut self, s: &MbStats) {
        self.pg_loss += s.pg_loss;
        self.value_loss += s.value_loss;
        self.entropy_loss += s.entropy_loss;
        self.clip_fraction += s.clip_fraction;
        self.approx_kl += s.approx_kl;
        self.bc_loss += s.bc_loss;
        self.mirror_loss += s.mirror_loss;
        self.anchor_loss += s.anchor_loss;
    }
}

/// A minibatch, contiguous.
#[derive(Debug, Default, Clone)]
pub(crate) struct Minibatch {
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub old_log_prob: Vec<f32>,
    pub old_values: Vec<f32>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
    /// Teacher actions (`act_dim` per sample) and their weights (1 labelled, 0 not);
    /// filled only while imitating.
    pub teacher: Vec<f32>,
    pub teacher_w: Vec<f32>,
    /// The critic's input rows `[obs | privileged features]` (asymmetric critic only;
    /// empty: the critic reads `obs`).
    pub critic_obs: Vec<f32>,
    /// With the mirror or the anchor term: the actor's input, `obs`, then (mirror term)
    /// each row's reflection, then (anchor term) the anchors, all normalised like `obs`;
    /// the actions' signs under the reflection, and the anchors' actions (`act_dim` per
    /// anchor).
    pub actor_obs: Vec<f32>,
    pub act_sign: Vec<f32>,
    pub anchor_actions: Vec<f32>,
    /// Recurrent actor only (else empty): the rows are whole sequences in time order;
    /// each row's stored starting state (`hidden` per row) and whether it continues from
    /// the row before (false at a sequence's first row and at an episode's start, where
    /// the stored state is zeros).
    pub h_init: Vec<f32>,
    pub carry: Vec<bool>,
}

impl Minibatch {
    /// What the critic reads.
    fn critic_input(&self) -> &[f32] {
        if self.critic_obs.is_empty() {
            &self.obs
        } else {
            &self.critic_obs
        }
    }

    /// With a recurrent actor (state size `nh`), after [`Minibatch::gather`] of whole
    /// sequences of `seq_len` samples: each row's stored state and carry flag.
    pub(super) fn gather_sequences(&mut self, buf: &RolloutBuffer, idx: &[usize], seq_len: usize, nh: usize) {
        self.h_init.clear();
        self.carry.clear();
        for (k, &i) in idx.iter().enumerate() {
            self.h_init.extend_from_slice(&buf.hidden_in[i * nh..(i + 1) * nh]);
            self.carry.push(k % seq_len != 0 && !buf.episode_starts[i]);
        }
    }

    /// Copies the samples `idx` of `buf` (observation, action and privileged feature
    /// sizes `od`, `ad`, `pd`), with the teacher's labels when `imitate`.
    pub(super) fn gather(
        &mut self,
        buf: &RolloutBuffer,
        idx: &[usize],
        od: usize,
        ad: usize,
        pd: usize,
        imitate: bool,
    ) {
        let bsz = idx.len();
        self.obs.resize(bsz * od, 0.0);
        self.actions.resize(bsz * ad, 0.0);
        for v in [&mut self.old_log_prob, &mut self.old_values, &mut self.advantages, &mut self.returns] {
            v.resize(bsz, 0.0);
        }
        for (k, &i) in idx.iter().enumerate() {
            self.obs[k * od..(k + 1) * od].copy_from_slice(&buf.obs[i * od..(i + 1) * od]);
            self.actions[k * ad..(k + 1) * ad].copy_from_slice(&buf.actions[i * ad..(i + 1) * ad]);
            self.old_log_prob[k] = buf.log_probs[i];
            self.old_values[k] = buf.values[i];
            self.advantages[k] = buf.advantages[i];
            self.returns[k] = buf.returns[i];
        }
        if imitate {
            self.teacher.resize(bsz * ad, 0.0);
            self.teacher_w.resize(bsz, 0.0);
            for (k, &i) in idx.iter().enumerate() {
                self.teacher[k * ad..(k + 1) * ad].copy_from_slice(&buf.teacher[i * ad..(i + 1) * ad]);
                self.teacher_w[k] = buf.teacher_w[i];
            }
        }
        if pd > 0 {
            self.critic_obs.clear();
            for &i in idx {
                self.critic_obs.extend_from_slice(&buf.obs[i * od..(i + 1) * od]);
                self.critic_obs.extend_from_slice(&buf.critic_extra[i * pd..(i + 1) * pd]);
            }
        }
    }
}

/// Scratch for gradient computation.
#[derive(Debug, Clone)]
pub(crate) struct GradWorkspace {
    pub actor: MlpWorkspace,
    pub critic: MlpWorkspace,
    /// `exp(-2 log_std)` per action dimension.
    inv_var: Vec<f32>,
    rnn: RnnScratch,
}

/// The recurrent actor's scratch: the GRU's tape, the MLP's input rows
/// `[observation | state]` and their gradient, the states' gradient, and every row's
/// starting state and carry flag (the minibatch's, then zeros for the anchors).
#[derive(Debug, Clone, Default)]
struct RnnScratch {
    tape: GruTape,
    input: Vec<f32>,
    dx: Vec<f32>,
    dh: Vec<f32>,
    h_init: Vec<f32>,
    carry: Vec<bool>,
}

impl GradWorkspace {
    pub fn new(model: &ActorCritic, batch: usize) -> Self {
        GradWorkspace {
            actor: model.actor.workspace(batch),
            critic: model.critic.workspace(batch),
            inv_var: vec![0.0; model.act_dim()],
            rnn: RnnScratch::default(),
        }
    }
}

/// The actor's half of [`MbStats`].
struct ActorStats {
    pg_loss: f64,
    entropy_loss: f64,
    approx_kl: f64,
    clip_fraction: f64,
    bc_loss: f64,
    mirror_loss: f64,
    anchor_loss: f64,
}

/// Loss and full gradient of one minibatch (actor and critic on two rayon tasks; each
/// computes the same thing whatever the thread count). `grads` is overwritten.
pub(crate) fn minibatch_gradient(
    model: &ActorCritic,
    params: &[f32],
    mb: &Minibatch,
    c: LossCoefs,
    ws: &mut GradWorkspace,
    grads: &mut [f32],
) -> MbStats {
    let (pa, pls, pc) = model.split(params);
    let (ga, gls, gc) = model.split_mut(grads);
    let GradWorkspace { actor: wa, critic: wc, inv_var, rnn } = ws;
    let (a, value_loss) = rayon::join(
        || actor_loss_grad(model, (pa, pls), (ga, gls), mb, c, (wa, inv_var, rnn)),
        || critic_loss_grad(model, pc, gc, mb, c, wc),
    );
    MbStats {
        pg_loss: a.pg_loss,
        value_loss,
        entropy_loss: a.entropy_loss,
        loss: c.ppo_w as f64 * (a.pg_loss + c.ent_coef as f64 * a.entropy_loss)
            + c.vf_coef as f64 * value_loss
            + c.bc as f64 * a.bc_loss
            + c.mirror as f64 * a.mirror_loss
            + c.anchor as f64 * a.anchor_loss,
        approx_kl: a.approx_kl,
        clip_fraction: a.clip_fraction,
        bc_loss: a.bc_loss,
        mirror_loss: a.mirror_loss,
        anchor_loss: a.anchor_loss,
    }
}

/// The actor's terms (surrogate, imitation, entropy) and their gradient with respect to
/// the actor's weights and the log std (`(ga, gls)`, overwritten).
fn actor_loss_grad(
    model: &ActorCritic,
    (pa, pls): (&[f32], &[f32]),
    (ga, gls): (&mut [f32], &mut [f32]),
    mb: &Minibatch,
    c: LossCoefs,
    (wa, inv_var, rnn): (&mut MlpWorkspace, &mut [f32], &mut RnnScratch),
) -> ActorStats {
    let b = mb.returns.len();
    // With the mirror or the anchor term the actor runs once over the states, their
    // reflections (rows b..2b) and the anchors (the rows after those); the other terms
    // read rows 0..b.
    let reflections = if c.mirror > 0.0 { b } else { 0 };
    let anchors = if c.anchor > 0.0 { mb.anchor_actions.len() / pls.len() } else { 0 };
    let rows = b + reflections + anchors;
    let obs = if rows > b { &mb.actor_obs[..] } else { &mb.obs[..] };
    let (pm, pg) = model.split_actor(pa);
    let (gm, gg) = model.split_actor_mut(ga);
    let RnnScratch { tape, input, dx, dh, h_init, carry } = rnn;
    // A recurrent actor's MLP reads [observation | GRU state]; the GRU runs over the
    // minibatch's sequences, and from zeros over each anchor (a fresh episode's state).
    let x: &[f32] = match model.recurrent {
        Some(g) => {
            let (od, nh) = (model.obs_dim(), g.hidden);
            h_init.clone_from(&mb.h_init);
            h_init.resize(rows * nh, 0.0);
            carry.clone_from(&mb.carry);
            carry.resize(rows, false);
            g.forward(pg, obs, h_init, carry, tape);
            crate::model::join_rows(obs, od, tape.output(), nh, input);
            &input[..]
        }
        None => obs,
    };
    model.actor.forward(pm, x, rows, wa);
    for (iv, ls) in inv_var.iter_mut().zip(pls) {
        *iv = (-2.0 * ls).exp();
    }
    gls.fill(0.0);
    let terms = ActorTerms { mb, c, pls, inv_var };
    let (pg_sum, kl, clipped) = terms.surrogate_grad(wa, gls);
    let bc_sum = if c.bc > 0.0 { terms.imitation_grad(wa, gls) } else { 0.0 };
    let mirror_sum = if c.mirror > 0.0 { terms.mirror_grad(wa) } else { 0.0 };
    let anchor_loss = if anchors > 0 { terms.anchor_grad(wa, b + reflections, anchors) } else { 0.0 };
    let entropy = gaussian_entropy(pls);
    for g in gls.iter_mut() {
        *g -= c.ent_coef * c.ppo_w;
    }
    match model.recurrent {
        Some(g) => {
            let (od, nh) = (model.obs_dim(), g.hidden);
            dx.resize(rows * (od + nh), 0.0);
            model.actor.backward_input(pm, x, wa, gm, dx);
            dh.resize(rows * nh, 0.0);
            for (d, row) in dh.chunks_exact_mut(nh).zip(dx.chunks_exact(od + nh)) {
                d.copy_from_slice(&row[od..]);
            }
            g.backward(pg, obs, carry, tape, dh, gg);
        }
        None => model.actor.backward(pm, x, wa, gm),
    }
    ActorStats {
        pg_loss: -pg_sum / b as f64,
        entropy_loss: -(entropy as f64),
        approx_kl: kl / b as f64,
        clip_fraction: clipped as f64 / b as f64,
        bc_loss: bc_sum / b as f64,
        mirror_loss: mirror_sum / b as f64,
        anchor_loss,
    }
}

/// What the actor's terms read: the minibatch, the coefficients, the log std and its
/// inverse variances `exp(-2 log_std)`.
#[derive(Clone, Copy)]
struct ActorTerms<'a> {
    mb: &'a Minibatch,
    c: LossCoefs,
    pls: &'a [f32],
    inv_var: &'a [f32],
}

impl ActorTerms<'_> {
    /// The clipped surrogate over the minibatch: its gradient with respect to the mean
    /// goes to the actor's output gradient, with respect to the log std is added to
    /// `gls`. Returns (sum of surrogates, sum of `(r - 1) - log r`, clipped samples).
    fn surrogate_grad(&self, wa: &mut MlpWorkspace, gls: &mut [f32]) -> (f64, f64, usize) {
        let ActorTerms { mb, c, pls, inv_var } = *self;
        let (a, b) = (pls.len(), mb.returns.len());
        let inv_b = 1.0 / b as f32;
        let (mut pg_sum, mut kl, mut clipped) = (0.0f64, 0.0f64, 0usize);
        for i in 0..b {
            let row = i * a..(i + 1) * a;
            let logp = gaussian_log_prob(&mb.actions[row.clone()], &wa.output()[row], pls);
            let log_ratio = logp - mb.old_log_prob[i];
            let ratio = log_ratio.exp();
            let (surr, dsurr) = clipped_surrogate(ratio, mb.advantages[i], c.clip);
            pg_sum += surr as f64;
            kl += ((ratio - 1.0) - log_ratio) as f64;
            if (ratio - 1.0).abs() > c.clip {
                clipped += 1;
            }
            let dlogp = -inv_b * dsurr * ratio * c.ppo_w;
            for j in 0..a {
                let mu = wa.output()[i * a + j];
                let d = mb.actions[i * a + j] - mu;
                gls[j] += dlogp * (d * d * inv_var[j] - 1.0);
                wa.output_grad_mut()[i * a + j] = dlogp * d * inv_var[j];
            }
        }
        (pg_sum, kl, clipped)
    }

    /// Gradients of `bc * mean_i w_i l_i`, added to the surrogate's: `l = |mu - a*|^2`
    /// (mean only), or `l = -log N(a*; mu, sigma)` (mean and log sigma). Returns
    /// `sum_i w_i l_i`.
    fn imitation_grad(&self, wa: &mut MlpWorkspace, gls: &mut [f32]) -> f64 {
        let ActorTerms { mb, c, pls, inv_var } = *self;
        let (a, b) = (pls.len(), mb.returns.len());
        let inv_b = 1.0 / b as f32;
        let mut bc_sum = 0.0f64;
        for i in 0..b {
            let w = mb.teacher_w[i];
            if w == 0.0 {
                continue;
            }
            for j in 0..a {
                let d = wa.output()[i * a + j] - mb.teacher[i * a + j];
                let k = c.bc * w * inv_b;
                if c.bc_nll {
                    let iv = inv_var[j];
                    bc_sum += (w * (0.5 * d * d * iv + pls[j] + HALF_LN_2PI)) as f64;
                    wa.output_grad_mut()[i * a + j] += k * d * iv;
                    gls[j] += k * (1.0 - d * d * iv);
                } else {
                    bc_sum += (w * d * d) as f64;
                    wa.output_grad_mut()[i * a + j] += k * 2.0 * d;
                }
            }
        }
        bc_sum
    }

    /// Gradient of `mirror * mean_i |mu(s_i) - sign * mu(m(s_i))|^2` with respect to both
    /// means (the reflections' rows b..2b of the output are written, the states' rows
    /// added to). Returns the sum of the squared gaps.
    fn mirror_grad(&self, wa: &mut MlpWorkspace) -> f64 {
        let ActorTerms { mb, c, pls, .. } = *self;
        let (a, b) = (pls.len(), mb.returns.len());
        let k = 2.0 * c.mirror / b as f32;
        let mut sum = 0.0f64;
        for i in 0..b {
            for j in 0..a {
                let s = mb.act_sign[j];
                let d = wa.output()[i * a + j] - s * wa.output()[(b + i) * a + j];
                sum += (d * d) as f64;
                wa.output_grad_mut()[i * a + j] += k * d;
                wa.output_grad_mut()[(b + i) * a + j] = -k * d * s;
            }
        }
        sum
    }

    /// Gradient of `anchor * mean_k |mu(s_k) - a_k|^2` over the `n` anchors in the
    /// output rows from `first` (written). Returns the mean squared gap.
    fn anchor_grad(&self, wa: &mut MlpWorkspace, first: usize, n: usize) -> f64 {
        let ActorTerms { mb, c, pls, .. } = *self;
        let a = pls.len();
        let k = 2.0 * c.anchor / n as f32;
        let mut sum = 0.0f64;
        for i in 0..n {
            for j in 0..a {
                let d = wa.output()[(first + i) * a + j] - mb.anchor_actions[i * a + j];
                sum += (d * d) as f64;
                wa.output_grad_mut()[(first + i) * a + j] = k * d;
            }
        }
        sum / n as f64
    }
}

/// The value loss `mean((R - V')^2)` and its gradient with respect to the critic's
/// weights (`gc`, overwritten).
fn critic_loss_grad(
    model: &ActorCritic,
    pc: &[f32],
    gc: &mut [f32],
    mb: &Minibatch,
    c: LossCoefs,
    wc: &mut MlpWorkspace,
) -> f64 {
    let b = mb.returns.len();
    model.critic.forward(pc, mb.critic_input(), b, wc);
    let mut vl = 0.0f64;
    for i in 0..b {
        let v = wc.output()[i];
        let (vp, dvp) = clipped_value(v, mb.old_values[i], c.clip_vf);
        let e = vp - mb.returns[i];
        vl += (e as f64) * (e as f64);
        wc.output_grad_mut()[i] = c.vf_coef * 2.0 * e / b as f32 * dvp;
    }
    model.critic.backward(pc, mb.critic_input(), wc, gc);
    vl / b as f64
}
