//! [`CobottaRig`]: the COBOTTA and its two TK-01 sensors behind the [`Rig`] traits.
//!
//! Threads: one reader per serial port (see [`super::tk01`]) and one robot thread that owns the
//! b-CAP session and sends `slvMove` with the newest set-point every 8 ms (the controller's fixed
//! slave cycle; the 200 Hz sensor loop only updates the set-point). Gripper commands are queued to
//! the robot thread. The robot thread halts the arm on its own when a b-CAP call fails, when a
//! stop is requested (Ctrl-C / SIGHUP), or when the arm is still far from its set-point but no
//! sensor sample has been consumed for 5 × `safety.watchdog_ms` (at least 100 ms) — the caller
//! may be stuck. `halt()` sends Robot_Halt and takes slave mode again, so the rig stays usable.
//! Each halt on a failure is attempted on the session, and over a fresh connection when the
//! session's link is wedged. Every set-point sent is checked against the workspace box and
//! limited in speed and acceleration per 8 ms slave cycle (the guard limits per 5 ms sensor
//! cycle, so one slave cycle may carry two of its steps); a reported pose that is not finite or
//! lies outside the box stops the arm. A link watchdog on its own thread (`link.rs`) cuts a call
//! that overran its deadline, or still runs after a stop request or while closing.
//!
//! To check on the real controller: gripper commands run between two slvMove calls; if a
//! firmware makes `HandMoveA`/`HandMoveH` block until the jaws stop, the slave stream pauses (the
//! arm holds) for that long, and a pause over the 400 ms WDT would stop the arm.

mod link;
mod robot_loop;

use super::HwError;
use super::bcap::BcapError;
use super::cobotta::{HAND_MAX_FORCE_N, HAND_MAX_SPEED_MM_S, SLAVE_CYCLE, Session};
use super::signals;
use super::tk01::Tk01Stream;
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::{Arm, Gripper, LinkHealth, Rig, RigError, SensorStream};
use crate::safety::Limits;
use crate::sensor::{Sample, Tk01};
use crate::sync::lock;
use link::{FreshHalt, LinkGuard, check_reported};
use robot_loop::RobotLoop;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Poll the gripper every this many slave cycles while it moves.
const HAND_POLL_CYCLES: u64 = 3;

enum Cmd {
    OpenTo { width_mm: f64, speed_pct: f64 },
    Grip { force_pct: f64 },
    Halt,
    Shutdown,
}

#[derive(Debug)]
struct Shared {
    setpoint: Option<Pose>,
    measured: Pose,
    jaw_width: f64,
    jaws_busy: bool,
    /// Gripper commands issued by the caller / executed by the robot thread: a poll answered
    /// before the newest command ran must not clear `jaws_busy`.
    hand_issued: u64,
    fault: Option<String>,
    /// When the main thread last took a sample (robot-thread watchdog).
    last_sample_at: Instant,
    slave_cycles: u64,
    /// Halt-now requests the robot thread acts on at the start of its next slave cycle.
    halts: Vec<crate::halt::HaltWatch>,
    /// The same requests seen by `servo`: taken under this lock, so no set-point issued after a
    /// request reaches the robot thread.
    caller_halts: Vec<crate::halt::HaltWatch>,
}

pub struct CobottaRig {
    stream: Tk01Stream,
    shared: Arc<Mutex<Shared>>,
    tx: Sender<Cmd>,
    thread: Option<std::thread::JoinHandle<Session>>,
    /// The link watchdog and the flag that ends it.
    link_thread: Option<(std::thread::JoinHandle<()>, Arc<AtomicBool>)>,
    /// Tells the link watchdog the rig is closing (see [`LinkGuard`]).
    closing: Arc<AtomicBool>,
    _on_exit: signals::Subscription,
    stop: Arc<AtomicBool>,
    describe: String,
    closed: bool,
    /// `grasp.grip_mode = "width"`: grasps close with HandMoveA to this width, not HandMoveH.
    width_grip: Option<f64>,
}

impl CobottaRig {
    /// Open the sensors, then the session (Service_Start … ExtSpeed, CurPos), enter slave mode and
    /// start the robot thread. Installs the Ctrl-C / SIGHUP handler if none is installed.
    pub fn connect(profile: &Profile) -> Result<CobottaRig, HwError> {
        Self::connect_with(profile, profile.safety().watchdog_ms)
    }

