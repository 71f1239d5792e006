//! Output-directory I/O: atomic writes (a sibling temporary file, synced, renamed over
//! the target), file digests and the directory lock.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (readers see the old or the new file, never a mix).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).with_context(|| format!("renaming onto {}", path.display()))?;
    Ok(())
}

/// Hex SHA-256 of a file's bytes.
pub fn sha256_file(path: &Path) -> Result<String> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// An exclusive claim on an output directory, held until dropped (or the process ends).
#[derive(Debug)]
pub struct DirLock {
    _file: std::fs::File,
}

/// Name of the lock file inside a locked output directory.
pub const LOCK_FILE: &str = ".trinav.lock";

/// Creates `dir` if needed and takes an exclusive lock on `dir/.trinav.lock`, so that two
/// trinav processes never write results or checkpoints into the same directory at once
/// (they would interleave files). A second process gets an error that names the
/// directory; the lock is released when the first one exits, however it exits.
pub fn lock_dir(dir: &Path) -> Result<DirLock> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(LOCK_FILE);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    match file.try_lock() {
        Ok(()) => Ok(DirLock { _file: file }),
        Err(std::fs::TryLockError::WouldBlock) => anyhow::bail!(
            "another trinav process is writing to {} (it holds {}); wait for it to finish or choose another output directory",
            dir.display(),
            path.display()
        ),
        Err(std::fs::TryLockError::Error(e)) => Err(e).with_context(|| format!("locking {}", path.display())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_locked_directory_is_refused_until_released() {
        let dir = std::env::temp_dir().join(format!("trinav-lock-{}", std::process::id()));
        let first = lock_dir(&dir).unwrap();
        let e = lock_dir(&dir).unwrap_err().to_string();
        assert!(e.contains("another trinav process") && e.contains(&dir.display().to_string()), "{e}");
        drop(first);
        let _again = lock_dir(&dir).unwrap();
    }
}
