//! How a set of independent tasks is run: on the calling thread, or on a
//! persistent team of workers that the caller joins.
//!
//! A step of a mid-sized scene is tens of microseconds, and it makes several
//! parallel calls. Waking sleeping threads for each call (a futex round trip
//! per worker) and joining them costs as much as the split saves, so the team's
//! workers spin briefly on a shared word between calls and sleep only when the
//! caller has gone quiet for longer than a step takes.
//!
//! Tasks are claimed dynamically, so which thread runs a task varies; callers
//! make results independent of that by giving each task index fixed work.

use std::any::Any;
use std::cell::{Cell, UnsafeCell};
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{JoinHandle, Thread};
use std::time::{Duration, Instant};

/// How a set of independent tasks is run.
pub(crate) enum Exec {
    Serial,
    Team(Team),
}

impl Exec {
    pub(crate) fn workers(&self) -> usize {
        match self {
            Exec::Serial => 1,
            Exec::Team(team) => team.size(),
        }
    }

    /// Runs `f(0..tasks)`; tasks may run concurrently on the team.
    pub(crate) fn run(&self, tasks: usize, f: &(dyn Fn(usize) + Sync)) {
        match self {
            Exec::Team(team) if tasks > 1 => team.run(tasks, f),
            _ => (0..tasks).for_each(f),
        }
    }
}

/// How long an idle worker spins (then yields) before it sleeps: longer than
/// the gap between two parallel calls of a step, short enough that an app
/// showing 60 frames a second lets its workers sleep between frames.
const SPIN: Duration = Duration::from_micros(200);

/// Bits of the claim word: epoch (32) | task count (16) | next task (16).
const TASK_BITS: u32 = 16;
const MAX_TASKS: usize = (1 << TASK_BITS) - 1;
const TASK_MASK: u64 = MAX_TASKS as u64;

fn pack(epoch: u64, tasks: usize, next: usize) -> u64 {
    (epoch << (2 * TASK_BITS)) | ((tasks as u64) << TASK_BITS) | next as u64
}

fn unpack(word: u64) -> (u64, usize, usize) {
    (word >> (2 * TASK_BITS), ((word >> TASK_BITS) & TASK_MASK) as usize, (word & TASK_MASK) as usize)
}

type Job = *const (dyn Fn(usize) + Sync);

/// What the caller and the workers share.
struct Shared {
    /// The current call's epoch, task count and next unclaimed task.
    claim: AtomicU64,
    /// The current call's tasks. Written only by the caller, and only while
    /// no task of the previous call can still start (see [`Team::run`]).
    job: UnsafeCell<Option<Job>>,
    /// Tasks of the current call that have finished.
    done: AtomicUsize,
    /// Per worker: asleep (or about to be), so the caller must wake it.
    asleep: Vec<AtomicBool>,
    /// A task's panic, re-raised on the caller.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    stop: AtomicBool,
}

// SAFETY: `job` is written by the caller only between calls, when no task can
// be claimed (every claim of the previous epoch has finished: `done == tasks`),
// and read by a worker only after a successful claim of the current epoch,
// which orders the read after the write (claim word: release/acquire).
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

thread_local! {
    /// Set while this thread runs a team's task: a nested call runs inline.
    static IN_TASK: Cell<bool> = const { Cell::new(false) };
}

/// A fixed set of worker threads plus the caller, which takes tasks too.
pub(crate) struct Team {
    shared: Arc<Shared>,
    threads: Vec<(Thread, JoinHandle<()>)>,
    /// One caller at a time; a second (another thread, or a task calling back)
    /// runs its tasks inline.
    caller: Mutex<()>,
}

