//! The virtual COBOTTA: a b-CAP server for the subset ffpick speaks, backed by any [`Rig`] (the
//! physics simulation in use, a kinematic rig in tests). A stepper thread advances the backing rig
//! one sensor period at a time in real time (or `speed` × faster) and writes each finger's TK-01
//! frames to a pseudo-terminal. Like the real controller it halts the arm when its watchdog sees no
//! packet for `wdt` while in slave mode or moving, and when the connection drops. In slave mode it
//! moves from where it is to each new slvMove target over one 8 ms slave cycle of world time
//! (interpolating, as the controller does), so an 8 ms set-point stream sampled by the 5 ms
//! sensor loop does not become a jerky staircase.
//!
//! [`FaultPlan`] makes it misbehave on purpose (stall, drop the connection, answer an error
//! HRESULT) so the client's failure paths can be tested.

mod dispatch;
mod serve;
pub mod truth;

pub use dispatch::parse_move;

use super::HwError;
use super::cobotta::SLAVE_CYCLE;
use super::pty::Pty;
use super::tk01::format_frame;
use crate::pose::Pose;
use crate::rig::Rig;
use crate::trapezoid::Trapezoid;
use std::collections::VecDeque;
use std::net::{SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Robot_Move at ExtSpeed 100 % (assumption).
pub const MOVE_SPEED_MM_S: f64 = 150.0;
pub const MOVE_ACCEL_MM_S2: f64 = 1000.0;

/// Deliberate misbehaviour, counted in slvMove calls since the connection opened.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultPlan {
    /// Stop answering (and stop feeding the watchdog) after this many slvMoves.
    pub stall_after_slv_moves: Option<u64>,
    /// Close the connection after this many slvMoves.
    pub drop_after_slv_moves: Option<u64>,
    /// Answer the n-th (1-based) call whose name contains `.0` (e.g. `"slvMove"`,
    /// `"Robot_Move"`) with HRESULT `.2`.
    pub fail: Option<(String, u64, i32)>,
    /// Misbehave from the n-th slvMove on.
    pub misbehave: Option<(u64, Misbehave)>,
}

/// Ways a controller can keep a client waiting or feed it nonsense.
#[derive(Debug, Clone, PartialEq)]
pub enum Misbehave {
    /// Answer with S_EXECUTING keep-alives every 20 ms and never finish.
    KeepaliveFlood,
    /// Answer with another serial number.
    WrongSerial,
    /// Send the answer one byte every 400 ms.
    Trickle,
    /// Report this tool position (x, y, z mm, the controller's frame) in every slvMove reply.
    ReportPosition([f64; 3]),
}

/// The newest slvMove targets kept for [`VirtualCobotta::slave_targets`].
pub const SLAVE_TARGETS_KEPT: usize = 4096;
/// Log lines kept (about 80 s of slave mode at 125 calls a second).
pub const LOG_KEPT: usize = 10_000;
/// Longest log line kept, bytes (a junk packet's command string is cut).
pub const LOG_LINE_CHARS: usize = 120;

#[derive(Debug, Clone)]
pub struct Options {
    /// Time scale: 1.0 is real time; 4.0 runs the world four times faster.
    pub speed: f64,
    pub wdt: Duration,
    pub faults: FaultPlan,
    /// Run the stepper at real-time priority (see [`crate::hw::realtime`]): for a light backing
    /// (kinematic), so that its frames keep time on a busy host and only the client can be late.
    pub realtime: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            speed: 1.0,
            wdt: Duration::from_millis(400),
            faults: FaultPlan::default(),
            realtime: false,
        }
    }
}

struct Plan {
    from: Pose,
    to: Pose,
    profile: Trapezoid,
    dist: f64,
    t: f64,
}

#[derive(Debug, Clone, Copy)]
struct SlaveTarget {
    from: Pose,
    to: Pose,
    at: f64,
}

impl SlaveTarget {
    fn at_time(&self, t: f64) -> Pose {
        let f = ((t - self.at) / SLAVE_CYCLE.as_secs_f64()).clamp(0.0, 1.0);
        self.from.lerp(&self.to, f)
    }
}

struct State {
    rig: Box<dyn Rig>,
    motor: bool,
    armed: bool,
    slave: bool,
    /// Slave mode: the controller moves from `from` to the newest slvMove target over one
    /// 8 ms slave cycle starting at sim time `at` (it interpolates; it does not jump).
    setpoint: Option<SlaveTarget>,
    plan: Option<Plan>,
    ext_speed: f64,
    last_packet: Instant,
    /// An error stop (watchdog or lost link); cleared by ManualResetPreparation or reconnect.
    error_stop: bool,
    /// Newest events, at most [`LOG_KEPT`], each at most [`LOG_LINE_CHARS`] characters.
    log: VecDeque<String>,
    /// The connection that holds the arm (TakeArm); only it may move it.
    owner: Option<u64>,
    /// A Robot_Move whose plan a halt cut short (its caller gets an error, not success).
    plan_aborted: bool,
    /// Newest slvMove targets (ffpick hand poses), at most [`SLAVE_TARGETS_KEPT`].
    slave_targets: std::collections::VecDeque<Pose>,
    samples: u64,
    period_s: f64,
    lateness: Lateness,
}

