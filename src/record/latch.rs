//! The fail-latch under the segment's `BufWriter` (recording.md §2.2).
//!
//! After the first I/O error every write, seek and flush fails without touching the file. The
//! `mcap::Writer` finishes itself on `Drop`; without the latch that `finish()` could append a summary
//! after a torn chunk, or seek and overwrite a placeholder, and corrupt a segment that was intact up to
//! its last flush. With it the file stays exactly as it was when the first error happened.

use std::io::{self, Seek, SeekFrom, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The first error: its kind, raw OS code (ENOSPC, EDQUOT …) and text.
pub(crate) type FirstError = (io::ErrorKind, Option<i32>, String);

/// Shared view of a latch, so the writer thread can ask whether (and why) it tripped after the
/// `mcap::Writer` that owns the latch has reported an opaque error.
#[derive(Debug, Clone, Default)]
pub(crate) struct LatchState {
    tripped: Arc<AtomicBool>,
    kind: Arc<std::sync::Mutex<Option<FirstError>>>,
}

impl LatchState {
    pub(crate) fn tripped(&self) -> bool {
        self.tripped.load(Ordering::Acquire)
    }

    pub(crate) fn first_error(&self) -> Option<FirstError> {
        self.kind.lock().ok().and_then(|k| k.clone())
    }

    /// True when the first error was "no space" or "quota exceeded" (§2.5).
    pub(crate) fn disk_full(&self) -> bool {
        self.first_error().is_some_and(|(kind, code, _)| {
            kind == io::ErrorKind::StorageFull
                || code == Some(nix::libc::ENOSPC)
                || code == Some(nix::libc::EDQUOT)
        })
    }

    fn trip(&self, err: &io::Error) {
        if let Ok(mut slot) = self.kind.lock() {
            if slot.is_none() {
                *slot = Some((err.kind(), err.raw_os_error(), err.to_string()));
            }
        }
        self.tripped.store(true, Ordering::Release);
    }
}

/// Write + Seek wrapper that fails permanently after the first error.
#[derive(Debug)]
pub struct FailLatch<W> {
    inner: W,
    state: LatchState,
}

impl<W> FailLatch<W> {
    pub(crate) fn new(inner: W) -> Self {
        FailLatch {
            inner,
            state: LatchState::default(),
        }
    }

    /// The wrapped writer, as the latch left it.
    pub fn into_inner(self) -> W {
        self.inner
    }

    pub(crate) fn state(&self) -> LatchState {
        self.state.clone()
    }

    fn check(&self) -> io::Result<()> {
        if self.state.tripped() {
            return Err(io::Error::other(
                "segment abandoned after an earlier write error (fail-latch)",
            ));
        }
        Ok(())
    }

    fn guard<T>(&self, result: io::Result<T>) -> io::Result<T> {
        if let Err(err) = &result {
            if err.kind() != io::ErrorKind::Interrupted {
                self.state.trip(err);
            }
        }
        result
    }
}

impl<W: Write> Write for FailLatch<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.check()?;
        let r = self.inner.write(buf);
        self.guard(r)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.check()?;
        let r = self.inner.flush();
        self.guard(r)
    }
}

impl<W: Seek> Seek for FailLatch<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.check()?;
        let r = self.inner.seek(pos);
        self.guard(r)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A file stand-in that fails with ENOSPC once `limit` bytes have been written (`writer_enospc`).
    pub(crate) struct FullAfter<W> {
        pub(crate) inner: W,
        pub(crate) limit: u64,
        pub(crate) written: u64,
    }

    impl<W: Write> Write for FullAfter<W> {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.written + buf.len() as u64 > self.limit {
                return Err(io::Error::from_raw_os_error(nix::libc::ENOSPC));
            }
            let n = self.inner.write(buf)?;
            self.written += n as u64;
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            self.inner.flush()
        }
    }

    impl<W: Seek> Seek for FullAfter<W> {
        fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
            self.inner.seek(pos)
        }
    }

    #[test]
    fn after_the_first_error_nothing_reaches_the_file() {
        let full = FullAfter {
            inner: io::Cursor::new(Vec::new()),
            limit: 10,
            written: 0,
        };
        let mut latch = FailLatch::new(full);
        let state = latch.state();
        latch.write_all(b"0123456789").unwrap();
        assert!(latch.write_all(b"x").is_err());
        assert!(state.tripped() && state.disk_full());
        // Seeks and later writes are refused too, so the content stays as it was.
        assert!(latch.seek(SeekFrom::Start(0)).is_err());
        assert!(latch.write(b"y").is_err());
        assert_eq!(latch.inner.inner.get_ref(), b"0123456789");
    }
}
