//! The one process-wide owner of SIGINT (Ctrl-C), SIGTERM and SIGHUP (a dropped SSH session).
//!
//! A signal requests a safe stop: the flag [`stop_requested`] is set (the COBOTTA's robot thread
//! halts the arm at once, and the next rig call returns [`crate::rig::RigError::Stopped`] so the
//! caller tears down in order and flushes its records), and every [`on_stop`] subscriber is
//! called. Only one handler can be installed per process, so nothing else may call
//! `ctrlc::set_handler`: callers subscribe here instead.
//!
//! Backstop: if the process is still alive [`GRACE`] after the first signal, or at a second
//! signal, the [`on_exit`] hooks run (restore the terminal, cut robot links — the controller's
//! watchdog then halts the arm) and the process exits with status 130. So a signal always ends
//! the process within about a second, whatever a thread is blocked on.

use crate::sync::lock;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

/// How long an orderly stop may take before the process is ended anyway.
pub const GRACE: Duration = Duration::from_millis(800);
/// Exit status after a forced exit (128 + SIGINT, what shells report for Ctrl-C).
pub const FORCED_EXIT_STATUS: i32 = 130;

static STOP: AtomicBool = AtomicBool::new(false);
static SIGNALS: AtomicU32 = AtomicU32::new(0);
static INSTALLED: OnceLock<bool> = OnceLock::new();
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

type Hook = Arc<dyn Fn() + Send + Sync>;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Stop,
    Exit,
}

fn hooks() -> &'static Mutex<Vec<(u64, Kind, Hook)>> {
    static HOOKS: OnceLock<Mutex<Vec<(u64, Kind, Hook)>>> = OnceLock::new();
    HOOKS.get_or_init(|| Mutex::new(Vec::new()))
}

fn subscribe(kind: Kind, f: Hook) -> Subscription {
    let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
    lock(hooks()).push((id, kind, f));
    Subscription(id)
}

/// Ends a subscription when dropped.
#[must_use = "the subscription ends when this is dropped"]
pub struct Subscription(u64);

impl Drop for Subscription {
    fn drop(&mut self) {
        lock(hooks()).retain(|(id, _, _)| *id != self.0);
    }
}

/// Call `f` (on the signal thread) at every SIGINT/SIGTERM/SIGHUP while the subscription lives.
pub fn on_stop(f: impl Fn() + Send + Sync + 'static) -> Subscription {
    subscribe(Kind::Stop, Arc::new(f))
}

/// Call `f` just before a forced exit (see the module docs). Must be quick and must not block.
pub fn on_exit(f: impl Fn() + Send + Sync + 'static) -> Subscription {
    subscribe(Kind::Exit, Arc::new(f))
}

fn run(kind: Kind) {
    // Clone out first: a hook may subscribe or unsubscribe.
    let list: Vec<Hook> = lock(hooks())
        .iter()
        .filter(|(_, k, _)| *k == kind)
        .map(|(_, _, f)| f.clone())
        .collect();
    for f in list {
        f();
    }
}

/// What the process does on a signal; `exit` ends it (a parameter so tests can watch).
fn on_signal(exit: fn(i32)) {
    let n = SIGNALS.fetch_add(1, Ordering::SeqCst) + 1;
    STOP.store(true, Ordering::SeqCst);
    run(Kind::Stop);
    if n == 1 {
        let spawned = std::thread::Builder::new()
            .name("ffpick-signal-backstop".into())
            .spawn(move || {
                std::thread::sleep(GRACE);
                tracing::error!("still running {GRACE:?} after a stop signal: exiting");
                run(Kind::Exit);
                exit(FORCED_EXIT_STATUS);
            });
        if spawned.is_ok() {
            return;
        }
    }
    run(Kind::Exit);
    exit(FORCED_EXIT_STATUS);
}

fn exit_process(status: i32) {
    std::process::exit(status)
}

/// Install the handler once per process; false if it could not be installed (another library
/// took the signals first).
pub fn install() -> bool {
    *INSTALLED.get_or_init(|| match ctrlc::set_handler(|| on_signal(exit_process)) {
        Ok(()) => true,
        Err(e) => {
            tracing::warn!("no Ctrl-C/SIGTERM/SIGHUP handler installed: {e}");
            false
        }
    })
}

pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Clear a handled stop request (a new session may start).
pub fn clear() {
    STOP.store(false, Ordering::SeqCst);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    static EXITS: AtomicU32 = AtomicU32::new(0);
    fn fake_exit(status: i32) {
        assert_eq!(status, FORCED_EXIT_STATUS);
        EXITS.fetch_add(1, Ordering::SeqCst);
    }

    /// One test for the whole module: the state is process-wide.
    #[test]
    fn every_subscriber_hears_a_signal_and_the_backstop_runs_the_exit_hooks() {
        let (a, b, gone, exited) = (
            Arc::new(AtomicUsize::new(0)),
            Arc::new(AtomicUsize::new(0)),
            Arc::new(AtomicUsize::new(0)),
            Arc::new(AtomicUsize::new(0)),
        );
        let _sa = {
            let a = a.clone();
            on_stop(move || {
                a.fetch_add(1, Ordering::SeqCst);
            })
        };
        let _sb = {
            let b = b.clone();
            on_stop(move || {
                b.fetch_add(1, Ordering::SeqCst);
            })
        };
        let dropped = {
            let gone = gone.clone();
            on_stop(move || {
                gone.fetch_add(1, Ordering::SeqCst);
            })
        };
        drop(dropped);
        let _se = {
            let exited = exited.clone();
            on_exit(move || {
                exited.fetch_add(1, Ordering::SeqCst);
            })
        };
        on_signal(fake_exit);
        assert!(stop_requested());
        assert_eq!((a.load(Ordering::SeqCst), b.load(Ordering::SeqCst)), (1, 1));
        assert_eq!(gone.load(Ordering::SeqCst), 0);
        // Not yet: the orderly stop has its grace time.
        assert_eq!(exited.load(Ordering::SeqCst), 0);
        // Bounded wait for the backstop.
        for _ in 0..300 {
            if EXITS.load(Ordering::SeqCst) == 1 {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(EXITS.load(Ordering::SeqCst), 1);
        assert_eq!(exited.load(Ordering::SeqCst), 1);
        // A second signal exits at once.
        on_signal(fake_exit);
        assert_eq!(EXITS.load(Ordering::SeqCst), 2);
        assert_eq!(a.load(Ordering::SeqCst), 2);
        clear();
    }
}
