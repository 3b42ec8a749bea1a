//! The robot thread of [`super::CobottaRig`]: every 8 ms slave cycle it runs the queued commands,
//! checks the sensor backstop, sends the newest set-point (limited per slave cycle) and polls
//! the gripper while it moves. Every failure leaves through one exit, [`RobotLoop::fail`]: the
//! fault is recorded for the caller and the arm halted.

use super::link::{FreshHalt, HALT_BUDGET, check_reported};
use super::{Cmd, HAND_POLL_CYCLES, Shared};
use crate::hw::bcap::{BcapError, Variant};
use crate::hw::cobotta::{SLAVE_CYCLE, Session};
use crate::hw::signals;
use crate::safety::{Limits, Tracker};
use crate::sync::lock;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What one slave cycle asks of the loop.
enum Next {
    Cycle,
    Shutdown,
}

pub(super) struct RobotLoop {
    pub(super) session: Session,
    pub(super) shared: Arc<Mutex<Shared>>,
    pub(super) rx: Receiver<Cmd>,
    pub(super) stop: Arc<AtomicBool>,
    /// No sample consumed for this long while travelling stops the arm.
    pub(super) backstop: Duration,
    pub(super) lim: Limits,
    pub(super) fresh: Arc<FreshHalt>,
    /// Gripper commands executed (see `Shared::hand_issued`).
    pub(super) hand_done: u64,
    pub(super) cycle: u64,
    /// The set-points actually sent, limited per 8 ms slave cycle: the guard limits per 5 ms
    /// sensor cycle, so one slave cycle may carry two of its steps.
    pub(super) sent: Option<Tracker>,
    /// The jaws are in force mode (HandMoveH): they close again whenever the held object slips,
    /// with the controller no longer busy, so their width is read all the while.
    pub(super) gripping: bool,
}

impl RobotLoop {
    pub(super) fn new(
        session: Session,
        shared: Arc<Mutex<Shared>>,
        rx: Receiver<Cmd>,
        stop: Arc<AtomicBool>,
        watchdog: Duration,
        lim: Limits,
        fresh: Arc<FreshHalt>,
    ) -> RobotLoop {
        RobotLoop {
            session,
            shared,
            rx,
            stop,
            backstop: (watchdog * 5).max(Duration::from_millis(100)),
            lim,
            fresh,
            hand_done: 0,
            cycle: 0,
            sent: None,
            gripping: false,
        }
    }

    /// Run until Shutdown; after a fault, halt, then keep the session for teardown and wait
    /// for Shutdown. Returns the session.
    pub(super) fn run(mut self) -> Session {
        let _ = crate::hw::realtime::raise_current_thread("COBOTTA robot");
        let mut next = Instant::now();
        let why = loop {
            match self.cycle_once() {
                Ok(Next::Cycle) => {}
                Ok(Next::Shutdown) => return self.session,
                Err(why) => break why,
            }
            next += SLAVE_CYCLE;
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else {
                next = now;
            }
        };
        self.fail(why);
        let _ = self.rx.recv();
        self.session
    }

    /// The one fault exit: record the first fault, drop the set-point, halt the arm (on the
    /// session, or over a fresh connection when its link is wedged).
    fn fail(&mut self, why: String) {
        tracing::error!("COBOTTA: {why}");
        {
            let mut g = lock(&self.shared);
            g.fault.get_or_insert(why);
            g.setpoint = None;
        }
        let session = &mut self.session;
        if session.client.broken().is_some() || session.client.watch().was_cut() {
            session.client.close();
            self.fresh.run(HALT_BUDGET);
        } else if let Err(e) = session.emergency_halt(HALT_BUDGET) {
            tracing::error!("COBOTTA: Robot_Halt failed: {e}");
        }
    }

    fn cycle_once(&mut self) -> Result<Next, String> {
        if self.stop.load(Ordering::Relaxed) || signals::stop_requested() {
            return Err("stopped by the operator".into());
        }
        // Halt now and commands first, so a halt is never delayed by a cycle.
        if let Next::Shutdown = self.commands()? {
            return Ok(Next::Shutdown);
        }
        self.send_setpoint()?;
        self.cycle += 1;
        self.poll_hand()?;
        Ok(Next::Cycle)
    }

