//! The actor-critic: separate actor and critic MLPs plus a state-independent log-std,
//! all parameters in one flat vector `[actor | log_std | critic]`.

use rand::Rng;

use crate::config::PpoConfig;
use crate::mlp::Mlp;

/// Network shapes of the Gaussian actor-critic (SB3 `MlpPolicy` with separate networks).
#[derive(Debug, Clone, PartialEq)]
pub struct ActorCritic {
    /// Observation -> action mean.
    pub actor: Mlp,
    /// Observation (and privileged features, for an asymmetric critic) -> state value.
    pub critic: Mlp,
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
        ActorCritic {
            actor: Mlp::new(obs_dim, &cfg.net_arch.pi, act_dim, cfg.activation),
            critic: Mlp::new(obs_dim + critic_extra, &cfg.net_arch.vf, 1, cfg.activation),
        }
    }
    /// Privileged features the critic sees beyond the observation.
    pub fn critic_extra_dim(&self) -> usize {
        self.critic.input_dim() - self.actor.input_dim()
    }
    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.actor.input_dim()
    }
    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.actor.output_dim()
    }
    /// All parameters: actor + log-std + critic (17,283 for the paper's 68-input net).
    pub fn param_count(&self) -> usize {
        self.actor.param_count() + self.act_dim() + self.critic.param_count()
    }
    /// Parameters needed at inference (actor only).
    pub fn actor_param_count(&self) -> usize {
        self.actor.param_count()
    }
    /// Offset of the log-std block.
    pub fn log_std_offset(&self) -> usize {
        self.actor.param_count()
    }
    /// Offset of the critic block.
    pub fn critic_offset(&self) -> usize {
        self.actor.param_count() + self.act_dim()
    }
    /// Splits a flat vector into (actor, log_std, critic).
    pub fn split<'a>(&self, p: &'a [f32]) -> (&'a [f32], &'a [f32], &'a [f32]) {
        let (a, rest) = p.split_at(self.actor.param_count());
        let (s, c) = rest.split_at(self.act_dim());
        (a, s, c)
    }
    /// Mutable split into (actor, log_std, critic).
    pub fn split_mut<'a>(&self, p: &'a mut [f32]) -> (&'a mut [f32], &'a mut [f32], &'a mut [f32]) {
        let (a, rest) = p.split_at_mut(self.actor.param_count());
        let (s, c) = rest.split_at_mut(self.act_dim());
        (a, s, c)
    }

    /// Initial parameters: orthogonal (gains sqrt 2 hidden, 0.01 policy head, 1 value
    /// head, zero biases) or PyTorch default init, and log-std = `cfg.log_std_init`.
    pub fn init_params<R: Rng>(&self, cfg: &PpoConfig, rng: &mut R) -> Vec<f32> {
        let mut p = vec![0.0f32; self.param_count()];
        let (a, s, c) = self.split_mut(&mut p);
        if cfg.ortho_init {
            self.actor.init_orthogonal(a, 2f64.sqrt(), 0.01, rng);
            self.critic.init_orthogonal(c, 2f64.sqrt(), 1.0, rng);
        } else {
            self.actor.init_default(a, rng);
            self.critic.init_default(c, rng);
        }
        s.fill(cfg.log_std_init as f32);
        p
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
mod tests {
    use super::*;

    #[test]
    fn paper_network_has_17283_parameters() {
        let m = ActorCritic::new(68, 1, &PpoConfig::paper());
        assert_eq!(m.param_count(), 17_283);
        assert_eq!(m.actor_param_count(), 8_641);
    }
}
