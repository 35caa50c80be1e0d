//! [`SpinPool`]: helper threads that stay awake between a vectorised environment's steps.
//!
//! A step of 16 small worlds takes a few hundred microseconds, and between two steps the policy
//! has its turn in Python. A helper that sleeps in that gap (rayon's threads do, on a condition
//! variable) is woken for the next step only after about 140 us on this project's 2-core
//! virtual machine (measured: the caller had done half the step alone by then), so each helper
//! spins on the step counter for up to [`SPIN`] before it sleeps: the policy's turn of a
//! random or small policy is well inside that, and a long one costs each helper one sleep and
//! one wake a step, as before.
//!
//! The job a step hands the helpers borrows the caller's stack; [`SpinPool::broadcast`] does
//! not return before every helper has finished it (or panicked: the panic is carried to the
//! caller), which is what makes lending it sound.

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a helper spins for the next step before it sleeps.
pub const SPIN: Duration = Duration::from_millis(1);

/// A job: called once on each helper with the helper's index (1, 2, ...).
type Job = dyn Fn(usize) + Sync;

struct Shared {
    /// The step counter: a helper runs the job when it moves.
    generation: AtomicU64,
    /// The current job, valid while a step is in progress (see the module docs).
    job: Mutex<Option<&'static Job>>,
    /// Helpers that have finished the current step's job.
    done: AtomicUsize,
    /// Helpers asleep on `wake`.
    asleep: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
    shutdown: AtomicBool,
    /// The first panic of a helper in the current step.
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
}

/// `helpers` threads that run a job beside the calling thread.
pub struct SpinPool {
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
}

impl SpinPool {
    /// Start `helpers` threads.
    pub fn new(helpers: usize) -> Result<Self, String> {
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            done: AtomicUsize::new(0),
            asleep: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
            shutdown: AtomicBool::new(false),
            panic: Mutex::new(None),
        });
        let threads = (1..=helpers)
            .map(|index| {
                let shared = shared.clone();
                std::thread::Builder::new()
                    .name(format!("swarmsearch-step-{index}"))
                    .spawn(move || helper(&shared, index))
                    .map_err(|e| format!("threads: {e}"))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { shared, threads })
    }

    /// Run `job(0)` on the calling thread and `job(i)` on helper `i`, returning when all have.
    pub fn broadcast<'a>(&self, job: &'a (dyn Fn(usize) + Sync + 'a)) {
        let s = &*self.shared;
        // SAFETY: the reference is only used by helpers between the generation's increment
        // below and their increment of `done`, and this function waits for every helper's
        // increment (panics included) before it returns and the borrow ends.
        let lent: &'static Job =
            unsafe { std::mem::transmute::<&'a (dyn Fn(usize) + Sync + 'a), &'static Job>(job) };
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(lent);
        s.done.store(0, Ordering::Relaxed);
        {
            let _g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.generation.fetch_add(1, Ordering::AcqRel);
        }
        if s.asleep.load(Ordering::Acquire) > 0 {
            s.wake.notify_all();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| job(0)));
        let helpers = self.threads.len();
        while s.done.load(Ordering::Acquire) < helpers {
            std::hint::spin_loop();
        }
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
        if let Err(p) = mine {
            resume_unwind(p);
        }
        if let Some(p) = s.panic.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(p);
        }
    }
}

fn helper(s: &Shared, index: usize) {
    let mut seen = 0u64;
    loop {
        let since = Instant::now();
        let mut spins = 0u32;
        loop {
            if s.shutdown.load(Ordering::Acquire) {
                return;
            }
            let g = s.generation.load(Ordering::Acquire);
            if g != seen {
                seen = g;
                break;
            }
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) && since.elapsed() > SPIN {
                let mut g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
                s.asleep.fetch_add(1, Ordering::AcqRel);
                while s.generation.load(Ordering::Acquire) == seen
                    && !s.shutdown.load(Ordering::Acquire)
                {
                    g = s.wake.wait(g).unwrap_or_else(|e| e.into_inner());
                }
                s.asleep.fetch_sub(1, Ordering::AcqRel);
                drop(g);
                continue;
            }
            std::hint::spin_loop();
        }
        let job = *s.job.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(job) = job
            && let Err(p) = catch_unwind(AssertUnwindSafe(|| job(index)))
        {
            s.panic
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert(p);
        }
        s.done.fetch_add(1, Ordering::AcqRel);
    }
}

impl Drop for SpinPool {
    fn drop(&mut self) {
        {
            let _g = self.shared.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.shared.shutdown.store(true, Ordering::Release);
        }
        self.shared.wake.notify_all();
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}