    fn commands(&mut self) -> Result<Next, String> {
        // A halt-now request (any thread's `HaltFlag`) is acted on before any queued command.
        let halt_now = lock(&self.shared)
            .halts
            .iter_mut()
            .fold(false, |any, w| w.take() | any);
        let cmds: Vec<Cmd> = halt_now
            .then_some(Cmd::Halt)
            .into_iter()
            .chain(self.rx.try_iter())
            .collect();
        for cmd in cmds {
            let s = &mut self.session;
            let r = match cmd {
                Cmd::Shutdown => return Ok(Next::Shutdown),
                Cmd::Halt => {
                    // Stop now, then take slave mode again so the rig stays usable (the
                    // controller may leave slave mode on a halt). Slave mode resumes from where
                    // the arm stopped, not from the last reply's pose a cycle behind it.
                    lock(&self.shared).setpoint = None;
                    self.sent = None;
                    let shared = &self.shared;
                    s.halt().and_then(|()| {
                        let m = s.hand_pose()?;
                        lock(shared).measured = m;
                        s.enter_slave()
                    })
                }
                Cmd::OpenTo {
                    width_mm,
                    speed_pct,
                } => {
                    self.hand_done += 1;
                    self.gripping = false;
                    s.hand_move_a(width_mm, speed_pct)
                }
                Cmd::Grip { force_pct } => {
                    self.hand_done += 1;
                    self.gripping = true;
                    s.hand_move_h(force_pct, true)
                }
            };
            r.map_err(|e| e.to_string())?;
        }
        Ok(Next::Cycle)
    }

    /// One slvMove with the newest set-point, limited per slave cycle (always sent: the
    /// controller's WDT expects a packet at least every 400 ms).
    fn send_setpoint(&mut self) -> Result<(), String> {
        let (setpoint, measured, last_sample_at) = {
            let g = lock(&self.shared);
            (g.setpoint, g.measured, g.last_sample_at)
        };
        let target = setpoint.unwrap_or(measured);
        // Still travelling but nobody reads the sensors (the caller hangs): stop before the hand
        // runs blind. A guarded caller never sends a far set-point, so this is the backstop for
        // unguarded use; the primary watchdog is the sample-time one in `safety`.
        if setpoint.is_some()
            && measured.step_mm(&target) > 1.0
            && last_sample_at.elapsed() > self.backstop
        {
            return Err(format!(
                "sensor watchdog: no sample consumed for {:.0} ms while moving; arm halted at {measured}",
                last_sample_at.elapsed().as_secs_f64() * 1e3
            ));
        }
        let tracker = self.sent.get_or_insert_with(|| Tracker::new(measured));
        let (out, _) = tracker.step(&target, &self.lim);
        if let Err(e) = self.lim.check_target(&out) {
            return Err(format!("slave set-point refused: {e}"));
        }
        let reported = self.session.slv_move(&out).map_err(|e| e.to_string())?;
        tracker.commit(out, self.lim.period_s);
        if let Some(m) = reported {
            check_reported(&self.lim, &m)?;
            lock(&self.shared).measured = m;
        }
        lock(&self.shared).slave_cycles += 1;
        Ok(())
    }

    /// While the jaws move, every few cycles: are they still busy, and how wide are they; while
    /// they grip, how wide (a bolt that slides out lets them shut, the lift's check reads it).
    fn poll_hand(&mut self) -> Result<(), String> {
        let busy = lock(&self.shared).jaws_busy;
        if !(busy || self.gripping) || !self.cycle.is_multiple_of(HAND_POLL_CYCLES) {
            return Ok(());
        }
        let s = &mut self.session;
        if !busy {
            let w = s.hand_cur_pos().map_err(|e| e.to_string())?;
            lock(&self.shared).jaw_width = w;
            return Ok(());
        }
        let polled = (|| {
            let busy = s
                .controller_execute("HandBusyState", Variant::bstr(""))?
                .first()
                .and_then(Variant::as_f64)
                .map(|v| v != 0.0)
                .unwrap_or(false);
            Ok::<_, BcapError>((busy, s.hand_cur_pos()?))
        })();
        let (b, w) = polled.map_err(|e| e.to_string())?;
        let mut g = lock(&self.shared);
        g.jaws_busy = b || g.hand_issued != self.hand_done;
        g.jaw_width = w;
        Ok(())
    }
}
