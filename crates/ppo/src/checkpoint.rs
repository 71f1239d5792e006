//! Checkpoints: a directory holding `model.safetensors` (weights, and the Adam moments
//! for training checkpoints) and `model.json` (sidecar: config, sizes, normalisation
//! statistics, versions, sha256 of the weights file, caller's `env_meta`, training state).
//! Written atomically (temporary directory, then rename). Format: `docs/ppo.md`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::config::PpoConfig;
use crate::error::CheckpointError;
use crate::model::ActorCritic;
use crate::normalize::{RewardNormalizer, RunningMeanStd};
use crate::trainer::{Bookkeeping, Progress};
use crate::vec_env::{EnvSlotState, RngState};

/// Identifier in `format`.
pub const FORMAT: &str = "trinav-ppo-checkpoint";
/// Current `format_version`.
pub const FORMAT_VERSION: u32 = 1;
/// Weights file name inside a checkpoint directory.
pub const WEIGHTS_FILE: &str = "model.safetensors";
/// Sidecar file name inside a checkpoint directory.
pub const SIDECAR_FILE: &str = "model.json";

/// Everything needed to continue training exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingState {
    /// Trainer seed.
    pub seed: u64,
    /// Run length, env steps, epochs and updates (keys `total_timesteps`,
    /// `num_timesteps`, `n_updates`, `iteration`).
    #[serde(flatten)]
    pub progress: Progress,
    /// Adam step count.
    pub adam_t: u64,
    /// Minibatch shuffling stream.
    pub rng: RngState,
    /// Reward normaliser (return statistics and per-env returns).
    pub reward_norm: RewardNormalizer,
    /// Per-env random streams and current episodes (restored by replay).
    pub envs: Vec<EnvSlotState>,
    /// Normalised last observation per env.
    pub last_obs: Vec<f32>,
    /// Whether each env's last observation starts an episode.
    pub last_episode_starts: Vec<bool>,
    /// Recent episodes, the evaluation and checkpoint schedule and the best evaluation
    /// (keys `ep_info`, `next_eval`, `next_checkpoint`, `best_eval`).
    #[serde(flatten)]
    pub bookkeeping: Bookkeeping,
    /// Normalised privileged critic features of the last state per env (asymmetric
    /// critic only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub last_critic_extra: Vec<f32>,
    /// The recurrent actor's state per env after the last step (recurrent actor only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hidden: Vec<f32>,
}

/// The sidecar `model.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointMeta {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// Version of trinav-ppo that wrote it.
    pub crate_version: String,
    /// Weights file name (relative to the directory).
    pub weights_file: String,
    /// sha256 of the weights file, hex.
    pub weights_sha256: String,
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// Lower action bounds.
    pub action_low: Vec<f32>,
    /// Upper action bounds.
    pub action_high: Vec<f32>,
    /// Total parameters (actor + log_std + critic).
    pub param_count: usize,
    /// Full PPO configuration (network shape, normalisation flags and clips).
    pub config: PpoConfig,
    /// Observation statistics (used when `config.normalize_obs`).
    pub obs_rms: RunningMeanStd,
    /// Privileged features the critic sees after the observation (an asymmetric
    /// actor-critic; 0 for none). The actor, and inference, never use them.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub critic_extra_dim: usize,
    /// Statistics of those features (when `critic_extra_dim > 0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critic_extra_rms: Option<RunningMeanStd>,
    /// Caller-provided description of the environment, returned on load.
    pub env_meta: serde_json::Value,
    /// Training state (absent in inference-only exports).
    pub training: Option<TrainingState>,
}

