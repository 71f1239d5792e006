//! Error types of the crate.

use std::path::PathBuf;

/// A configuration value is out of its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid config `{field}`: {message}")]
pub struct ConfigError {
    /// Offending field (dotted path for nested fields, e.g. `net_arch.pi`).
    pub field: String,
    /// What is wrong and the allowed range.
    pub message: String,
}

impl ConfigError {
    /// Creates an error naming `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError { field: field.into(), message: message.into() }
    }
}

/// A checkpoint could not be written or was refused on load.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// File system error.
    #[error("checkpoint I/O error on {path}")]
    Io {
        /// File or directory concerned.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The sidecar JSON is unreadable or misses fields.
    #[error("checkpoint sidecar {path} is invalid: {message}")]
    Sidecar {
        /// Sidecar path.
        path: PathBuf,
        /// Details.
        message: String,
    },
    /// The weights file does not match the sha256 recorded in the sidecar.
    #[error("checkpoint weights {path} are corrupted: sha256 {actual} != recorded {expected}")]
    Corrupted {
        /// Weights path.
        path: PathBuf,
        /// Recorded digest.
        expected: String,
        /// Digest of the file on disk.
        actual: String,
    },
    /// The weights file is not valid safetensors or a tensor has the wrong shape.
    #[error("checkpoint weights {path} are invalid: {message}")]
    Weights {
        /// Weights path.
        path: PathBuf,
        /// Details.
        message: String,
    },
    /// The checkpoint does not fit what the caller expects (sizes, config, version).
    #[error("checkpoint mismatch in `{field}`: {message}")]
    Mismatch {
        /// What differs (e.g. `obs_dim`).
        field: String,
        /// Expected vs found.
        message: String,
    },
}

/// Errors of the trainer.
#[derive(Debug, thiserror::Error)]
pub enum PpoError {
    /// Invalid configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Checkpoint write/read failure.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The environment does not match the trainer (sizes, bounds).
    #[error("environment mismatch: {0}")]
    Env(String),
    /// I/O while writing logs or figures.
    #[error("I/O error on {path}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A non-finite value appeared in training (loss, gradient, parameter).
    #[error("training diverged: {0}")]
    Diverged(String),
}
