//! Interrupt checks for long preparation loops (profile synthesis, model set-up).
//!
//! Stepping reports progress through the `Progress` callback of `simulate`; preparation has
//! no such callback, and threading one through every builder would change every signature.
//! Instead the caller installs a check for the current thread with [`with_check`] (the
//! Python binding installs one that looks for Ctrl-C), and long loops call [`poll`] (cheap:
//! it looks at the clock only every [`POLL_EVERY`] calls and runs the check at most every
//! [`CHECK_INTERVAL`]). Once the check has asked to stop, every later `poll` says so too, and
//! [`check`] turns it into [`CoreError::Interrupted`]. Without an installed check, `poll` is
//! always `false`.
//!
//! Decisions:
//! - A loop that sees `poll() == true` may stop early and return garbage-free partial work:
//!   its caller must then call [`check`] (or propagate `Interrupted`) before using results.
//! - The check runs on the calling thread (no signal handler in the core): the binding
//!   re-attaches to Python there to look at its signal flag.
//! - Work that cannot poll, or whose unpolled stretches grow with the model (a fine mesh's
//!   set-up: matrix copies, library factorisations), runs through [`interruptible`] on a
//!   helper thread while the calling thread runs the check. The helper gets a check of its
//!   own that says whether the caller has given up on it, so an abandoned helper stops at its
//!   next `poll` instead of finishing (and holding its memory); inside a helper,
//!   `interruptible` runs its work inline (one helper at a time).

use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::error::{CoreError, Result};

/// The check is run at most this often.
pub const CHECK_INTERVAL: Duration = Duration::from_millis(50);
/// `poll` reads the clock once every this many calls.
pub const POLL_EVERY: u32 = 64;

struct State {
    check: Box<dyn FnMut() -> bool>,
    last: Instant,
    calls: u32,
    stopped: bool,
}

thread_local! {
    static STATE: RefCell<Option<State>> = const { RefCell::new(None) };
    /// Whether this thread is a helper of [`interruptible`].
    static ON_HELPER: Cell<bool> = const { Cell::new(false) };
}

/// Run `f` with `check` installed for this thread: `check()` returns `true` to ask the work
/// to stop. The previous check (if any) is restored afterwards.
pub fn with_check<R>(check: Box<dyn FnMut() -> bool>, f: impl FnOnce() -> R) -> R {
    let state = State { check, last: Instant::now(), calls: 0, stopped: false };
    let previous = STATE.with(|s| s.borrow_mut().replace(state));
    struct Restore(Option<Option<State>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let prev = self.0.take().unwrap_or(None);
            STATE.with(|s| *s.borrow_mut() = prev);
        }
    }
    let _restore = Restore(Some(previous));
    f()
}

/// `true` when the installed check has asked to stop (now or earlier).
pub fn poll() -> bool {
    STATE.with(|s| {
        let mut guard = s.borrow_mut();
        let Some(st) = guard.as_mut() else {
            return false;
        };
        if st.stopped {
            return true;
        }
        st.calls = st.calls.wrapping_add(1);
        if st.calls % POLL_EVERY != 0 || st.last.elapsed() < CHECK_INTERVAL {
            return false;
        }
        st.last = Instant::now();
        if (st.check)() {
            st.stopped = true;
        }
        st.stopped
    })
}

/// Run the check now if [`CHECK_INTERVAL`] has passed since it last ran (whatever the call
/// count); `true` once a stop was asked for.
fn poll_now() -> bool {
    STATE.with(|s| {
        let mut guard = s.borrow_mut();
        let Some(st) = guard.as_mut() else {
            return false;
        };
        if !st.stopped && st.last.elapsed() >= CHECK_INTERVAL {
            st.last = Instant::now();
            st.stopped = (st.check)();
        }
        st.stopped
    })
}

fn installed() -> bool {
    STATE.with(|s| s.borrow().is_some())
}