impl CheckpointMeta {
    /// Builds the sidecar (digest filled in by [`save`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        config: &PpoConfig,
        obs_dim: usize,
        act_dim: usize,
        action_low: Vec<f32>,
        action_high: Vec<f32>,
        obs_rms: RunningMeanStd,
        env_meta: serde_json::Value,
        training: Option<TrainingState>,
    ) -> Self {
        CheckpointMeta {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            weights_file: WEIGHTS_FILE.into(),
            weights_sha256: String::new(),
            obs_dim,
            act_dim,
            action_low,
            action_high,
            param_count: ActorCritic::new(obs_dim, act_dim, config).param_count(),
            config: config.clone(),
            obs_rms,
            critic_extra_dim: 0,
            critic_extra_rms: None,
            env_meta,
            training,
        }
    }

    /// The sidecar of an asymmetric actor-critic whose critic also sees
    /// `rms.mean.len()` privileged features.
    pub fn with_critic_extra(mut self, rms: RunningMeanStd) -> Self {
        self.critic_extra_dim = rms.mean.len();
        self.param_count =
            ActorCritic::asymmetric(self.obs_dim, self.act_dim, self.critic_extra_dim, &self.config)
                .param_count();
        self.critic_extra_rms = Some(rms);
        self
    }

    /// The network shapes the sidecar describes.
    pub fn model(&self) -> ActorCritic {
        ActorCritic::asymmetric(self.obs_dim, self.act_dim, self.critic_extra_dim, &self.config)
    }
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// A loaded, validated checkpoint.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// Sidecar.
    pub meta: CheckpointMeta,
    /// Flat parameters `[actor | log_std | critic]`.
    pub params: Vec<f32>,
    /// Adam moments (m, v) when present.
    pub adam: Option<(Vec<f32>, Vec<f32>)>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io { path: path.to_path_buf(), source }
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Tensor names and shapes of `model`, in parameter order.
fn tensor_layout(model: &ActorCritic) -> Vec<(String, Vec<usize>, usize)> {
    let mut out = Vec::new();
    let mut off = 0;
    for (prefix, mlp) in [("actor", &model.actor), ("critic", &model.critic)] {
        if prefix == "critic" {
            if let Some(g) = model.recurrent {
                // PyTorch's nn.GRU names (one layer).
                let (i, h) = (g.input, g.hidden);
                for (name, shape) in [
                    ("actor.gru.weight_ih_l0", vec![3 * h, i]),
                    ("actor.gru.weight_hh_l0", vec![3 * h, h]),
                    ("actor.gru.bias_ih_l0", vec![3 * h]),
                    ("actor.gru.bias_hh_l0", vec![3 * h]),
                ] {
                    let n: usize = shape.iter().product();
                    out.push((name.to_string(), shape, off));
                    off += n;
                }
            }
            out.push(("log_std".to_string(), vec![model.act_dim()], off));
            off += model.act_dim();
        }
        for l in 0..mlp.n_layers() {
            let (i, o) = (mlp.sizes()[l], mlp.sizes()[l + 1]);
            out.push((format!("{prefix}.{l}.weight"), vec![o, i], off));
            off += o * i;
            out.push((format!("{prefix}.{l}.bias"), vec![o], off));
            off += o;
        }
    }
    out
}