impl Team {
    /// `size` threads in all: the caller and `size - 1` workers.
    ///
    /// # Errors
    /// The OS's reason when a thread cannot be started.
    pub(crate) fn new(size: usize, name: &str) -> std::io::Result<Self> {
        let workers = size.max(1) - 1;
        let shared = Arc::new(Shared {
            claim: AtomicU64::new(pack(0, 0, 0)),
            job: UnsafeCell::new(None),
            done: AtomicUsize::new(0),
            asleep: (0..workers).map(|_| AtomicBool::new(false)).collect(),
            panic: Mutex::new(None),
            stop: AtomicBool::new(false),
        });
        let mut team = Self { shared, threads: Vec::with_capacity(workers), caller: Mutex::new(()) };
        for w in 0..workers {
            let shared = Arc::clone(&team.shared);
            // On failure `team` drops here and stops the workers already started.
            let handle = std::thread::Builder::new().name(format!("{name}-{w}")).spawn(move || work(&shared, w))?;
            team.threads.push((handle.thread().clone(), handle));
        }
        Ok(team)
    }

    pub(crate) fn size(&self) -> usize {
        self.threads.len() + 1
    }

    fn run(&self, tasks: usize, f: &(dyn Fn(usize) + Sync)) {
        let nested = IN_TASK.with(Cell::get);
        let guard = if nested { None } else { self.caller.try_lock().ok() };
        let Some(_guard) = guard else {
            return (0..tasks).for_each(f);
        };
        for start in (0..tasks).step_by(MAX_TASKS) {
            let count = (tasks - start).min(MAX_TASKS);
            if start == 0 {
                self.round(count, f);
            } else {
                self.round(count, &|i| f(start + i));
            }
        }
    }

    /// One call of at most `MAX_TASKS` tasks.
    fn round(&self, tasks: usize, f: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        // SAFETY: the previous round has finished (we waited for `done`), so no
        // worker can claim a task and read `job`. The lifetime is erased: this
        // function does not return before every claimed task has finished.
        unsafe { *s.job.get() = Some(std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f)) };
        s.done.store(0, Ordering::Relaxed);
        let (epoch, _, _) = unpack(s.claim.load(Ordering::Relaxed));
        let epoch = (epoch + 1) & 0xFFFF_FFFF;
        s.claim.store(pack(epoch, tasks, 0), Ordering::SeqCst);
        for (w, (thread, _)) in self.threads.iter().enumerate() {
            if s.asleep[w].load(Ordering::SeqCst) {
                thread.unpark();
            }
        }
        take_tasks(s, epoch);
        let mut spins = 0u32;
        while s.done.load(Ordering::Acquire) < tasks {
            backoff(&mut spins);
        }
        if let Some(payload) = s.panic.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(payload);
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        let s = &*self.shared;
        s.stop.store(true, Ordering::SeqCst);
        let (epoch, _, _) = unpack(s.claim.load(Ordering::Relaxed));
        s.claim.store(pack((epoch + 1) & 0xFFFF_FFFF, 0, 0), Ordering::SeqCst);
        for (thread, handle) in self.threads.drain(..) {
            thread.unpark();
            let _ = handle.join();
        }
    }
}

/// Claims and runs tasks of `epoch` until none is left.
fn take_tasks(s: &Shared, epoch: u64) {
    let mut word = s.claim.load(Ordering::Acquire);
    loop {
        let (e, tasks, next) = unpack(word);
        if e != epoch || next >= tasks {
            return;
        }
        match s.claim.compare_exchange_weak(word, word + 1, Ordering::AcqRel, Ordering::Acquire) {
            Ok(_) => {
                // SAFETY: a claim of this epoch succeeded, so the caller is still
                // inside this round and `job` holds its function (see `Shared`).
                let f = unsafe { &*(*s.job.get()).expect("a round's job is set before its tasks") };
                let was = IN_TASK.with(|t| t.replace(true));
                if let Err(payload) = catch_unwind(AssertUnwindSafe(|| f(next))) {
                    s.panic.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(payload);
                }
                IN_TASK.with(|t| t.set(was));
                s.done.fetch_add(1, Ordering::Release);
                word = s.claim.load(Ordering::Acquire);
            }
            Err(now) => word = now,
        }
    }
}