/// How far the virtual COBOTTA's world fell behind real time. The stepper never bursts to catch
/// up (a reader would only see the newest frame of a burst): time it could not keep is given up,
/// the world slows, and the TK-01 frames pause. A client's sensor watchdog that trips while
/// `worst_gap_ms` here is under its limit was the client's own lateness, not the server's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lateness {
    /// Times the stepper was more than one sensor period late and gave the time up.
    pub slips: u64,
    /// Real time given up in all, ms (the world is this far behind the wall clock, × speed).
    pub behind_ms: f64,
    /// The longest single slip, ms.
    pub worst_slip_ms: f64,
    /// The longest real-time gap between two frames written, ms.
    pub worst_gap_ms: f64,
    /// Frames written more than twice the sensor period after the previous one.
    pub long_gaps: u64,
}

impl std::fmt::Display for Lateness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} slips, {:.1} ms behind real time in all, worst slip {:.1} ms; longest frame gap \
             {:.1} ms, {} gaps over two periods",
            self.slips, self.behind_ms, self.worst_slip_ms, self.worst_gap_ms, self.long_gaps
        )
    }
}

/// A slip this long (in sensor periods) is logged: two of them can trip a 20 ms watchdog.
const LOGGED_SLIP_PERIODS: f64 = 2.0;

impl State {
    /// Log an event, bounded in line length and count (the oldest lines go first).
    fn note(&mut self, line: impl Into<String>) {
        let mut line = line.into();
        if line.len() > LOG_LINE_CHARS {
            let mut cut = LOG_LINE_CHARS;
            while !line.is_char_boundary(cut) {
                cut -= 1;
            }
            line.truncate(cut);
            line.push('…');
        }
        if self.log.len() >= LOG_KEPT {
            self.log.pop_front();
        }
        self.log.push_back(line);
    }

    fn halt(&mut self, why: &str) {
        let _ = self.rig.halt();
        self.setpoint = None;
        if self.plan.take().is_some() {
            self.plan_aborted = true;
        }
        self.note(format!("halt: {why}"));
        tracing::info!("virtual COBOTTA: halt ({why})");
    }
}

