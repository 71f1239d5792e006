//! Flight traces: the project's trace format (docs/trace-format.md) with a `flight`
//! object added to the header, every step and the outcome, so `trinav grid --trace`, the
//! metrics and the figures read real flights like simulated ones. Written to a temporary
//! file as the flight goes and renamed into place when it ends, so a trace that exists is
//! whole (and a crash leaves the `.tmp` file to inspect).

use serde::Serialize;
use std::io::Write;
use std::path::Path;
use trinav_core::io::{AtomicFile, IoError};

/// Streams JSON lines to `.<name>.tmp-<pid>` and renames to `path` on [`Self::finish`].
pub struct FlightTraceWriter {
    out: AtomicFile,
}

impl FlightTraceWriter {
    /// Creates the temporary file (kept if the flight ends without [`Self::finish`]).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        Ok(Self { out: AtomicFile::create(path).map_err(os_error)?.keep_on_drop() })
    }

    /// Writes one line: `value`'s fields, with `"type": kind` first and a `flight` object.
    pub fn line<T: Serialize, F: Serialize>(
        &mut self,
        kind: &str,
        value: &T,
        flight: &F,
    ) -> std::io::Result<()> {
        let mut v = serde_json::to_value(value).map_err(std::io::Error::other)?;
        let obj = v.as_object_mut().ok_or_else(|| std::io::Error::other("trace line is not an object"))?;
        let mut line = serde_json::Map::new();
        line.insert("type".into(), kind.into());
        line.append(obj);
        line.insert("flight".into(), serde_json::to_value(flight).map_err(std::io::Error::other)?);
        serde_json::to_writer(&mut self.out, &line).map_err(std::io::Error::other)?;
        self.out.write_all(b"\n")?;
        // Flushed every line: if the host dies mid-flight, the temporary file holds the
        // flight up to its last step.
        self.out.flush()
    }

    /// Syncs and renames into place.
    pub fn finish(self) -> std::io::Result<()> {
        self.out.commit().map_err(os_error)
    }
}

/// The OS error alone: [`crate::FlightError::Trace`] names the trace file itself.
fn os_error(e: IoError) -> std::io::Error {
    e.source
}
