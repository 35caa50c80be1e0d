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
//! Between steps a helper also runs the pool's *idle jobs* ([`SpinPool::idle`]: the worlds a
//! vectorised env builds ahead), one at a time, instead of spinning. A step never waits for a
//! helper busy with one: the caller closes the step when its own share is done, and a helper
//! that had not joined by then skips it (the caller steals every task a helper has not
//! started). So the process keeps one runnable thread a core: worlds built on threads of their
//! own beside the stepping threads had the OS preempt a stepping thread in the middle of a
//! world, while the other spun at the step's end waiting for it.
//!
//! The job a step hands the helpers borrows the caller's stack; [`SpinPool::broadcast`] does
//! not return before every helper that joined the step has finished it (or panicked: the panic
//! is carried to the caller), and a helper joins only while the step is open, which is what
//! makes lending it sound.

use std::collections::VecDeque;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a helper spins for the next step before it sleeps.
pub const SPIN: Duration = Duration::from_millis(1);

/// A job: called once on each helper with the helper's index (1, 2, ...).
type Job = dyn Fn(usize) + Sync;

/// Work a helper runs between steps.
pub type IdleJob = Box<dyn FnOnce() + Send>;

/// The step gate's bit that closes it; the bits below count the helpers that joined, the 32
/// above are the step's generation (its low 32 bits).
const CLOSED: u64 = 1 << 31;
const JOINED: u64 = CLOSED - 1;

struct Shared {
    /// The step counter: a helper runs the job when it moves.
    generation: AtomicU64,
    /// The current job, valid while a step is in progress (see the module docs).
    job: Mutex<Option<&'static Job>>,
    /// The current step's gate: its generation, whether it is closed, how many helpers joined.
    gate: AtomicU64,
    /// Helpers that have finished the current step's job.
    done: AtomicUsize,
    /// Jobs for helpers between steps, and their number (read without the lock).
    idle: Mutex<VecDeque<IdleJob>>,
    queued: AtomicUsize,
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
            gate: AtomicU64::new(CLOSED),
            done: AtomicUsize::new(0),
            idle: Mutex::new(VecDeque::new()),
            queued: AtomicUsize::new(0),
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

    /// Run `job(0)` on the calling thread and `job(i)` on each helper `i` that joins before the
    /// caller's own share is done, returning when all that joined have finished. A job must
    /// therefore be correct whichever helpers run it (the workers' tasks are taken by whoever
    /// comes first).
    pub fn broadcast<'a>(&self, job: &'a (dyn Fn(usize) + Sync + 'a)) {
        let s = &*self.shared;
        // SAFETY: the reference is only used by helpers that joined the step below, between
        // joining and their increment of `done`; no helper joins after the gate is closed, and
        // this function waits for every joined helper's increment (panics included) before it
        // returns and the borrow ends.
        let lent: &'static Job =
            unsafe { std::mem::transmute::<&'a (dyn Fn(usize) + Sync + 'a), &'static Job>(job) };
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(lent);
        s.done.store(0, Ordering::Relaxed);
        {
            let _g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            let g = s.generation.load(Ordering::Relaxed).wrapping_add(1);
            s.gate.store((g & 0xffff_ffff) << 32, Ordering::Release);
            s.generation.store(g, Ordering::Release);
        }
        if s.asleep.load(Ordering::Acquire) > 0 {
            s.wake.notify_all();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| job(0)));
        let joined = (s.gate.fetch_or(CLOSED, Ordering::AcqRel) & JOINED) as usize;
        while s.done.load(Ordering::Acquire) < joined {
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

    /// Queue `job` for the first helper free between steps. A panic in it is caught and
    /// dropped: the job reports its own outcome (the worlds built ahead send theirs).
    pub fn idle(&self, job: IdleJob) {
        let s = &*self.shared;
        let _g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
        s.idle
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push_back(job);
        s.queued.fetch_add(1, Ordering::AcqRel);
        if s.asleep.load(Ordering::Acquire) > 0 {
            s.wake.notify_all();
        }
    }
}

/// Join step `g` if it is still open.
fn join(s: &Shared, g: u64) -> bool {
    let mut v = s.gate.load(Ordering::Acquire);
    loop {
        if v >> 32 != g & 0xffff_ffff || v & CLOSED != 0 {
            return false;
        }
        match s
            .gate
            .compare_exchange_weak(v, v + 1, Ordering::AcqRel, Ordering::Acquire)
        {
            Ok(_) => return true,
            Err(now) => v = now,
        }
    }
}

/// The next idle job, if any.
fn next_idle(s: &Shared) -> Option<IdleJob> {
    if s.queued.load(Ordering::Acquire) == 0 {
        return None;
    }
    let job = s.idle.lock().unwrap_or_else(|e| e.into_inner()).pop_front();
    if job.is_some() {
        s.queued.fetch_sub(1, Ordering::AcqRel);
    }
    job
}

fn helper(s: &Shared, index: usize) {
    let mut seen = 0u64;
    loop {
        let mut since = Instant::now();
        let mut spins = 0u32;
        loop {
            if s.shutdown.load(Ordering::Acquire) {
                return;
            }
            let g = s.generation.load(Ordering::Acquire);
            if g != seen {
                seen = g;
                if join(s, g) {
                    break;
                }
                continue;
            }
            if let Some(job) = next_idle(s) {
                let _ = catch_unwind(AssertUnwindSafe(job));
                since = Instant::now();
                spins = 0;
                continue;
            }
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) && since.elapsed() > SPIN {
                let mut g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
                s.asleep.fetch_add(1, Ordering::AcqRel);
                while s.generation.load(Ordering::Acquire) == seen
                    && s.queued.load(Ordering::Acquire) == 0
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
