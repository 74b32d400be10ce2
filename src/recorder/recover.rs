//! `packmap recover` and the daemon's start-up recovery (recording.md §2.4).
//!
//! A `.part` is streamed through [`salvage`] into `NNNN.mcap.recovering`, which is finished,
//! `sync_all`ed and renamed to `NNNN.mcap`; the directory is fsynced and only then is the `.part`
//! deleted, so at every instant one complete copy of what was durable exists. A `.part` whose `flock`
//! is held belongs to a live writer and is skipped; one whose `.mcap` is already complete (a crash
//! between rename and delete) is deleted only when its messages are, in order, the first messages of
//! that `.mcap`; otherwise both files are kept and the conflict reported.

use std::fs::{self, OpenOptions};
use std::io::{self, BufReader, BufWriter, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use nix::fcntl::{Flock, FlockArg};

use super::fsutil::sync_dir;
use super::salvage::{Salvage, SalvageError, salvage};
use crate::record::sink::write_options;

pub(crate) const PART_SUFFIX: &str = ".mcap.part";
const RECOVERING_SUFFIX: &str = ".mcap.recovering";

#[derive(Debug, thiserror::Error)]
pub(crate) enum RecoverError {
    #[error("{path}: {what}: {source}")]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: io::Error,
    },
    #[error("{path}: unreadable: {source}")]
    Unreadable {
        path: PathBuf,
        #[source]
        source: SalvageError,
    },
    #[error("{path}: not a .mcap.part segment")]
    NotPart { path: PathBuf },
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Outcome {
    Recovered {
        part: PathBuf,
        finished: PathBuf,
        salvage: Salvage,
    },
    /// The `.mcap` was already complete; the leftover `.part` was deleted.
    LeftoverDeleted { part: PathBuf, finished: PathBuf },
    /// Another process (a live daemon) holds the segment's lock.
    Busy { part: PathBuf },
    /// A complete `.mcap` of the same number exists but holds other data: both are kept.
    Conflict {
        part: PathBuf,
        finished: PathBuf,
        /// The first message (0-based, in file order) of the `.part` that the `.mcap` does not have.
        first_difference: u64,
    },
}

pub(crate) fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

impl Outcome {
    /// The report line of §2.4:
    /// `0003.mcap.part → 0003.mcap: 125500 messages kept (raw 31337 blocks, 2913402 bytes), 1 unfinished chunk discarded`.
    pub(crate) fn line(&self) -> String {
        match self {
            Outcome::Recovered {
                part,
                finished,
                salvage: s,
            } => {
                let mut line = format!(
                    "{} → {}: {} messages kept (raw {} blocks, {} bytes)",
                    part.display(),
                    file_name(finished),
                    s.messages,
                    s.raw_blocks,
                    s.raw_bytes
                );
                let plural =
                    |n: u64, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
                if s.unfinished_chunks > 0 {
                    line += &format!(
                        ", {} discarded",
                        plural(s.unfinished_chunks, "unfinished chunk")
                    );
                }
                if s.bad_chunks > 0 {
                    line += &format!(", {} skipped", plural(s.bad_chunks, "bad-CRC chunk"));
                }
                if s.truncated_records > 0 {
                    line += &format!(
                        ", {} discarded",
                        plural(s.truncated_records, "cut-short record")
                    );
                }
                line
            }
            Outcome::LeftoverDeleted { part, finished } => format!(
                "{}: deleted, {} is already complete",
                part.display(),
                file_name(finished)
            ),
            Outcome::Busy { part } => format!(
                "{}: skipped, a running daemon holds its lock",
                part.display()
            ),
            Outcome::Conflict {
                part,
                finished,
                first_difference,
            } => format!(
                "{}: kept, and {} kept: {} is complete but its messages differ from the .part's at \
                 message {first_difference}; compare them before deleting either",
                part.display(),
                file_name(finished),
                file_name(finished)
            ),
        }
    }
}

/// `0003.mcap.part` → `0003.mcap`.
pub(crate) fn finished_name(part: &Path) -> Option<PathBuf> {
    let name = part.file_name()?.to_str()?;
    let stem = name.strip_suffix(PART_SUFFIX)?;
    Some(part.with_file_name(format!("{stem}.mcap")))
}

/// A finished MCAP ends with the magic (checked cheaply; a summary follows a footer).
fn is_complete_mcap(path: &Path) -> bool {
    let Ok(mut file) = crate::input::open_regular(path) else {
        return false;
    };
    let Ok(len) = file.seek(SeekFrom::End(0)) else {
        return false;
    };
    if len < 16 {
        return false;
    }
    let mut head = [0u8; 8];
    let mut tail = [0u8; 8];
    file.seek(SeekFrom::Start(0)).is_ok()
        && file.read_exact(&mut head).is_ok()
        && file.seek(SeekFrom::End(-8)).is_ok()
        && file.read_exact(&mut tail).is_ok()
        && head == mcap::MAGIC
        && tail == mcap::MAGIC
}

/// The first message of `part` (read up to its cut, as recovery would keep it) that is not the
/// message at the same place in `finished` (same channel, sequence, log time and bytes); `None` when
/// every kept message of the `.part` is, in order, in the `.mcap`, so deleting the `.part` loses
/// nothing.
fn first_message_not_in(part: &Path, finished: &Path) -> io::Result<Option<u64>> {
    let (a, b) = (crate::input::read(part)?, crate::input::read(finished)?);
    if !a.starts_with(mcap::MAGIC) {
        // Not an MCAP file at all: its bytes are not in the .mcap, so it is kept.
        return Ok(Some(0));
    }
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let Ok(mut done) = mcap::MessageStream::new_with_options(&b, options) else {
        return Ok(Some(0));
    };
    let Ok(left) = mcap::MessageStream::new_with_options(&a, options) else {
        return Ok(Some(0));
    };
    for (k, m) in left.enumerate() {
        let Ok(m) = m else { break };
        let same = match done.next() {
            Some(Ok(d)) => {
                d.channel.topic == m.channel.topic
                    && d.sequence == m.sequence
                    && d.log_time == m.log_time
                    && d.data == m.data
            }
            _ => false,
        };
        if !same {
            return Ok(Some(k as u64));
        }
    }
    Ok(None)
}

/// Recover one `.part` file and record it in its session's `session.json` (§2.4): what both
/// `packmap recover` and the daemon's start-up do. The second value is the `session.json` failure, if
/// any: the segment itself is recovered either way.
pub(crate) fn recover_segment(part: &Path) -> Result<(Outcome, Option<String>), RecoverError> {
    let outcome = recover_part(part)?;
    let mut session_error = None;
    if let Outcome::Recovered {
        finished, salvage, ..
    } = &outcome
        && let (Some(dir), Some(name)) = (finished.parent(), finished.file_name())
        && let Err(e) =
            super::session::mark_recovered(dir, &name.to_string_lossy(), salvage.messages)
    {
        session_error = Some(format!("{}: session.json not updated: {e}", dir.display()));
    }
    Ok((outcome, session_error))
}

/// Recover one `.part` file.
pub(crate) fn recover_part(part: &Path) -> Result<Outcome, RecoverError> {
    let io_err = |what: &'static str| {
        move |source| RecoverError::Io {
            path: part.to_path_buf(),
            what,
            source,
        }
    };
    let finished = finished_name(part).ok_or_else(|| RecoverError::NotPart {
        path: part.to_path_buf(),
    })?;
    let dir = part.parent().unwrap_or(Path::new(".")).to_path_buf();
    let file = crate::input::open_regular(part).map_err(io_err("cannot open"))?;
    let file = match Flock::lock(file, FlockArg::LockExclusiveNonblock) {
        Ok(locked) => locked,
        Err((_, nix::errno::Errno::EWOULDBLOCK)) => {
            return Ok(Outcome::Busy {
                part: part.to_path_buf(),
            });
        }
        Err((_, errno)) => return Err(io_err("cannot lock")(io::Error::from(errno))),
    };
    if is_complete_mcap(&finished) {
        if let Some(first_difference) = first_message_not_in(part, &finished)
            .map_err(io_err("cannot compare with the .mcap"))?
        {
            return Ok(Outcome::Conflict {
                part: part.to_path_buf(),
                finished,
                first_difference,
            });
        }
        fs::remove_file(part).map_err(io_err("cannot delete"))?;
        sync_dir(&dir).map_err(io_err("cannot fsync the directory"))?;
        return Ok(Outcome::LeftoverDeleted {
            part: part.to_path_buf(),
            finished,
        });
    }
    let len = file.metadata().map_err(io_err("cannot stat"))?.len();
    let stem = file_name(&finished);
    let stem = stem.strip_suffix(".mcap").unwrap_or(&stem).to_string();
    let recovering = dir.join(format!("{stem}{RECOVERING_SUFFIX}"));
    let out = OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&recovering)
        .map_err(io_err("cannot create the .recovering file"))?;
    let sync = out.try_clone().map_err(io_err("cannot clone a handle"))?;
    let mut writer = write_options(true)
        .create(BufWriter::with_capacity(64 * 1024, out))
        .map_err(|e| RecoverError::Io {
            path: recovering.clone(),
            what: "cannot start the recovered file",
            source: io::Error::other(e),
        })?;
    let result = salvage(BufReader::new(&*file), len, &mut writer);
    let salvage = match result {
        Ok(s) => s,
        Err(source) => {
            // Leave the .part untouched; drop the half-made copy.
            drop(writer);
            let _ = fs::remove_file(&recovering);
            return Err(RecoverError::Unreadable {
                path: part.to_path_buf(),
                source,
            });
        }
    };
    writer.finish().map_err(|e| RecoverError::Io {
        path: recovering.clone(),
        what: "cannot finish the recovered file",
        source: io::Error::other(e),
    })?;
    drop(writer);
    sync.sync_all()
        .map_err(io_err("cannot fsync the recovered file"))?;
    fs::rename(&recovering, &finished).map_err(io_err("cannot rename the recovered file"))?;
    sync_dir(&dir).map_err(io_err("cannot fsync the directory"))?;
    fs::remove_file(part).map_err(io_err("cannot delete"))?;
    sync_dir(&dir).map_err(io_err("cannot fsync the directory"))?;
    Ok(Outcome::Recovered {
        part: part.to_path_buf(),
        finished,
        salvage,
    })
}

