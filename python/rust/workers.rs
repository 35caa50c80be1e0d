//! [`Workers`]: the threads of a vectorised environment.
//!
//! A step runs one task per environment on the calling thread and `threads - 1` helper threads.
//! Each thread first takes the environments it took at the last step (thread `j` those with
//! index `j`, `j + threads`, ...), so that a world's maps stay in the caches of the core that
//! stepped it, then the others' it finds not yet started, last first: a thread the OS is slow to
//! schedule leaves its share to the others. The calling thread works instead of waiting (one
//! thread fewer to wake per step), and the helpers spin between steps ([`SpinPool`]).
//!
//! Worlds are built on a second pool of `threads` threads ("builders"): those of a reset, all
//! at once ([`Workers::run_building`]), and the worlds built ahead of the missions that will fly
//! them ([`Workers::spawn`], see `env.rs`). There a world's initial map and return field are
//! themselves split over the builders left idle (rayon's nested parallelism, which a task on
//! the calling thread would send to rayon's global pool).
//!
//! Which thread runs a task changes no result: the tasks share nothing, and the only work split
//! inside one is split where the result does not depend on the split.

use crate::spin_pool::SpinPool;
use rayon::prelude::*;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// The threads of a vectorised environment.
pub struct Workers {
    /// `threads - 1` helpers of the calling thread (none for one thread).
    helpers: Option<SpinPool>,
    /// `threads` threads for the calls that build worlds (none for one thread).
    builders: Option<rayon::ThreadPool>,
    threads: usize,
}

impl Workers {
    /// `threads` in all, the calling thread included.
    pub fn new(threads: usize) -> Result<Self, String> {
        let threads = threads.max(1);
        let pool = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .thread_name(|i| format!("swarmsearch-build-{i}"))
                .build()
                .map_err(|e| format!("threads: {e}"))
        };
        let (helpers, builders) = if threads > 1 {
            (Some(SpinPool::new(threads - 1)?), Some(pool(threads)?))
        } else {
            (None, None)
        };
        Ok(Self {
            helpers,
            builders,
            threads,
        })
    }

    /// `f` of every task, in task order, each environment on the thread that ran it last.
    pub fn run<T: Send, R: Send>(&self, tasks: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
        let n = tasks.len();
        let Some(pool) = self.helpers.as_ref().filter(|_| n > 1) else {
            return tasks.into_iter().map(f).collect();
        };
        let threads = self.threads.min(n);
        let slots: Vec<Mutex<Option<T>>> = tasks.into_iter().map(|t| Mutex::new(Some(t))).collect();
        let out: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
        let started: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
        let run_one = |i: usize| {
            if started[i].swap(true, Ordering::AcqRel) {
                return;
            }
            let task = slots[i]
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .take()
                .expect("each task is taken once");
            let r = f(task);
            *out[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
        };
        let drain = |j: usize| {
            (j..n).step_by(threads).for_each(run_one);
            (0..n).rev().for_each(run_one);
        };
        pool.broadcast(&|j| {
            if j < threads {
                drain(j);
            }
        });
        out.into_iter()
            .map(|m| {
                m.into_inner()
                    .unwrap_or_else(|e| e.into_inner())
                    .expect("every task ran")
            })
            .collect()
    }

    /// Run `f` on the builders' pool, returning at once (at once on this thread, for one
    /// thread): for worlds built ahead of the step that needs them.
    pub fn spawn(&self, f: impl FnOnce() + Send + 'static) {
        match &self.builders {
            Some(pool) => pool.spawn(f),
            None => f(),
        }
    }

    /// [`Self::run`] for calls that build worlds: every task on the builders' pool, the work
    /// inside a task free to spread over the threads the other tasks leave idle.
    pub fn run_building<T: Send, R: Send>(
        &self,
        tasks: Vec<T>,
        f: impl Fn(T) -> R + Sync + Send,
    ) -> Vec<R> {
        match &self.builders {
            Some(pool) => pool.install(|| tasks.into_par_iter().with_max_len(1).map(f).collect()),
            None => tasks.into_iter().map(f).collect(),
        }
    }
}
