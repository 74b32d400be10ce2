//! `STATE_DIR/packmap.lock`: one daemon per state directory (recording.md §2.4). The lock is a
//! `flock`, so it dies with the process (SIGKILL, power loss) and never needs cleaning up; the file
//! holds the pid so a second daemon can name the holder.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use nix::fcntl::{Flock, FlockArg};

pub(crate) const LOCK_FILE: &str = "packmap.lock";

#[derive(Debug, thiserror::Error)]
pub(crate) enum LockError {
    #[error("{path}: busy: another packmap log (pid {pid}) is recording into this state directory")]
    Busy { path: PathBuf, pid: String },
    #[error("{path}: {what}: {source}")]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: io::Error,
    },
}

pub(crate) struct StateLock {
    _lock: Flock<File>,
}

impl StateLock {
    pub(crate) fn acquire(state_dir: &Path) -> Result<StateLock, LockError> {
        let path = state_dir.join(LOCK_FILE);
        let io_err = |what: &'static str| {
            let path = path.clone();
            move |source| LockError::Io { path, what, source }
        };
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io_err("cannot open"))?;
        let mut lock = match Flock::lock(file, FlockArg::LockExclusiveNonblock) {
            Ok(lock) => lock,
            Err((mut file, nix::errno::Errno::EWOULDBLOCK)) => {
                let mut pid = String::new();
                let _ = file.read_to_string(&mut pid);
                let pid = pid.trim().to_string();
                return Err(LockError::Busy {
                    path,
                    pid: if pid.is_empty() {
                        "unknown".into()
                    } else {
                        pid
                    },
                });
            }
            Err((_, errno)) => return Err(io_err("cannot lock")(io::Error::from(errno))),
        };
        lock.set_len(0).map_err(io_err("cannot truncate"))?;
        lock.seek(SeekFrom::Start(0))
            .map_err(io_err("cannot seek"))?;
        writeln!(lock, "{}", std::process::id()).map_err(io_err("cannot write the pid"))?;
        Ok(StateLock { _lock: lock })
    }
}