fn le_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes `dir/model.safetensors` and `dir/model.json` atomically: both go to a
/// temporary sibling directory which then replaces `dir`.
pub fn save(
    dir: &Path,
    model: &ActorCritic,
    params: &[f32],
    adam: Option<(&[f32], &[f32])>,
    mut meta: CheckpointMeta,
) -> Result<(), CheckpointError> {
    let layout = tensor_layout(model);
    let mut blobs: Vec<(String, Vec<usize>, Vec<u8>)> = layout
        .iter()
        .map(|(name, shape, off)| {
            let n: usize = shape.iter().product();
            (name.clone(), shape.clone(), le_bytes(&params[*off..*off + n]))
        })
        .collect();
    if let Some((m, v)) = adam {
        blobs.push(("optim.adam.m".into(), vec![m.len()], le_bytes(m)));
        blobs.push(("optim.adam.v".into(), vec![v.len()], le_bytes(v)));
    }
    let views: Vec<(String, TensorView<'_>)> = blobs
        .iter()
        .map(|(n, s, b)| {
            TensorView::new(Dtype::F32, s.clone(), b)
                .map(|t| (n.clone(), t))
                .map_err(|e| CheckpointError::Weights { path: dir.to_path_buf(), message: e.to_string() })
        })
        .collect::<Result<_, _>>()?;
    let mut info = HashMap::new();
    info.insert("format".to_string(), FORMAT.to_string());
    let bytes = safetensors::serialize(views, &Some(info))
        .map_err(|e| CheckpointError::Weights { path: dir.to_path_buf(), message: e.to_string() })?;
    meta.weights_sha256 = sha256_hex(&bytes);
    meta.weights_file = WEIGHTS_FILE.into();
    let json = serde_json::to_string_pretty(&meta)
        .map_err(|e| CheckpointError::Sidecar { path: dir.join(SIDECAR_FILE), message: e.to_string() })?;

    let parent = dir.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    let name =
        dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "checkpoint".into());
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    std::fs::write(tmp.join(WEIGHTS_FILE), &bytes).map_err(io(&tmp))?;
    std::fs::write(tmp.join(SIDECAR_FILE), json).map_err(io(&tmp))?;
    if dir.exists() {
        let _ = std::fs::remove_dir_all(&old);
        std::fs::rename(dir, &old).map_err(io(dir))?;
    }
    std::fs::rename(&tmp, dir).map_err(io(dir))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// Reads and validates a checkpoint directory: sidecar format and version, config
/// validity, sha256 of the weights, every tensor's presence and shape, statistics sizes.
pub fn load(dir: &Path) -> Result<Loaded, CheckpointError> {
    let side = dir.join(SIDECAR_FILE);
    let text = std::fs::read_to_string(&side).map_err(io(&side))?;
    let meta: CheckpointMeta = serde_json::from_str(&text)
        .map_err(|e| CheckpointError::Sidecar { path: side.clone(), message: e.to_string() })?;
    check_sidecar(&meta, &side)?;
    let wpath = dir.join(&meta.weights_file);
    let bytes = std::fs::read(&wpath).map_err(io(&wpath))?;
    let actual = sha256_hex(&bytes);
    if actual != meta.weights_sha256 {
        return Err(CheckpointError::Corrupted {
            path: wpath,
            expected: meta.weights_sha256.clone(),
            actual,
        });
    }
    let model = meta.model();
    check_sizes(&meta, &model)?;
    let (params, adam) = read_weights(&bytes, &wpath, &model)?;
    Ok(Loaded { meta, params, adam })
}

/// The sidecar's own fields: format, version, a valid config, a plain weights file name.
fn check_sidecar(meta: &CheckpointMeta, side: &Path) -> Result<(), CheckpointError> {
    let sidecar_err = |m: String| CheckpointError::Sidecar { path: side.to_path_buf(), message: m };
    if meta.format != FORMAT {
        return Err(sidecar_err(format!("format is `{}`, expected `{FORMAT}`", meta.format)));
    }
    if meta.format_version != FORMAT_VERSION {
        return Err(CheckpointError::Mismatch {
            field: "format_version".into(),
            message: format!("file has {}, this build reads {FORMAT_VERSION}", meta.format_version),
        });
    }
    meta.config.validate().map_err(|e| sidecar_err(format!("config: {e}")))?;
    if meta.weights_file.contains('/') || meta.weights_file.contains('\\') {
        return Err(sidecar_err("weights_file must be a plain file name".into()));
    }
    Ok(())
}

/// The sidecar's sizes against the network it describes: parameter count, action
/// bounds, statistics.
fn check_sizes(meta: &CheckpointMeta, model: &ActorCritic) -> Result<(), CheckpointError> {
    let mismatch = |f: &str, m: String| CheckpointError::Mismatch { field: f.into(), message: m };
    if model.param_count() != meta.param_count {
        return Err(mismatch(
            "param_count",
            format!("sidecar says {}, config and sizes give {}", meta.param_count, model.param_count()),
        ));
    }
    if meta.action_low.len() != meta.act_dim || meta.action_high.len() != meta.act_dim {
        return Err(mismatch("action_low", "bounds must have act_dim entries".into()));
    }
    if meta.obs_rms.mean.len() != meta.obs_dim || meta.obs_rms.var.len() != meta.obs_dim {
        return Err(mismatch("obs_rms", format!("statistics must have obs_dim = {} entries", meta.obs_dim)));
    }
    let extra_ok = match &meta.critic_extra_rms {
        None => meta.critic_extra_dim == 0,
        Some(r) => r.mean.len() == meta.critic_extra_dim && r.var.len() == meta.critic_extra_dim,
    };
    if !extra_ok {
        return Err(mismatch(
            "critic_extra_rms",
            format!("statistics must have critic_extra_dim = {} entries", meta.critic_extra_dim),
        ));
    }
    Ok(())
}

/// Flat parameters in `model`'s layout (every tensor present, f32 and of its shape, all
/// finite) and the Adam moments when the file has them.
#[allow(clippy::type_complexity)]
fn read_weights(
    bytes: &[u8],
    wpath: &Path,
    model: &ActorCritic,
) -> Result<(Vec<f32>, Option<(Vec<f32>, Vec<f32>)>), CheckpointError> {
    let st = SafeTensors::deserialize(bytes)
        .map_err(|e| CheckpointError::Weights { path: wpath.to_path_buf(), message: e.to_string() })?;
    let read = |name: &str, shape: &[usize]| -> Result<Vec<f32>, CheckpointError> {
        let t = st.tensor(name).map_err(|e| CheckpointError::Weights {
            path: wpath.to_path_buf(),
            message: format!("tensor `{name}`: {e}"),
        })?;
        if t.dtype() != Dtype::F32 || t.shape() != shape {
            return Err(CheckpointError::Mismatch {
                field: name.into(),
                message: format!("expected f32 {:?}, found {:?} {:?}", shape, t.dtype(), t.shape()),
            });
        }
        Ok(t.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    };
    let mut params = vec![0.0f32; model.param_count()];
    for (name, shape, off) in tensor_layout(model) {
        let v = read(&name, &shape)?;
        params[off..off + v.len()].copy_from_slice(&v);
    }
    if params.iter().any(|p| !p.is_finite()) {
        return Err(CheckpointError::Weights {
            path: wpath.to_path_buf(),
            message: "non-finite parameter".into(),
        });
    }
    let np = model.param_count();
    let adam = match (st.tensor("optim.adam.m"), st.tensor("optim.adam.v")) {
        (Ok(_), Ok(_)) => Some((read("optim.adam.m", &[np])?, read("optim.adam.v", &[np])?)),
        _ => None,
    };
    Ok((params, adam))
}
