//! CSV training log with Stable-Baselines3 column names (one row per update).

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use crate::error::PpoError;

/// Columns of `progress.csv`, in order.
pub const COLUMNS: [&str; 19] = [
    "time/iterations",
    "time/total_timesteps",
    "time/fps",
    "time/time_elapsed",
    "rollout/ep_rew_mean",
    "rollout/ep_len_mean",
    "train/value_loss",
    "train/policy_gradient_loss",
    "train/entropy_loss",
    "train/loss",
    "train/approx_kl",
    "train/clip_fraction",
    "train/explained_variance",
    "train/std",
    "train/learning_rate",
    "train/n_updates",
    "eval/mean_reward",
    "eval/success_rate",
    "train/bc_loss",
];

/// Appends rows to a CSV file (creates it with the header when missing).
pub struct CsvLog {
    file: File,
    path: PathBuf,
}

impl CsvLog {
    /// Opens `path` for appending; writes the header if the file is new or empty.
    pub fn open(path: &Path) -> Result<CsvLog, PpoError> {
        let io = |source| PpoError::Io { path: path.to_path_buf(), source };
        let fresh = std::fs::metadata(path).map(|m| m.len() == 0).unwrap_or(true);
        if !fresh {
            // Appending rows under another header would misalign every column.
            let first = BufReader::new(File::open(path).map_err(io)?).lines().next();
            let header = first.transpose().map_err(io)?.unwrap_or_default();
            if header != COLUMNS.join(",") {
                return Err(PpoError::Env(format!(
                    "{} has other columns than this version writes ({}); move it away to continue the run",
                    path.display(),
                    COLUMNS.join(",")
                )));
            }
        }
        let mut file = OpenOptions::new().create(true).append(true).open(path).map_err(io)?;
        if fresh {
            writeln!(file, "{}", COLUMNS.join(",")).map_err(io)?;
        }
        Ok(CsvLog { file, path: path.to_path_buf() })
    }

    /// Writes one row (`None` and non-finite values are written as empty cells).
    pub fn write_row(&mut self, row: &[Option<f64>; COLUMNS.len()]) -> Result<(), PpoError> {
        let line: Vec<String> = row
            .iter()
            .map(|v| match v {
                Some(x) if x.is_finite() => format!("{x}"),
                _ => String::new(),
            })
            .collect();
        writeln!(self.file, "{}", line.join(","))
            .map_err(|source| PpoError::Io { path: self.path.clone(), source })
    }
}

/// Reads a CSV written by [`CsvLog`]: header names and, per column, the values (NaN for
/// empty cells).
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), PpoError> {
    let io = |source| PpoError::Io { path: path.to_path_buf(), source };
    let mut lines = BufReader::new(File::open(path).map_err(io)?).lines();
    let header: Vec<String> = match lines.next() {
        Some(l) => l.map_err(io)?.split(',').map(str::to_string).collect(),
        None => return Ok((Vec::new(), Vec::new())),
    };
    let mut cols = vec![Vec::new(); header.len()];
    for line in lines {
        let line = line.map_err(io)?;
        if line.trim().is_empty() {
            continue;
        }
        for (c, cell) in cols.iter_mut().zip(line.split(',')) {
            c.push(cell.trim().parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    Ok((header, cols))
}
