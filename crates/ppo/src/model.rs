//! The actor-critic: separate actor and critic MLPs plus a state-independent log-std,
//! all parameters in one flat vector `[actor | log_std | critic]`. A recurrent actor's
//! block is `[MLP | GRU]`: the GRU reads the observation, and the MLP reads the
//! observation followed by the GRU's new state.

use rand::Rng;

use crate::config::PpoConfig;
use crate::gru::Gru;
use crate::mlp::{Mlp, MlpWorkspace};

/// Network shapes of the Gaussian actor-critic (SB3 `MlpPolicy` with separate networks).
#[derive(Debug, Clone, PartialEq)]
pub struct ActorCritic {
    /// Observation -> action mean.
    pub actor: Mlp,
    /// Observation (and privileged features, for an asymmetric critic) -> state value.
    pub critic: Mlp,
    /// The recurrent actor's GRU (observation -> state), when there is one; the actor MLP
    /// then reads `[observation | state]`.
    pub recurrent: Option<Gru>,
}

/// Scratch for stepping the actor over a batch of rows ([`ActorCritic::actor_step`]).
#[derive(Debug, Clone, Default)]
pub struct ActorWorkspace {
    /// The MLP's workspace: its output is the action mean.
    pub mlp: MlpWorkspace,
    input: Vec<f32>,
    gru: Vec<f32>,
}

impl ActorWorkspace {
    /// The action means of the last step (`batch x act_dim`).
    pub fn output(&self) -> &[f32] {
        self.mlp.output()
    }
}

/// A recurrent actor's MLP input: each row of `obs` (`od` wide) followed by the same row
/// of the GRU states `h` (`nh` wide), into `out`.
pub(crate) fn join_rows(obs: &[f32], od: usize, h: &[f32], nh: usize, out: &mut Vec<f32>) {
    out.clear();
    for (x, s) in obs.chunks_exact(od).zip(h.chunks_exact(nh)) {
        out.extend_from_slice(x);
        out.extend_from_slice(s);
    }
}

