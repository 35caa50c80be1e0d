//! [`Workers`]: the threads of a vectorised environment.
//!
//! A step runs one task per environment on the calling thread and `threads - 1` helper threads.
//! Each thread first takes the environments it took at the last step (thread `j` those with
//! index `j`, `j + threads`, ...), so that a world's maps stay in the caches of the core that
//! stepped it, then the others' it finds not yet started, last first: a thread the OS is slow to
//! schedule leaves its share to the others. It takes its own in alternate directions from one
//! step to the next (and steals from the other end): a core's share of 16 worlds is several
//! times its L2, and swept in the same order every step, each world would find its lines
//! evicted by the others since its last step (a least-recently-used cache keeps nothing of a
//! cyclic sweep larger than itself); swept back and forth, the worlds a thread stepped last
//! are the first it steps next, while their lines are still there (against every thread taking
//! its own forward, then the others' forward: 1.25-1.38x the vectorised env's rate at 1000 x
//! 1000, 1.04-1.17x at 200 x 200, alternated builds, docs/PERFORMANCE.md). The calling thread
//! works instead of waiting (one thread fewer to wake per step), and the helpers spin between
//! steps ([`SpinPool`]).
//!
//! The worlds of a reset are built all at once on a second pool of `threads` threads
//! ("builders", [`Workers::run_building`]), where a world's initial map and return field are
//! themselves split over the builders left idle (rayon's nested parallelism, which a task on
//! the calling thread would send to rayon's global pool). The worlds built ahead of the
//! missions that will fly them ([`Workers::defer`], see `env.rs`) are built by the helpers
//! between steps instead, each on one thread, or by the step that needs one first: threads of
//! their own would be runnable beside the stepping threads, and a stepping thread preempted in
//! the middle of a world kept the others spinning at the step's end.
//!
//! Which thread runs a task changes no result: the tasks share nothing, and the only work split
//! inside one is split where the result does not depend on the split.

use crate::spin_pool::SpinPool;
use rayon::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};

/// The threads of a vectorised environment.
pub struct Workers {
    /// `threads - 1` helpers of the calling thread (none for one thread).
    helpers: Option<SpinPool>,
    /// `threads` threads for the calls that build worlds (none for one thread).
    builders: Option<rayon::ThreadPool>,
    threads: usize,
    /// Calls of [`Self::run`] so far: odd calls take each thread's tasks in reverse.
    runs: AtomicU64,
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
            runs: AtomicU64::new(0),
        })
    }

    /// `f` of every task, in task order (results), each environment on the thread that ran it
    /// last, every other call in the reverse order (see the module docs).
    pub fn run<T: Send, R: Send>(&self, tasks: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
        let n = tasks.len();
        let back = self.runs.fetch_add(1, Ordering::Relaxed) % 2 == 1;
        let Some(pool) = self.helpers.as_ref().filter(|_| n > 1) else {
            if !back {
                return tasks.into_iter().map(f).collect();
            }
            let mut out: Vec<R> = tasks.into_iter().rev().map(f).collect();
            out.reverse();
            return out;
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
            let own = (j..n).step_by(threads);
            if back {
                own.rev().for_each(run_one);
                (0..n).for_each(run_one);
            } else {
                own.for_each(run_one);
                (0..n).rev().for_each(run_one);
            }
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

    /// `f`, to be run on one thread by the first helper free between steps, or by the first
    /// caller of [`Deferred::wait`] if no helper has started it (with one thread, always the
    /// latter): for worlds built ahead of the step that needs them. Work inside `f` that
    /// rayon would split stays on its thread ([`swarmsearch::maps::on_this_thread`]).
    pub fn defer<R: Send + 'static>(&self, f: impl FnOnce() -> R + Send + 'static) -> Deferred<R> {
        let work = Arc::new(Work {
            job: Mutex::new(Some(Box::new(f))),
            out: Mutex::new(None),
            ready: Condvar::new(),
        });
        if let Some(pool) = &self.helpers {
            // A weak handle: work dropped unstarted (its environment reset) is not run.
            let weak = Arc::downgrade(&work);
            pool.idle(Box::new(move || {
                if let Some(work) = weak.upgrade() {
                    work.run();
                }
            }));
        }
        Deferred(work)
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

/// Work from [`Workers::defer`].
pub struct Deferred<R>(Arc<Work<R>>);

type Once<R> = Box<dyn FnOnce() -> R + Send>;

struct Work<R> {
    /// The work, until a thread takes it.
    job: Mutex<Option<Once<R>>>,
    /// Its outcome, once done (`Err`: it panicked).
    out: Mutex<Option<std::thread::Result<R>>>,
    ready: Condvar,
}

impl<R> Work<R> {
    /// Do the work here unless a thread has taken it.
    fn run(&self) {
        let job = self.job.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(f) = job {
            let r = catch_unwind(AssertUnwindSafe(|| swarmsearch::maps::on_this_thread(f)));
            *self.out.lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            self.ready.notify_all();
        }
    }
}

impl<R> Deferred<R> {
    /// The outcome: the work is done here if no thread has started it, else waited for.
    /// `Err` when it panicked.
    pub fn wait(self) -> std::thread::Result<R> {
        self.0.run();
        let mut out = self.0.out.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if let Some(r) = out.take() {
                return r;
            }
            out = self.0.ready.wait(out).unwrap_or_else(|e| e.into_inner());
        }
    }
}
