//! A team of helper threads that work through a list of slots together with the calling thread,
//! for calls too short for a sleeping thread pool (the vector environment: a few environments
//! of ~40 µs each per call).
//!
//! Between runs a helper spins for [`SPIN`] before it sleeps, so a caller that comes back
//! within that time (a training loop between two vector steps) finds it awake: waking a
//! sleeping thread costs tens of microseconds on a virtual machine, as much as a whole
//! environment step. Slots are taken one at a time from a shared counter; each is behind its own
//! (uncontended) mutex, so a slot's result depends on the slot alone, whichever thread ran it.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a helper keeps polling for the next run before it sleeps.
const SPIN: Duration = Duration::from_micros(500);

struct Shared<T> {
    slots: Vec<Mutex<T>>,
    work: fn(&mut T),
    /// The next slot to take (`>= slots.len()` between runs).
    next: AtomicUsize,
    /// Slots finished in this run.
    done: AtomicUsize,
    /// Bumped to start a run.
    generation: AtomicU64,
    stop: AtomicBool,
    sleep: Mutex<()>,
    wake: Condvar,
}

impl<T> Shared<T> {
    /// Works through the slots until none is left.
    fn drain(&self) {
        while let Some(slot) = self.slots.get(self.next.fetch_add(1, Ordering::AcqRel)) {
            (self.work)(&mut slot.lock().unwrap_or_else(PoisonError::into_inner));
            self.done.fetch_add(1, Ordering::AcqRel);
        }
    }

    fn helper(&self) {
        let mut seen = 0;
        loop {
            let idle = Instant::now();
            loop {
                if self.stop.load(Ordering::Acquire) {
                    return;
                }
                let generation = self.generation.load(Ordering::Acquire);
                if generation != seen {
                    seen = generation;
                    break;
                }
                if idle.elapsed() < SPIN {
                    std::hint::spin_loop();
                    continue;
                }
                let guard = self.sleep.lock().unwrap_or_else(PoisonError::into_inner);
                let _guard = self
                    .wake
                    .wait_while(guard, |_| {
                        self.generation.load(Ordering::Acquire) == seen
                            && !self.stop.load(Ordering::Acquire)
                    })
                    .unwrap_or_else(PoisonError::into_inner);
            }
            self.drain();
        }
    }
}

/// The slots and the helpers that work on them with the caller.
pub(crate) struct Team<T: Send + 'static> {
    shared: Arc<Shared<T>>,
    helpers: Vec<JoinHandle<()>>,
}

impl<T: Send + 'static> Team<T> {
    /// A team of `helpers` threads (0: the caller works alone) over `slots`, each run applying
    /// `work` to every slot once.
    pub(crate) fn new(slots: Vec<T>, helpers: usize, work: fn(&mut T)) -> std::io::Result<Self> {
        let len = slots.len();
        let shared = Arc::new(Shared {
            slots: slots.into_iter().map(Mutex::new).collect(),
            work,
            next: AtomicUsize::new(len),
            done: AtomicUsize::new(0),
            generation: AtomicU64::new(0),
            stop: AtomicBool::new(false),
            sleep: Mutex::new(()),
            wake: Condvar::new(),
        });
        let mut team = Self {
            shared,
            helpers: Vec::with_capacity(helpers),
        };
        for i in 0..helpers {
            let shared = Arc::clone(&team.shared);
            let handle = std::thread::Builder::new()
                .name(format!("snakepf-vector-{i}"))
                .spawn(move || shared.helper())?;
            team.helpers.push(handle);
        }
        Ok(team)
    }

    /// The threads that work a run: the helpers and the caller.
    pub(crate) fn threads(&self) -> usize {
        self.helpers.len() + 1
    }

    /// The number of slots.
    pub(crate) fn len(&self) -> usize {
        self.shared.slots.len()
    }

    /// Every slot in order (between runs).
    pub(crate) fn slots(&self) -> impl Iterator<Item = MutexGuard<'_, T>> {
        self.shared
            .slots
            .iter()
            .map(|slot| slot.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Slot `index` (between runs), `None` beyond the last.
    pub(crate) fn slot(&self, index: usize) -> Option<MutexGuard<'_, T>> {
        self.shared
            .slots
            .get(index)
            .map(|slot| slot.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Applies the work to every slot once, on the calling thread and the helpers; returns when
    /// all are done. `Err` if a helper thread died (a panic), instead of waiting for it forever.
    pub(crate) fn run(&mut self) -> Result<(), &'static str> {
        let shared = &self.shared;
        if self.helpers.is_empty() {
            shared.slots.iter().for_each(|slot| {
                (shared.work)(&mut slot.lock().unwrap_or_else(PoisonError::into_inner));
            });
            return Ok(());
        }
        shared.done.store(0, Ordering::Release);
        shared.next.store(0, Ordering::Release);
        shared.generation.fetch_add(1, Ordering::AcqRel);
        drop(shared.sleep.lock().unwrap_or_else(PoisonError::into_inner));
        shared.wake.notify_all();
        shared.drain();
        while shared.done.load(Ordering::Acquire) < shared.slots.len() {
            if self.helpers.iter().any(JoinHandle::is_finished) {
                return Err("a worker thread of the vector environment stopped");
            }
            std::hint::spin_loop();
        }
        Ok(())
    }
}

impl<T: Send + 'static> Drop for Team<T> {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        drop(
            self.shared
                .sleep
                .lock()
                .unwrap_or_else(PoisonError::into_inner),
        );
        self.shared.wake.notify_all();
        for helper in self.helpers.drain(..) {
            let _ = helper.join();
        }
    }
}