impl ActorCritic {
    /// Shapes for `obs_dim` inputs and `act_dim` actions from `cfg.net_arch` and
    /// `cfg.activation`.
    pub fn new(obs_dim: usize, act_dim: usize, cfg: &PpoConfig) -> ActorCritic {
        ActorCritic::asymmetric(obs_dim, act_dim, 0, cfg)
    }
    /// As [`ActorCritic::new`], with a critic that also sees `critic_extra` privileged
    /// features after the observation (its input is `obs_dim + critic_extra` long).
    pub fn asymmetric(obs_dim: usize, act_dim: usize, critic_extra: usize, cfg: &PpoConfig) -> ActorCritic {
        let recurrent = cfg.recurrent.map(|r| Gru { input: obs_dim, hidden: r.hidden });
        let hidden = recurrent.map_or(0, |g| g.hidden);
        ActorCritic {
            actor: Mlp::new(obs_dim + hidden, &cfg.net_arch.pi, act_dim, cfg.activation),
            critic: Mlp::new(obs_dim + critic_extra, &cfg.net_arch.vf, 1, cfg.activation),
            recurrent,
        }
    }
    /// Privileged features the critic sees beyond the observation.
    pub fn critic_extra_dim(&self) -> usize {
        self.critic.input_dim() - self.obs_dim()
    }
    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.actor.input_dim() - self.hidden_dim()
    }
    /// Size of the recurrent actor's state (0 for a feedforward actor).
    pub fn hidden_dim(&self) -> usize {
        self.recurrent.map_or(0, |g| g.hidden)
    }
    /// Splits the actor's block into (MLP, GRU; empty without one).
    pub fn split_actor<'a>(&self, pa: &'a [f32]) -> (&'a [f32], &'a [f32]) {
        pa.split_at(self.actor.param_count())
    }
    /// Mutable [`ActorCritic::split_actor`].
    pub fn split_actor_mut<'a>(&self, pa: &'a mut [f32]) -> (&'a mut [f32], &'a mut [f32]) {
        pa.split_at_mut(self.actor.param_count())
    }
    /// Scratch for [`ActorCritic::actor_step`] over `batch` rows.
    pub fn actor_workspace(&self, batch: usize) -> ActorWorkspace {
        ActorWorkspace { mlp: self.actor.workspace(batch), ..ActorWorkspace::default() }
    }
    /// The actor over `batch` rows of (normalised) observations `obs`, the means into
    /// `ws.output()`. A recurrent actor reads each row's previous state from `hidden`
    /// (`batch x hidden_dim`; zeros start an episode) and leaves the new state there; a
    /// feedforward one ignores it.
    pub fn actor_step(
        &self,
        pa: &[f32],
        obs: &[f32],
        batch: usize,
        hidden: &mut [f32],
        ws: &mut ActorWorkspace,
    ) {
        let (pm, pg) = self.split_actor(pa);
        let Some(g) = self.recurrent else {
            self.actor.forward(pm, obs, batch, &mut ws.mlp);
            return;
        };
        let (od, nh) = (self.obs_dim(), g.hidden);
        debug_assert_eq!(hidden.len(), batch * nh);
        let mut next = [0.0f32; crate::gru::MAX_HIDDEN];
        for (x, h) in obs.chunks_exact(od).zip(hidden.chunks_exact_mut(nh)) {
            g.step(pg, x, h, &mut ws.gru, &mut next[..nh]);
            h.copy_from_slice(&next[..nh]);
        }
        join_rows(obs, od, hidden, nh, &mut ws.input);
        self.actor.forward(pm, &ws.input, batch, &mut ws.mlp);
    }
    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.actor.output_dim()
    }
    /// All parameters: actor + log-std + critic (17,283 for the paper's 68-input net).
    pub fn param_count(&self) -> usize {
        self.actor_param_count() + self.act_dim() + self.critic.param_count()
    }
    /// Parameters needed at inference (actor only: its MLP and GRU).
    pub fn actor_param_count(&self) -> usize {
        self.actor.param_count() + self.recurrent.map_or(0, |g| g.param_count())
    }
    /// Offset of the log-std block.
    pub fn log_std_offset(&self) -> usize {
        self.actor_param_count()
    }
    /// Offset of the critic block.
    pub fn critic_offset(&self) -> usize {
        self.actor_param_count() + self.act_dim()
    }
    /// Splits a flat vector into (actor, log_std, critic).
    pub fn split<'a>(&self, p: &'a [f32]) -> (&'a [f32], &'a [f32], &'a [f32]) {
        let (a, rest) = p.split_at(self.actor_param_count());
        let (s, c) = rest.split_at(self.act_dim());
        (a, s, c)
    }
    /// Mutable split into (actor, log_std, critic).
    pub fn split_mut<'a>(&self, p: &'a mut [f32]) -> (&'a mut [f32], &'a mut [f32], &'a mut [f32]) {
        let (a, rest) = p.split_at_mut(self.actor_param_count());
        let (s, c) = rest.split_at_mut(self.act_dim());
        (a, s, c)
    }

    /// Initial parameters: orthogonal (gains sqrt 2 hidden, 0.01 policy head, 1 value
    /// head, zero biases) or PyTorch default init, and log-std = `cfg.log_std_init`; a
    /// GRU takes PyTorch's default, drawn after the MLPs (so a feedforward model draws
    /// exactly what it always did).
    pub fn init_params<R: Rng>(&self, cfg: &PpoConfig, rng: &mut R) -> Vec<f32> {
        let mut p = vec![0.0f32; self.param_count()];
        let (a, s, c) = self.split_mut(&mut p);
        let (am, ag) = self.split_actor_mut(a);
        if cfg.ortho_init {
            self.actor.init_orthogonal(am, 2f64.sqrt(), 0.01, rng);
            self.critic.init_orthogonal(c, 2f64.sqrt(), 1.0, rng);
        } else {
            self.actor.init_default(am, rng);
            self.critic.init_default(c, rng);
        }
        if let Some(g) = self.recurrent {
            g.init_default(ag, rng);
        }
        s.fill(cfg.log_std_init as f32);
        p
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn paper_network_has_17283_parameters() {
        let m = ActorCritic::new(68, 1, &PpoConfig::paper());
        assert_eq!(m.param_count(), 17_283);
        assert_eq!(m.actor_param_count(), 8_641);
    }

    #[test]
    fn recurrent_actor_shapes_and_layout() {
        let cfg = PpoConfig {
            recurrent: Some(crate::config::Recurrent { hidden: 16, seq_len: 16 }),
            ..PpoConfig::paper()
        };
        let m = ActorCritic::new(90, 1, &cfg);
        assert_eq!(m.obs_dim(), 90);
        assert_eq!(m.actor.input_dim(), 106);
        let gru = 3 * 16 * (90 + 16 + 2);
        assert_eq!(m.actor_param_count(), m.actor.param_count() + gru);
        // Within the onboard budget of 64 KB of f32 actor weights.
        assert!(4 * m.actor_param_count() <= 65_536, "{}", m.actor_param_count());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let p = m.init_params(&cfg, &mut rng);
        let (pa, _, _) = m.split(&p);
        let mut ws = m.actor_workspace(2);
        let obs: Vec<f32> = (0..180).map(|i| (i as f32 * 0.37).sin()).collect();
        let mut h = vec![0.0f32; 32];
        m.actor_step(pa, &obs, 2, &mut h, &mut ws);
        let first = ws.output().to_vec();
        assert!(h.iter().any(|v| *v != 0.0));
        // Same observation, carried state: another action; from zeros again: the first.
        m.actor_step(pa, &obs, 2, &mut h, &mut ws);
        assert_ne!(ws.output(), &first[..]);
        h.fill(0.0);
        m.actor_step(pa, &obs, 2, &mut h, &mut ws);
        assert_eq!(ws.output(), &first[..]);
    }
}