/// Spins, then yields: a waiting thread leaves its core to others quickly
/// when the machine is oversubscribed.
fn backoff(spins: &mut u32) {
    *spins += 1;
    if *spins < 64 {
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

/// A worker: waits for a new epoch, takes tasks, and sleeps when idle for `SPIN`.
fn work(s: &Shared, w: usize) {
    // Epoch 0 is the team's start: a worker that starts late still takes part
    // in whatever round is under way (or finds it finished).
    let mut seen = 0;
    loop {
        let idle = Instant::now();
        let mut spins = 0u32;
        let epoch = loop {
            let e = unpack(s.claim.load(Ordering::Acquire)).0;
            if e != seen || s.stop.load(Ordering::Relaxed) {
                break e;
            }
            if spins % 64 == 63 && idle.elapsed() > SPIN {
                s.asleep[w].store(true, Ordering::SeqCst);
                // Re-check after announcing sleep: the caller either sees the flag
                // and unparks, or stored its epoch before this load.
                if unpack(s.claim.load(Ordering::SeqCst)).0 == seen && !s.stop.load(Ordering::SeqCst) {
                    std::thread::park();
                }
                s.asleep[w].store(false, Ordering::SeqCst);
                spins = 0;
                continue;
            }
            backoff(&mut spins);
        };
        if s.stop.load(Ordering::SeqCst) {
            return;
        }
        seen = epoch;
        take_tasks(s, epoch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU64;

    #[test]
    fn every_task_runs_once_per_call() {
        let team = Team::new(3, "test").unwrap();
        let hits: Vec<AtomicU64> = (0..100).map(|_| AtomicU64::new(0)).collect();
        for _ in 0..1000 {
            team.run(100, &|i| {
                hits[i].fetch_add(1, Ordering::Relaxed);
            });
        }
        assert!(hits.iter().all(|h| h.load(Ordering::Relaxed) == 1000));
    }

    #[test]
    fn calls_after_the_workers_slept_still_run() {
        let team = Team::new(2, "test").unwrap();
        let sum = AtomicU64::new(0);
        for round in 0..5 {
            std::thread::sleep(SPIN * 3);
            team.run(7, &|i| {
                sum.fetch_add(i as u64 + round, Ordering::Relaxed);
            });
        }
        assert_eq!(sum.load(Ordering::Relaxed), 5 * 21 + 7 * (1 + 2 + 3 + 4));
    }

    #[test]
    fn more_tasks_than_a_round_holds() {
        let team = Team::new(2, "test").unwrap();
        let sum = AtomicU64::new(0);
        let n = MAX_TASKS * 2 + 5;
        team.run(n, &|i| {
            sum.fetch_add(i as u64, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), (n as u64 - 1) * n as u64 / 2);
    }

    #[test]
    fn a_nested_call_runs_inline() {
        let team = Team::new(2, "test").unwrap();
        let sum = AtomicU64::new(0);
        team.run(4, &|_| {
            team.run(3, &|j| {
                sum.fetch_add(j as u64 + 1, Ordering::Relaxed);
            })
        });
        assert_eq!(sum.load(Ordering::Relaxed), 4 * 6);
    }

    #[test]
    fn a_task_panic_reaches_the_caller_and_the_team_goes_on() {
        let team = Team::new(2, "test").unwrap();
        let caught = catch_unwind(AssertUnwindSafe(|| {
            team.run(8, &|i| {
                if i == 5 {
                    panic!("task 5");
                }
            })
        }));
        assert!(caught.is_err());
        let sum = AtomicU64::new(0);
        team.run(8, &|i| {
            sum.fetch_add(i as u64, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), 28);
    }

    #[test]
    fn a_team_dropped_before_its_workers_start_stops_them() {
        for _ in 0..200 {
            drop(Team::new(3, "test").unwrap());
        }
    }

    #[test]
    fn one_thread_is_the_caller_alone() {
        let team = Team::new(1, "test").unwrap();
        assert_eq!(team.size(), 1);
        let sum = AtomicU64::new(0);
        team.run(5, &|i| {
            sum.fetch_add(i as u64, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), 10);
    }
}
