//! Output files that readers never see half-written, and the lock that keeps two trinav
//! processes out of one output directory.
//!
//! Every file trinav writes for others to read (episode CSVs, summaries, reports,
//! manifests, traces) goes through [`AtomicFile`]: the bytes go to a temporary sibling
//! `.<name>.tmp-<pid>`, which is synced and renamed over the target, so a reader sees the
//! old file or the new one, never a mix, and a crash leaves the target untouched.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An I/O failure, with the file it happened on and what was being done.
///
/// The OS error is the [`source`](std::error::Error::source), not part of the message, so
/// an error chain prints it once.
#[derive(Debug, thiserror::Error)]
#[error("{action} {}", path.display())]
pub struct IoError {
    /// What was being done (`creating`, `writing`, `renaming onto`, ...).
    pub action: &'static str,
    /// The file or directory.
    pub path: PathBuf,
    /// The OS error.
    #[source]
    pub source: std::io::Error,
}

impl IoError {
    /// An error while `action` on `path`.
    pub fn new(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        Self { action, path: path.to_path_buf(), source }
    }
}

/// A file written to a temporary sibling and renamed into place by [`AtomicFile::commit`].
///
/// Dropping it uncommitted removes the temporary file, unless [`AtomicFile::keep_on_drop`]
/// was asked for (a flight trace keeps what was flown up to a failure).
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
    keep_on_drop: bool,
}

impl AtomicFile {
    /// Creates the parent directory if needed and opens the temporary file.
    pub fn create(path: &Path) -> Result<Self, IoError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| IoError::new("creating", dir, e))?;
        }
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        let f = File::create(&tmp).map_err(|e| IoError::new("creating", &tmp, e))?;
        Ok(Self { path: path.to_path_buf(), tmp, out: Some(BufWriter::new(f)), keep_on_drop: false })
    }

    /// Leaves the temporary file in place when dropped without a commit.
    pub fn keep_on_drop(mut self) -> Self {
        self.keep_on_drop = true;
        self
    }

    /// The temporary file being written.
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// The file it will become.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn writer(&mut self) -> std::io::Result<&mut BufWriter<File>> {
        self.out.as_mut().ok_or_else(|| std::io::Error::other("file already committed"))
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<(), IoError> {
        if let Some(out) = self.out.take() {
            let f = out.into_inner().map_err(|e| IoError::new("writing", &self.tmp, e.into_error()))?;
            f.sync_all().map_err(|e| IoError::new("syncing", &self.tmp, e))?;
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| IoError::new("renaming onto", &self.path, e))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer()?.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer()?.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.is_some() && !self.keep_on_drop {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` atomically (readers see the old or the new file, never a mix).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| IoError::new("writing", &f.tmp, e))?;
    f.commit()
}

/// Name of the lock file inside a locked output directory.
pub const LOCK_FILE: &str = ".trinav.lock";

/// Why an output directory could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the lock.
    #[error(
        "another trinav process is writing to {} (it holds {}); wait for it to finish or choose another output directory",
        dir.display(),
        lock.display()
    )]
    Busy {
        /// The output directory.
        dir: PathBuf,
        /// Its lock file.
        lock: PathBuf,
    },
    /// The directory or its lock file could not be created or locked.
    #[error(transparent)]
    Io(#[from] IoError),
}

/// An exclusive claim on an output directory, held until dropped (or the process ends).
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

/// Creates `dir` if needed and takes an exclusive lock on `dir/.trinav.lock`, so that two
/// trinav processes never write results or checkpoints into the same directory at once
/// (they would interleave files). A second process gets [`LockError::Busy`], which names
/// the directory; the lock is released when the first one exits, however it exits.
pub fn lock_dir(dir: &Path) -> Result<DirLock, LockError> {
    std::fs::create_dir_all(dir).map_err(|e| IoError::new("creating", dir, e))?;
    let path = dir.join(LOCK_FILE);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| IoError::new("opening", &path, e))?;
    match file.try_lock() {
        Ok(()) => Ok(DirLock { _file: file }),
        Err(std::fs::TryLockError::WouldBlock) => Err(LockError::Busy { dir: dir.to_path_buf(), lock: path }),
        Err(std::fs::TryLockError::Error(e)) => Err(IoError::new("locking", &path, e).into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("trinav-core-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_locked_directory_is_refused_until_released() {
        let dir = temp("lock");
        let first = lock_dir(&dir).unwrap();
        let e = lock_dir(&dir).unwrap_err().to_string();
        assert!(e.contains("another trinav process") && e.contains(&dir.display().to_string()), "{e}");
        drop(first);
        let _again = lock_dir(&dir).unwrap();
    }

    #[test]
    fn write_atomic_creates_parents_and_leaves_no_temporary_file() {
        let dir = temp("write");
        let path = dir.join("a/b/out.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> =
            std::fs::read_dir(path.parent().unwrap()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["out.txt"]);
    }

    #[test]
    fn an_uncommitted_file_never_replaces_the_target() {
        let dir = temp("drop");
        let path = dir.join("out.txt");
        write_atomic(&path, b"old").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"new, half").unwrap();
        let tmp = f.temp_path().to_path_buf();
        drop(f);
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert!(!tmp.exists());
        let mut kept = AtomicFile::create(&path).unwrap().keep_on_drop();
        kept.write_all(b"partial").unwrap();
        kept.flush().unwrap();
        let tmp = kept.temp_path().to_path_buf();
        drop(kept);
        assert_eq!(std::fs::read(&tmp).unwrap(), b"partial");
    }

    #[test]
    fn errors_name_the_file_once() {
        let e = write_atomic(Path::new("/proc/no/such/dir/x"), b"").unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("creating /proc/no/such/dir"), "{msg}");
        assert!(!msg.contains(&e.source.to_string()), "{msg}");
    }
}
