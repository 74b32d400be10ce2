//! The one in-memory copy of `session.json`, shared by the daemon and the writer thread; every
//! change is written through atomically (recording.md §2.6), under the lock so two writers never
//! interleave.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::session::SessionFile;

#[derive(Clone)]
pub(crate) struct SessionHandle {
    dir: PathBuf,
    inner: Arc<Mutex<SessionFile>>,
}

impl SessionHandle {
    pub(crate) fn new(dir: &Path, file: SessionFile) -> Self {
        SessionHandle {
            dir: dir.to_path_buf(),
            inner: Arc::new(Mutex::new(file)),
        }
    }

    pub(crate) fn dir(&self) -> &Path {
        &self.dir
    }

    /// Change the session and write it out. A failed write is returned (and the change kept in
    /// memory, so the next successful write carries it).
    pub(crate) fn update<T>(
        &self,
        change: impl FnOnce(&mut SessionFile) -> T,
    ) -> std::io::Result<T> {
        let mut guard = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        let out = change(&mut guard);
        guard.write(&self.dir)?;
        Ok(out)
    }

    pub(crate) fn snapshot(&self) -> SessionFile {
        self.inner.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}
