//! Real-time priority for the threads that keep the cell's timing: the TK-01 readers (their
//! arrival stamps are the pipeline's clock) and the robot thread (the 8 ms slave cycle). They
//! block on I/O or sleep between cycles, so SCHED_FIFO costs the host little; on a busy host it
//! keeps a neighbour's busy loop from delaying a frame past the sensor watchdog. Where the OS
//! refuses (no CAP_SYS_NICE, `ulimit -r` 0) the threads run as before and one warning says how
//! to allow it.

use std::sync::atomic::{AtomicBool, Ordering};

/// SCHED_FIFO priority of the rig's threads (1–99; low, so the kernel's own stay above).
pub const PRIORITY: i32 = 20;

static WARNED: AtomicBool = AtomicBool::new(false);

/// Give the calling thread SCHED_FIFO at [`PRIORITY`]; `what` names it in the one warning a
/// refusal writes to the log.
pub fn raise_current_thread(what: &str) -> Result<(), String> {
    let param = libc::sched_param {
        sched_priority: PRIORITY,
    };
    // SAFETY: pthread_self() is the calling thread; `param` outlives the call.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        return Ok(());
    }
    let why = std::io::Error::from_raw_os_error(rc).to_string();
    if !WARNED.swap(true, Ordering::Relaxed) {
        tracing::warn!(
            "no real-time priority for the {what} thread ({why}): on a busy host its samples may \
             come late and trip the sensor watchdog; allow it with CAP_SYS_NICE (`setcap \
             cap_sys_nice+ep ffpick`) or an rtprio limit (`ulimit -r {PRIORITY}`)"
        );
    }
    Err(why)
}