/// Run `work`, a long computation with unpolled stretches (a library's sparse
/// factorisation, a fine mesh's set-up), so that a stop asked for meanwhile is seen within
/// [`CHECK_INTERVAL`]: with a check installed, `work` runs on a helper thread while this
/// thread waits and runs the check; on a stop this returns `Interrupted` at once, and the
/// helper, told it is abandoned, stops at its next `poll` or finishes the library call it is
/// in and drops its result (nothing can stop a library call from outside). Without a check,
/// on a helper already, or when `small` (the call is short: a thread is not worth it),
/// `work` runs inline.
pub fn interruptible<T: Send + 'static>(small: bool, work: impl FnOnce() -> T + Send + 'static) -> Result<T> {
    if small || !installed() || ON_HELPER.with(Cell::get) {
        return Ok(work());
    }
    check()?;
    let (tx, rx) = std::sync::mpsc::channel();
    let abandoned = Arc::new(AtomicBool::new(false));
    let seen_by_helper = Arc::clone(&abandoned);
    let spawned = std::thread::Builder::new().name("vbikit-setup".into()).spawn(move || {
        ON_HELPER.with(|h| h.set(true));
        with_check(Box::new(move || seen_by_helper.load(Ordering::Relaxed)), || {
            let _ = tx.send(work());
        })
    });
    if spawned.is_err() {
        return Err(CoreError::OutOfMemory { field: "set-up thread".into(), bytes: 0 });
    }
    loop {
        match rx.recv_timeout(Duration::from_millis(10)) {
            Ok(value) => return Ok(value),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if poll_now() {
                    abandoned.store(true, Ordering::Relaxed);
                    return Err(CoreError::Interrupted);
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(CoreError::Solver { step: 0, time: 0.0, message: "internal error: a set-up computation panicked".into() });
            }
        }
    }
}

/// Whether a stop was requested, without running the check.
pub fn requested() -> bool {
    STATE.with(|s| s.borrow().as_ref().is_some_and(|st| st.stopped))
}

/// `Err(Interrupted)` when a stop was requested (runs the check if it is due).
pub fn check() -> Result<()> {
    if poll() || requested() {
        Err(CoreError::Interrupted)
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_a_check_nothing_stops() {
        for _ in 0..10_000 {
            assert!(!poll());
        }
        assert!(check().is_ok());
    }

    #[test]
    fn a_check_that_asks_to_stop_is_seen_promptly_and_stays_seen() {
        let stopped = with_check(Box::new(|| true), || {
            let t0 = Instant::now();
            while !poll() {
                assert!(t0.elapsed() < Duration::from_secs(2), "poll never saw the stop");
            }
            (poll(), check().is_err())
        });
        assert_eq!(stopped, (true, true));
        // Uninstalled again afterwards.
        assert!(!poll());
    }

    #[test]
    fn a_stop_during_a_long_library_call_is_seen_at_once() {
        // The work takes 3 s; a stop asked for after 0.2 s returns within a few check intervals.
        let t0 = Instant::now();
        let out = with_check(Box::new(move || t0.elapsed() > Duration::from_millis(200)), || {
            interruptible(false, || {
                std::thread::sleep(Duration::from_secs(3));
                1
            })
        });
        assert!(matches!(out, Err(CoreError::Interrupted)));
        // (It did not wait for the work: a bound far above the check interval, far below 3 s.)
        assert!(t0.elapsed() < Duration::from_millis(2500), "{:?}", t0.elapsed());
        // Without a stop the work's value comes back; without a check it runs inline.
        assert_eq!(with_check(Box::new(|| false), || interruptible(false, || 7)).ok(), Some(7));
        assert_eq!(interruptible(false, || 8).ok(), Some(8));
    }

    #[test]
    fn an_abandoned_helper_stops_at_its_next_poll_and_nested_work_runs_inline() {
        // The helper polls for up to 5 s; the caller gives up after 0.1 s, and the helper must
        // see that within a few check intervals (it reports how long it ran).
        let (tx, rx) = std::sync::mpsc::channel();
        let t0 = Instant::now();
        let out = with_check(Box::new(move || t0.elapsed() > Duration::from_millis(100)), || {
            interruptible(false, move || {
                let start = Instant::now();
                // Nested: inline on the helper (same thread), not a second helper.
                let same_thread = interruptible(false, || std::thread::current().id()).ok() == Some(std::thread::current().id());
                while !poll() && start.elapsed() < Duration::from_secs(5) {
                    std::thread::sleep(Duration::from_millis(1));
                }
                let _ = tx.send((start.elapsed(), same_thread));
            })
        });
        assert!(matches!(out, Err(CoreError::Interrupted)));
        let (ran, same_thread) = rx.recv_timeout(Duration::from_secs(10)).unwrap();
        assert!(ran < Duration::from_millis(2000), "the abandoned helper ran on for {ran:?}");
        assert!(same_thread);
    }
}
