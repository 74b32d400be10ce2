//! Opening and closing a segment file (recording.md §2.4).
//!
//! Open: create `NNNN.mcap.part` with `O_EXCL` (never overwrite anything), fsync the directory, hold
//! a `flock` on it (so `packmap recover` leaves a live segment alone). Close: `finish()`,
//! `sync_all()`, rename to `.mcap`, fsync the directory. So "no `.part`" means clean.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nix::fcntl::{Flock, FlockArg};

use super::fsutil::sync_dir;
use crate::record::sink::{McapSink, RawChannelInfo, SinkError};

#[derive(Debug, thiserror::Error)]
pub(crate) enum SegmentError {
    #[error("{path}: {what}: {source}")]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: io::Error,
    },
    #[error(transparent)]
    Sink(#[from] SinkError),
}

pub(crate) fn part_name(number: u32) -> String {
    format!("{number:04}.mcap.part")
}

pub(crate) fn finished_name(number: u32) -> String {
    format!("{number:04}.mcap")
}

pub(crate) struct Segment {
    pub(crate) number: u32,
    pub(crate) part_path: PathBuf,
    pub(crate) sink: McapSink<File>,
    pub(crate) opened: Instant,
    /// Held for the segment's life; released when the segment is closed or abandoned.
    _lock: Flock<File>,
}

impl Segment {
    pub(crate) fn open(
        dir: &Path,
        number: u32,
        zstd: bool,
        raw: &RawChannelInfo,
        metadata: &[(String, BTreeMap<String, String>)],
    ) -> Result<Segment, SegmentError> {
        let part_path = dir.join(part_name(number));
        let io_err = |what: &'static str| {
            let path = part_path.clone();
            move |source| SegmentError::Io { path, what, source }
        };
        let file = OpenOptions::new()
            .write(true)
            .read(true)
            .create_new(true)
            .open(&part_path)
            .map_err(io_err("cannot create (O_EXCL)"))?;
        sync_dir(dir).map_err(io_err("cannot fsync the session directory"))?;
        let lock_handle = file
            .try_clone()
            .map_err(io_err("cannot clone the handle"))?;
        let lock = Flock::lock(lock_handle, FlockArg::LockExclusiveNonblock)
            .map_err(|(_, errno)| io_err("cannot lock")(io::Error::from(errno)))?;
        let sync = file
            .try_clone()
            .map_err(io_err("cannot clone the handle"))?;
        let name = part_path.display().to_string();
        let mut sink = McapSink::open(&name, file, Some(sync), zstd, raw)?;
        for (name, values) in metadata {
            sink.write_metadata(name, values)?;
        }
        Ok(Segment {
            number,
            part_path,
            sink,
            opened: Instant::now(),
            _lock: lock,
        })
    }

    pub(crate) fn part_file_name(&self) -> String {
        part_name(self.number)
    }

    /// Finish, `sync_all`, rename, fsync the directory. Returns the finished path.
    pub(crate) fn close(self) -> Result<PathBuf, SegmentError> {
        let dir = self
            .part_path
            .parent()
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let finished = dir.join(finished_name(self.number));
        let part = self.part_path.clone();
        let io_err = |what: &'static str| {
            let path = part.clone();
            move |source| SegmentError::Io { path, what, source }
        };
        let sync = self.sink.finish()?;
        if let Some(sync) = sync {
            sync.sync_all().map_err(io_err("cannot fsync"))?;
        }
        fs::rename(&part, &finished).map_err(io_err("cannot rename to .mcap"))?;
        sync_dir(&dir).map_err(io_err("cannot fsync the session directory"))?;
        Ok(finished)
    }
}
