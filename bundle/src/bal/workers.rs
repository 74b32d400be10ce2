//! The BAL solver's worker threads. Each worker computes one share of a sum (the cost, the Jacobian
//! blocks, the reduced camera system); a worker that cannot be started or that panics must fail the
//! solve, because the sum without its share is a wrong answer that looks like a right one.

use std::any::Any;

/// A worker that did not deliver its share.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("BAL worker thread {index} of {threads} {what}")]
pub struct WorkerFailure {
    pub(crate) index: usize,
    pub(crate) threads: usize,
    pub(crate) what: String,
}

/// How many workers, and (in unit tests only) one to make panic on purpose.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Workers {
    pub(crate) threads: usize,
    pub(crate) panic_in: Option<usize>,
}

fn panic_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a non-text panic".to_string()
    }
}

impl Workers {
    /// The calling thread alone.
    pub(crate) fn one() -> Self {
        Workers {
            threads: 1,
            panic_in: None,
        }
    }

    fn poisoned(&self, k: usize) {
        if self.panic_in == Some(k) {
            panic!("injected failure of worker {k}");
        }
    }

    /// `f(0), …, f(threads − 1)`, each on its own scoped thread (inline when `threads` is 1), in
    /// order. Any worker that fails to spawn or panics turns the whole call into an error.
    pub(crate) fn map<T, F>(&self, f: F) -> Result<Vec<T>, WorkerFailure>
    where
        T: Send,
        F: Fn(usize) -> T + Sync,
    {
        let threads = self.threads.max(1);
        if threads == 1 && self.panic_in.is_none() {
            return Ok(vec![f(0)]);
        }
        let f = &f;
        self.run_all(threads, (0..threads).map(|k| move || f(k)))
    }

    /// `f(start, chunk)` over `items` cut into `threads` contiguous chunks, in place.
    pub(crate) fn for_chunks<T, F>(&self, items: &mut [T], f: F) -> Result<(), WorkerFailure>
    where
        T: Send,
        F: Fn(usize, &mut [T]) + Sync,
    {
        let threads = self.threads.max(1);
        if items.is_empty() || (threads == 1 && self.panic_in.is_none()) {
            f(0, items);
            return Ok(());
        }
        let chunk = items.len().div_ceil(threads);
        let f = &f;
        let jobs = items
            .chunks_mut(chunk)
            .enumerate()
            .map(|(k, c)| move || f(k * chunk, c));
        self.run_all(threads, jobs)?;
        Ok(())
    }

    /// Runs each job on a scoped thread and joins them all; the first failure (by index) is the
    /// error. Workers already running when a spawn fails are still joined by the scope.
    fn run_all<'a, T, J>(
        &self,
        threads: usize,
        jobs: impl Iterator<Item = J>,
    ) -> Result<Vec<T>, WorkerFailure>
    where
        T: Send,
        J: FnOnce() -> T + Send + 'a,
    {
        std::thread::scope(|s| {
            let mut handles = Vec::with_capacity(threads);
            for (k, job) in jobs.enumerate() {
                let spawned = std::thread::Builder::new().spawn_scoped(s, move || {
                    self.poisoned(k);
                    job()
                });
                match spawned {
                    Ok(h) => handles.push(h),
                    Err(e) => {
                        return Err(WorkerFailure {
                            index: k,
                            threads,
                            what: format!("could not be started: {e}"),
                        });
                    }
                }
            }
            let mut out = Vec::with_capacity(handles.len());
            let mut failure = None;
            for (k, h) in handles.into_iter().enumerate() {
                match h.join() {
                    Ok(v) => out.push(v),
                    Err(payload) => {
                        failure.get_or_insert(WorkerFailure {
                            index: k,
                            threads,
                            what: format!("panicked: {}", panic_text(payload.as_ref())),
                        });
                    }
                }
            }
            failure.map_or(Ok(out), Err)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_share_arrives_in_order() {
        let w = Workers {
            threads: 3,
            panic_in: None,
        };
        assert_eq!(w.map(|k| k * 10).unwrap(), vec![0, 10, 20]);
        let mut v: Vec<usize> = vec![0; 10];
        w.for_chunks(&mut v, |start, c| {
            for (i, x) in c.iter_mut().enumerate() {
                *x = start + i;
            }
        })
        .unwrap();
        assert_eq!(v, (0..10).collect::<Vec<_>>());
    }

    #[test]
    fn a_panicking_worker_is_an_error_naming_it() {
        let w = Workers {
            threads: 2,
            panic_in: Some(1),
        };
        let e = w.map(|k| k).unwrap_err();
        assert_eq!(e.index, 1);
        assert_eq!(
            e.to_string(),
            "BAL worker thread 1 of 2 panicked: injected failure of worker 1"
        );
        let mut v = vec![0u8; 4];
        assert!(w.for_chunks(&mut v, |_, _| {}).is_err());
    }
}