    /// [`CobottaRig::connect`] with another sensor watchdog than the profile's (its ≤ 50 ms is
    /// for the arm; tests on a loaded machine need seconds of slack).
    pub fn connect_with(profile: &Profile, watchdog_ms: f64) -> Result<CobottaRig, HwError> {
        let cfg = profile
            .rig()
            .cobotta
            .as_ref()
            .ok_or_else(|| HwError::Profile("the profile has no [rig.cobotta] table".into()))?;
        signals::install();
        let tk = Tk01::new(profile.sensor());
        let epoch = Instant::now();
        // A dead link is reported after this long even when the arm is still (the moving case is
        // the watchdog's, much sooner).
        let link_timeout =
            Duration::from_millis(500).max(Duration::from_secs_f64(watchdog_ms * 1e-3 * 5.0));
        let stream = Tk01Stream::open_ports(&cfg.sensor_ports, cfg.baud, &tk, epoch, link_timeout)
            .map_err(|e| {
                let missing = cfg
                    .sensor_ports
                    .iter()
                    .any(|p| !std::path::Path::new(p).exists());
                let hint = if missing {
                    " (are the TK-01s plugged in, or is `ffpick sim-cobotta` running?)"
                } else {
                    ""
                };
                let e = match e {
                    RigError::Sensor(s) => s,
                    other => other.to_string(),
                };
                HwError::Sensor(format!("{e}{hint}"))
            })?;
        let timeout = Duration::from_millis(cfg.timeout_ms);
        let mut session = Session::open_capped(
            &cfg.bcap_addr,
            &cfg.controller_host,
            timeout,
            Duration::from_millis(cfg.keepalive_cap_ms),
            cfg.ext_speed_pct,
        )?;
        let lim = Limits {
            period_s: SLAVE_CYCLE.as_secs_f64(),
            ..Limits::from_profile(profile)
        };
        let start = (|| {
            let measured = session.hand_pose()?;
            check_reported(&lim, &measured).map_err(|reason| BcapError::BadReply {
                call: "Robot_Execute \"CurPos\"".into(),
                reason,
            })?;
            let width = session.hand_cur_pos()?;
            session.enter_slave()?;
            Ok::<_, BcapError>((measured, width))
        })();
        let (measured, width) = match start {
            Ok(v) => v,
            Err(e) => {
                session.teardown();
                return Err(e.into());
            }
        };
        let shared = Arc::new(Mutex::new(Shared {
            setpoint: None,
            measured,
            jaw_width: width,
            jaws_busy: false,
            hand_issued: 0,
            fault: None,
            last_sample_at: Instant::now(),
            slave_cycles: 0,
            halts: Vec::new(),
            caller_halts: Vec::new(),
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let (tx, rx) = channel();
        let watchdog = Duration::from_secs_f64(watchdog_ms * 1e-3);
        let halt = Arc::new(FreshHalt {
            addr: cfg.bcap_addr.clone(),
            controller_host: cfg.controller_host.clone(),
            timeout,
            done: Mutex::new(false),
        });
        // A forced exit (see `signals`) cuts the link: the controller halts the arm on a lost
        // connection or, at the latest, when its 400 ms WDT sees no packet.
        let on_exit = {
            let w = session.client.watch();
            signals::on_exit(move || w.cut())
        };
        let link = LinkGuard {
            watch: session.client.watch(),
            halt: halt.clone(),
            shared: shared.clone(),
            stop: stop.clone(),
            closing: Arc::new(AtomicBool::new(false)),
            done: Arc::new(AtomicBool::new(false)),
        };
        let link_done = link.done.clone();
        let closing = link.closing.clone();
        let link_thread = std::thread::Builder::new()
            .name("cobotta-link".into())
            .spawn(move || link.run())
            .map_err(|e| HwError::Net(e.to_string()))?;
        let thread = {
            let (shared, stop) = (shared.clone(), stop.clone());
            std::thread::Builder::new()
                .name("cobotta".into())
                .spawn(move || RobotLoop::new(session, shared, rx, stop, watchdog, lim, halt).run())
                .map_err(|e| HwError::Net(e.to_string()))?
        };
        Ok(CobottaRig {
            stream,
            shared,
            tx,
            thread: Some(thread),
            link_thread: Some((link_thread, link_done)),
            closing,
            _on_exit: on_exit,
            stop,
            describe: format!("COBOTTA {}", cfg.bcap_addr),
            closed: false,
            width_grip: profile.grasp().width_grip(),
        })
    }

    /// A flag that, when set, makes this rig stop safely like Ctrl-C does (without touching the
    /// process-wide signal state).
    pub fn stop_handle(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// slvMove calls sent so far.
    pub fn slave_cycles(&self) -> u64 {
        lock(&self.shared).slave_cycles
    }

    fn check(&self) -> Result<(), RigError> {
        if self.stop.load(Ordering::Relaxed) || signals::stop_requested() {
            return Err(RigError::Stopped);
        }
        if let Some(f) = &lock(&self.shared).fault {
            return Err(RigError::Robot(f.clone()));
        }
        if self.closed {
            return Err(RigError::Robot("the session is closed".into()));
        }
        Ok(())
    }

    fn send(&self, cmd: Cmd) -> Result<(), RigError> {
        self.tx
            .send(cmd)
            .map_err(|_| RigError::Robot("robot thread has ended".into()))
    }

    /// Stop the robot thread and tear the session down; returns the first teardown error.
    fn close(&mut self) -> Result<(), RigError> {
        if self.closed {
            return Ok(());
        }
        self.closed = true;
        self.closing.store(true, Ordering::SeqCst);
        let _ = self.tx.send(Cmd::Shutdown);
        let mut result = Ok(());
        if let Some(t) = self.thread.take() {
            match t.join() {
                Ok(mut session) => {
                    if let Some(e) = session.teardown() {
                        result = Err(RigError::Robot(format!("teardown: {e}")));
                    }
                }
                Err(_) => result = Err(RigError::Robot("robot thread panicked".into())),
            }
        }
        if let Some((t, done)) = self.link_thread.take() {
            done.store(true, Ordering::SeqCst);
            let _ = t.join();
        }
        self.stream.stop();
        result
    }
}

impl SensorStream for CobottaRig {
    fn next_sample(&mut self) -> Result<Sample, RigError> {
        self.check()?;
        let s = self.stream.next_sample()?;
        lock(&self.shared).last_sample_at = Instant::now();
        self.check()?;
        Ok(s)
    }

    fn link_health(&self) -> LinkHealth {
        self.stream.health()
    }
}

impl Arm for CobottaRig {
    fn servo(&mut self, target: Pose) -> Result<(), RigError> {
        self.check()?;
        let mut g = lock(&self.shared);
        if g.caller_halts
            .iter_mut()
            .fold(false, |any, w| w.take() | any)
        {
            return Err(RigError::Halted);
        }
        g.setpoint = Some(target);
        Ok(())
    }

    fn pose(&self) -> Pose {
        lock(&self.shared).measured
    }

    fn halt(&mut self) -> Result<(), RigError> {
        if self.closed {
            return Ok(());
        }
        self.send(Cmd::Halt)
    }
}

impl Gripper for CobottaRig {
    fn open_to(&mut self, width_mm: f64, speed_mm_s: f64) -> Result<(), RigError> {
        self.check()?;
        {
            let mut g = lock(&self.shared);
            g.jaws_busy = true;
            g.hand_issued += 1;
        }
        self.send(Cmd::OpenTo {
            width_mm,
            speed_pct: (speed_mm_s / HAND_MAX_SPEED_MM_S * 100.0).clamp(1.0, 100.0),
        })
    }

    /// HandMoveH has no speed argument; the controller closes at its own force-mode speed. A
    /// width-mode profile closes with HandMoveA to its grip width at `speed_mm_s` instead.
    fn grip(&mut self, force_n: f64, speed_mm_s: f64) -> Result<(), RigError> {
        if let Some(w) = self.width_grip {
            return self.open_to(w, speed_mm_s);
        }
        self.check()?;
        {
            let mut g = lock(&self.shared);
            g.jaws_busy = true;
            g.hand_issued += 1;
        }
        self.send(Cmd::Grip {
            force_pct: (force_n / HAND_MAX_FORCE_N * 100.0).clamp(1.0, 100.0),
        })
    }

    fn jaw_width(&self) -> f64 {
        lock(&self.shared).jaw_width
    }

    fn jaws_busy(&self) -> bool {
        lock(&self.shared).jaws_busy
    }
}

impl Rig for CobottaRig {
    fn describe(&self) -> String {
        self.describe.clone()
    }

    fn shutdown(&mut self) -> Result<(), RigError> {
        self.close()
    }

    /// The robot thread checks `flag` every slave cycle: a request halts the arm within one
    /// 8 ms cycle even while the caller is busy elsewhere.
    fn watch_halt(&mut self, flag: &crate::halt::HaltFlag) {
        let mut g = lock(&self.shared);
        g.halts.push(flag.watch());
        g.caller_halts.push(flag.watch());
    }
}

impl Drop for CobottaRig {
    fn drop(&mut self) {
        if let Err(e) = self.close() {
            tracing::warn!("COBOTTA shutdown on drop: {e}");
        }
    }
}