/// A running virtual COBOTTA.
pub struct VirtualCobotta {
    state: Arc<Mutex<State>>,
    stop: Arc<AtomicBool>,
    addr: SocketAddr,
    pty_paths: [PathBuf; 2],
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl VirtualCobotta {
    /// Serve on `listener`, backed by `rig`. `period_s` is the sensor period.
    pub fn start(
        listener: TcpListener,
        rig: Box<dyn Rig>,
        period_s: f64,
        opts: Options,
    ) -> Result<VirtualCobotta, HwError> {
        let addr = listener
            .local_addr()
            .map_err(|e| HwError::Net(e.to_string()))?;
        let ptys = [Pty::open()?, Pty::open()?];
        let pty_paths = [ptys[0].path.clone(), ptys[1].path.clone()];
        let state = Arc::new(Mutex::new(State {
            rig,
            motor: false,
            armed: false,
            slave: false,
            setpoint: None,
            plan: None,
            ext_speed: 100.0,
            last_packet: Instant::now(),
            error_stop: false,
            log: VecDeque::new(),
            owner: None,
            plan_aborted: false,
            slave_targets: std::collections::VecDeque::new(),
            samples: 0,
            period_s,
            lateness: Lateness::default(),
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        {
            let (state, stop, opts) = (state.clone(), stop.clone(), opts.clone());
            threads.push(
                std::thread::Builder::new()
                    .name("vcobotta-step".into())
                    .spawn(move || stepper(state, ptys, period_s, opts, stop))
                    .map_err(|e| HwError::Net(e.to_string()))?,
            );
        }
        {
            let (state, stop) = (state.clone(), stop.clone());
            listener
                .set_nonblocking(true)
                .map_err(|e| HwError::Net(e.to_string()))?;
            threads.push(
                std::thread::Builder::new()
                    .name("vcobotta-net".into())
                    .spawn(move || serve::acceptor(listener, state, opts, stop))
                    .map_err(|e| HwError::Net(e.to_string()))?,
            );
        }
        Ok(VirtualCobotta {
            state,
            stop,
            addr,
            pty_paths,
            threads,
        })
    }

    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The two TK-01 pseudo-terminals (finger 1, finger 2).
    pub fn pty_paths(&self) -> &[PathBuf; 2] {
        &self.pty_paths
    }

    /// Events so far: every call served (`Robot_Execute "slvMove"`), halts and their reasons.
    pub fn log(&self) -> Vec<String> {
        self.state
            .lock()
            .map(|s| s.log.iter().cloned().collect())
            .unwrap_or_default()
    }

    /// The newest slvMove targets (ffpick hand poses), oldest first.
    pub fn slave_targets(&self) -> Vec<Pose> {
        self.state
            .lock()
            .map(|s| s.slave_targets.iter().copied().collect())
            .unwrap_or_default()
    }

    /// The side channel to the world's truth (a real controller has none): see [`truth`].
    pub fn truth_channel(&self) -> truth::TruthChannel {
        truth::TruthChannel {
            state: self.state.clone(),
        }
    }

    /// How far the world has fallen behind real time so far.
    pub fn lateness(&self) -> Lateness {
        self.state.lock().map(|s| s.lateness).unwrap_or_default()
    }

    /// Sensor samples produced so far.
    pub fn samples(&self) -> u64 {
        self.state.lock().map(|s| s.samples).unwrap_or(0)
    }

    /// Run `f` on the backing rig (tests read its pose or ground truth).
    pub fn with_rig<T>(&self, f: impl FnOnce(&mut dyn Rig) -> T) -> Option<T> {
        self.state.lock().ok().map(|mut s| f(s.rig.as_mut()))
    }

    pub fn is_stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    pub fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for VirtualCobotta {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn stepper(
    state: Arc<Mutex<State>>,
    mut ptys: [Pty; 2],
    period_s: f64,
    opts: Options,
    stop: Arc<AtomicBool>,
) {
    if opts.realtime {
        let _ = super::realtime::raise_current_thread("virtual COBOTTA stepper");
    }
    let tick = Duration::from_secs_f64(period_s / opts.speed.max(1e-3));
    let wdt = opts.wdt.div_f64(opts.speed.max(1e-3));
    let mut next = Instant::now();
    let mut last_frame: Option<Instant> = None;
    while !stop.load(Ordering::Relaxed) {
        {
            let Ok(mut s) = state.lock() else { return };
            let moving = s.plan.is_some() || s.slave;
            if moving && !s.error_stop && s.last_packet.elapsed() > wdt {
                s.error_stop = true;
                s.slave = false;
                s.halt("watchdog: no b-CAP packet within WDT");
            }
            let now = s.samples as f64 * period_s;
            let mut target = s.setpoint.map(|sp| sp.at_time(now));
            if let Some(plan) = &mut s.plan {
                plan.t += period_s;
                let f = if plan.dist > 0.0 {
                    (plan.profile.position(plan.t) / plan.dist).min(1.0)
                } else {
                    1.0
                };
                target = Some(plan.from.lerp(&plan.to, f));
                if f >= 1.0 {
                    s.plan = None;
                }
            }
            if let Some(t) = target
                && let Err(e) = s.rig.servo(t)
            {
                s.halt(&format!("backing rig refused the set-point: {e}"));
            }
            match s.rig.next_sample() {
                Ok(sample) => {
                    s.samples += 1;
                    let now = Instant::now();
                    if let Some(gap) = last_frame.map(|t| now - t) {
                        let l = &mut s.lateness;
                        l.worst_gap_ms = l.worst_gap_ms.max(gap.as_secs_f64() * 1e3);
                        if gap > tick * 2 {
                            l.long_gaps += 1;
                        }
                    }
                    last_frame = Some(now);
                    drop(s);
                    for (i, pty) in ptys.iter_mut().enumerate() {
                        pty.send(format_frame(&sample.fingers[i]).as_bytes());
                    }
                }
                Err(e) => {
                    s.halt(&format!("backing rig failed: {e}"));
                }
            }
        }
        next += tick;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else if now - next > tick {
            // Behind (descheduled, or the world is slower than real time): do not burst to catch
            // up — the reader would only see the newest frame of a burst. The world slows instead.
            note_slip(&state, now - next, tick);
            next = now;
        }
    }
}

/// Count a slip of `late` real time (and log a long one, with the world time it happened at).
fn note_slip(state: &Mutex<State>, late: Duration, tick: Duration) {
    let Ok(mut s) = state.lock() else { return };
    let ms = late.as_secs_f64() * 1e3;
    let world_s = s.samples as f64 * s.period_s;
    let l = &mut s.lateness;
    l.slips += 1;
    l.behind_ms += ms;
    l.worst_slip_ms = l.worst_slip_ms.max(ms);
    let (slips, behind) = (l.slips, l.behind_ms);
    if late.as_secs_f64() >= LOGGED_SLIP_PERIODS * tick.as_secs_f64() {
        let line = format!(
            "late: physics fell {ms:.1} ms behind real time at world {world_s:.3} s \
             (slip {slips}, {behind:.1} ms in all)"
        );
        tracing::warn!("virtual COBOTTA: {line}");
        s.note(line);
    }
}