/// Every `.mcap.part` under `path` (a file, or a directory searched recursively), sorted.
pub(crate) fn find_parts(path: &Path) -> io::Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    if path.is_dir() {
        let mut stack = vec![path.to_path_buf()];
        while let Some(dir) = stack.pop() {
            for entry in fs::read_dir(&dir)? {
                let entry = entry?;
                let p = entry.path();
                if entry.file_type()?.is_dir() {
                    stack.push(p);
                } else if file_name(&p).ends_with(PART_SUFFIX) {
                    found.push(p);
                }
            }
        }
    } else if path.exists() {
        found.push(path.to_path_buf());
    } else {
        // The caller names the path; the error says only what is wrong with it.
        return Err(io::Error::new(
            io::ErrorKind::NotFound,
            "no such file or directory",
        ));
    }
    found.sort();
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A finished MCAP with one raw channel and these payloads (sequence and log time = index).
    fn segment(payloads: &[&[u8]]) -> Vec<u8> {
        let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
        let ch = w
            .add_channel(
                0,
                "/novatel/raw",
                "application/octet-stream",
                &BTreeMap::new(),
            )
            .unwrap();
        for (i, p) in payloads.iter().enumerate() {
            let header = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: i as u32,
                log_time: i as u64,
                publish_time: i as u64,
            };
            w.write_to_known_channel(&header, p).unwrap();
        }
        w.finish().unwrap();
        w.into_inner().into_inner()
    }

    #[test]
    fn a_leftover_part_is_deleted_only_when_the_mcap_holds_its_messages() {
        let dir = tempfile::tempdir().unwrap();
        let mcap_path = dir.path().join("0001.mcap");
        let part = dir.path().join("0001.mcap.part");
        let full = segment(&[b"one", b"two", b"three"]);
        std::fs::write(&mcap_path, &full).unwrap();
        // Different data under the same number: both kept, the first differing message named.
        let other = segment(&[b"one", b"TWO"]);
        std::fs::write(&part, &other).unwrap();
        let outcome = recover_part(&part).unwrap();
        assert_eq!(
            outcome,
            Outcome::Conflict {
                part: part.clone(),
                finished: mcap_path.clone(),
                first_difference: 1
            }
        );
        assert!(outcome.line().contains("kept"), "{}", outcome.line());
        assert_eq!(std::fs::read(&part).unwrap(), other);
        assert_eq!(std::fs::read(&mcap_path).unwrap(), full);
        // Bytes that are no MCAP at all are kept too.
        std::fs::write(&part, b"not an mcap").unwrap();
        assert!(matches!(
            recover_part(&part).unwrap(),
            Outcome::Conflict { .. }
        ));
        // The crash between rename and delete: the .part is the .mcap's first messages, cut short.
        let same = segment(&[b"one", b"two", b"three"]);
        std::fs::write(&part, &same[..same.len() - 40]).unwrap();
        assert!(matches!(
            recover_part(&part).unwrap(),
            Outcome::LeftoverDeleted { .. }
        ));
        assert!(!part.exists());
        assert_eq!(std::fs::read(&mcap_path).unwrap(), full);
    }
}
