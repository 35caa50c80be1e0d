//! [`Workers`]: runs one task per environment on the calling thread and `threads - 1` pool
//! threads, each taking the next task from a shared counter. The calling thread works instead
//! of waiting (one thread fewer to wake per step), and a thread the OS is slow to schedule
//! leaves its share to the others.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The threads of a vectorised environment.
pub struct Workers {
    pool: Option<rayon::ThreadPool>,
    threads: usize,
}

impl Workers {
    /// `threads` in all, the calling thread included.
    pub fn new(threads: usize) -> Result<Self, String> {
        let threads = threads.max(1);
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads - 1)
                    .build()
                    .map_err(|e| format!("threads: {e}"))?,
            )
        } else {
            None
        };
        Ok(Self { pool, threads })
    }

    /// `f` of every task, in task order.
    pub fn run<T: Send, R: Send>(&self, tasks: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
        let n = tasks.len();
        let Some(pool) = self.pool.as_ref().filter(|_| n > 1) else {
            return tasks.into_iter().map(f).collect();
        };
        let slots: Vec<Mutex<Option<T>>> = tasks.into_iter().map(|t| Mutex::new(Some(t))).collect();
        let out: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
        let next = AtomicUsize::new(0);
        let drain = || {
            loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let task = slots[i]
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .take()
                    .expect("each task is taken once");
                let r = f(task);
                *out[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            }
        };
        pool.in_place_scope(|s| {
            for _ in 1..self.threads.min(n) {
                s.spawn(|_| drain());
            }
            drain();
        });
        out.into_iter()
            .map(|m| {
                m.into_inner()
                    .unwrap_or_else(|e| e.into_inner())
                    .expect("every task ran")
            })
            .collect()
    }
}
