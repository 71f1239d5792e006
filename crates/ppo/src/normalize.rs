//! Running statistics and the observation / reward normalisers of SB3's `VecNormalize`.

use serde::{Deserialize, Serialize};

/// Running mean and (population) variance with Chan's parallel update, f64, initialised
/// to mean 0, var 1, count 1e-4 (SB3 `RunningMeanStd`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningMeanStd {
    /// Mean per component.
    pub mean: Vec<f64>,
    /// Variance per component.
    pub var: Vec<f64>,
    /// Number of samples seen (plus the initial 1e-4).
    pub count: f64,
}

impl RunningMeanStd {
    /// Fresh statistics of `dim` components.
    pub fn new(dim: usize) -> Self {
        RunningMeanStd { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4 }
    }

    /// Component count.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Adds a batch of `batch.len() / dim` rows (row-major).
    pub fn update(&mut self, batch: &[f64]) {
        let d = self.dim();
        let n = batch.len() / d;
        if n == 0 {
            return;
        }
        let nf = n as f64;
        let tot = self.count + nf;
        for j in 0..d {
            let bm = (0..n).map(|i| batch[i * d + j]).sum::<f64>() / nf;
            let bv = (0..n).map(|i| (batch[i * d + j] - bm).powi(2)).sum::<f64>() / nf;
            let delta = bm - self.mean[j];
            let m2 = self.var[j] * self.count + bv * nf + delta * delta * self.count * nf / tot;
            self.mean[j] += delta * nf / tot;
            self.var[j] = m2 / tot;
        }
        self.count = tot;
    }
}

/// Normalises `raw` into `out`: `clip((raw - mean) / sqrt(var + eps), -clip, clip)`.
pub fn normalize_obs(rms: &RunningMeanStd, raw: &[f32], clip: f64, eps: f64, out: &mut [f32]) {
    for (j, (o, r)) in out.iter_mut().zip(raw).enumerate() {
        *o = ((*r as f64 - rms.mean[j]) / (rms.var[j] + eps).sqrt()).clamp(-clip, clip) as f32;
    }
}

/// `VecNormalize`'s treatment of a batch of new observations (rows of `rms.dim()`):
/// updates `rms` with them (their f64 copies go to `tmp`), then normalises each row into
/// `out` with the updated statistics.
pub fn observe_batch(
    rms: &mut RunningMeanStd,
    raw: &[f32],
    clip: f64,
    eps: f64,
    tmp: &mut [f64],
    out: &mut [f32],
) {
    for (d, s) in tmp.iter_mut().zip(raw) {
        *d = *s as f64;
    }
    rms.update(tmp);
    let dim = rms.dim();
    for (o, r) in out.chunks_exact_mut(dim).zip(raw.chunks_exact(dim)) {
        normalize_obs(rms, r, clip, eps, o);
    }
}

/// Reward normaliser: keeps the discounted return of each env and divides rewards by the
/// running std of that return, clipping to `+-clip` (SB3 `VecNormalize` with
/// `norm_reward=True`; the mean is not subtracted).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RewardNormalizer {
    /// Statistics of the discounted return (one component).
    pub ret_rms: RunningMeanStd,
    /// Discounted return per env so far in the current episode.
    pub returns: Vec<f64>,
}

impl RewardNormalizer {
    /// For `n_envs` envs.
    pub fn new(n_envs: usize) -> Self {
        RewardNormalizer { ret_rms: RunningMeanStd::new(1), returns: vec![0.0; n_envs] }
    }

    /// One vectorised step: updates the returns and their statistics with the raw
    /// rewards, writes normalised rewards into `out`, then zeroes the returns of envs
    /// whose episode ended.
    pub fn step(
        &mut self,
        rewards: &[f32],
        dones: &[bool],
        gamma: f64,
        clip: f64,
        eps: f64,
        out: &mut [f32],
    ) {
        for (g, r) in self.returns.iter_mut().zip(rewards) {
            *g = *g * gamma + *r as f64;
        }
        self.ret_rms.update(&self.returns);
        let scale = (self.ret_rms.var[0] + eps).sqrt();
        for (o, r) in out.iter_mut().zip(rewards) {
            *o = (*r as f64 / scale).clamp(-clip, clip) as f32;
        }
        for (g, d) in self.returns.iter_mut().zip(dones) {
            if *d {
                *g = 0.0;
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
mod tests {
    use super::*;

    #[test]
    fn running_stats_match_batch_stats() {
        let data: Vec<f64> = (0..100).map(|i| ((i * 37) % 17) as f64 * 0.3 - 2.0).collect();
        let mut rms = RunningMeanStd::new(2);
        for chunk in data.chunks(10) {
            rms.update(chunk);
        }
        for j in 0..2 {
            let col: Vec<f64> = data.iter().skip(j).step_by(2).copied().collect();
            let m = col.iter().sum::<f64>() / 50.0;
            let v = col.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 50.0;
            // The initial pseudo-count 1e-4 shifts the estimate by O(1e-6).
            assert!((rms.mean[j] - m).abs() < 1e-5 && (rms.var[j] - v).abs() < 1e-4);
        }
        assert!((rms.count - 50.0).abs() < 1e-3);
    }

    #[test]
    fn obs_normalisation_clips() {
        let mut rms = RunningMeanStd::new(1);
        rms.update(&[1.0, 1.0, 1.0, 1.0]);
        let mut out = [0.0f32];
        normalize_obs(&rms, &[1000.0], 10.0, 1e-8, &mut out);
        assert_eq!(out[0], 10.0);
        normalize_obs(&rms, &[rms.mean[0] as f32], 10.0, 1e-8, &mut out);
        assert!(out[0].abs() < 1e-3);
    }

    #[test]
    fn reward_normaliser_tracks_discounted_return() {
        let mut rn = RewardNormalizer::new(1);
        let mut out = [0.0f32];
        // Constant reward 1, gamma 0.5: returns 1, 1.5, then reset after done.
        rn.step(&[1.0], &[false], 0.5, 10.0, 1e-8, &mut out);
        assert_eq!(rn.returns[0], 1.0);
        rn.step(&[1.0], &[true], 0.5, 10.0, 1e-8, &mut out);
        assert_eq!(rn.returns[0], 0.0);
        // Returns seen: 1.0 and 1.5 (plus the prior): out = 1 / sqrt(var).
        let mut rms = RunningMeanStd::new(1);
        rms.update(&[1.0]);
        rms.update(&[1.5]);
        assert!((out[0] as f64 - 1.0 / (rms.var[0] + 1e-8).sqrt()).abs() < 1e-6);
    }
}
