//! TK-01 over serial. The research sensor's own frame format is not public, so ffpick defines one
//! (profile `rig.cobotta.frame = "csv"`): one ASCII line per 5 ms sample, `t1,t2,d\n` in degrees,
//! degrees and millimetres (`\r\n` accepted), one port per finger. Frames are timestamped on
//! arrival with the host's monotonic clock. Malformed, truncated and out-of-range frames are
//! counted and dropped; the counters reach [`LinkHealth`].

use crate::rig::{LinkHealth, RigError};
use crate::sensor::{FingerReading, Sample, Tk01};
use std::io::Read;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Longest accepted line; anything longer is garbage (a lost newline joined two frames).
pub const MAX_LINE: usize = 64;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    #[error("malformed frame {0:?}")]
    Malformed(String),
    #[error("frame out of range {0:?}")]
    OutOfRange(String),
}

/// Parse one line (without its newline) as `t1,t2,d`.
pub fn parse_frame(line: &[u8], tk: &Tk01) -> Result<FingerReading, FrameError> {
    let text = std::str::from_utf8(line)
        .map_err(|_| FrameError::Malformed(String::from_utf8_lossy(line).into_owned()))?;
    let text = text.trim_end_matches('\r');
    let bad = || FrameError::Malformed(text.chars().take(MAX_LINE).collect());
    let mut it = text.split(',');
    let mut next = || -> Result<f64, FrameError> {
        let f = it.next().ok_or_else(bad)?.trim();
        // Rust's parser accepts "inf"/"nan"; a sensor never sends those.
        if f.is_empty()
            || !f
                .bytes()
                .all(|b| b.is_ascii_digit() || b"+-.eE".contains(&b))
        {
            return Err(bad());
        }
        f.parse::<f64>().map_err(|_| bad())
    };
    let r = FingerReading {
        t1: next()?,
        t2: next()?,
        d: next()?,
    };
    if it.next().is_some() {
        return Err(bad());
    }
    if !tk.in_range(&r) {
        return Err(FrameError::OutOfRange(text.to_string()));
    }
    Ok(r)
}

/// Format one frame the way [`parse_frame`] reads it (used by the virtual COBOTTA).
pub fn format_frame(r: &FingerReading) -> String {
    format!("{:.2},{:.2},{:.3}\n", r.t1, r.t2, r.d)
}

/// Saturation bits in [`crate::sensor::CHANNELS`] order: a reading at either end of its range
/// (the sensor clamps there, so the true value may lie beyond).
pub fn saturation_mask(tk: &Tk01, r: &[FingerReading; 2]) -> u8 {
    let c = &tk.cfg;
    let tilt = |v: f64| v.abs() >= c.tilt_range_deg - 1e-9;
    let dep = |v: f64| v <= c.depression_min_mm + 1e-9 || v >= c.depression_max_mm - 1e-9;
    let bits = [
        tilt(r[0].t1),
        tilt(r[1].t1),
        tilt(r[0].t2),
        tilt(r[1].t2),
        dep(r[0].d),
        dep(r[1].d),
    ];
    bits.iter()
        .enumerate()
        .fold(0, |m, (i, b)| m | ((*b as u8) << i))
}

/// Splits a byte stream into lines. The bytes before the first newline after (re)opening are a
/// partial frame and are skipped, not counted.
#[derive(Debug, Default)]
pub struct LineFramer {
    buf: Vec<u8>,
    synced: bool,
    overflow: bool,
}

/// What the framer produced for one line.
#[derive(Debug, PartialEq)]
pub enum Line {
    Frame(Vec<u8>),
    /// Longer than [`MAX_LINE`]: counted as malformed.
    TooLong,
}

impl LineFramer {
    pub fn new() -> LineFramer {
        LineFramer::default()
    }

    /// Feed bytes; completed lines are passed to `out`.
    pub fn push(&mut self, bytes: &[u8], mut out: impl FnMut(Line)) {
        for &b in bytes {
            if b == b'\n' {
                if !self.synced {
                    self.synced = true;
                } else if self.overflow {
                    out(Line::TooLong);
                } else {
                    out(Line::Frame(std::mem::take(&mut self.buf)));
                }
                self.buf.clear();
                self.overflow = false;
            } else if self.synced {
                if self.buf.len() >= MAX_LINE {
                    self.overflow = true;
                } else {
                    self.buf.push(b);
                }
            }
        }
    }
}

/// Newest frame of one finger and the counters of its port.
#[derive(Debug, Default, Clone)]
struct FingerSlot {
    latest: Option<(FingerReading, f64)>,
    /// Frames received since the stream last consumed this finger.
    fresh: u64,
    ok: u64,
    malformed: u64,
    out_of_range: u64,
    /// Good frames overwritten before the stream consumed them.
    dropped: u64,
}

#[derive(Debug, Default)]
struct Shared {
    fingers: [FingerSlot; 2],
}

/// Period statistics of the paired stream.
#[derive(Debug, Default)]
struct Timing {
    first_t: Option<f64>,
    last_t: Option<f64>,
    count: u64,
    periods_ms: Vec<f64>,
    missed: u64,
}

const JITTER_WINDOW: usize = 2000;

/// Both fingers' serial links, paired into [`Sample`]s. One reader thread per port.
pub struct Tk01Stream {
    shared: Arc<(Mutex<Shared>, Condvar)>,
    stop: Arc<AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
    epoch: Instant,
    seq: u64,
    tk: Tk01,
    period_ms: f64,
    /// How long `next_sample` waits for a frame pair before reporting a dead link.
    pub link_timeout: Duration,
    timing: Timing,
}

impl Tk01Stream {
    /// Start reading from any two byte sources (serial ports in use, anything `Read` in tests).
    /// Readers should have a short read timeout so the threads notice `stop`.
    pub fn start(
        readers: [Box<dyn Read + Send>; 2],
        tk: &Tk01,
        epoch: Instant,
        link_timeout: Duration,
    ) -> Tk01Stream {
        let shared = Arc::new((Mutex::new(Shared::default()), Condvar::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        for (i, r) in readers.into_iter().enumerate() {
            let (shared, stop, tk) = (shared.clone(), stop.clone(), tk.clone());
            threads.push(
                std::thread::Builder::new()
                    .name(format!("tk01-{}", i + 1))
                    .spawn(move || {
                        let _ = super::realtime::raise_current_thread("TK-01 reader");
                        reader_loop(i, r, tk, epoch, shared, stop)
                    })
                    .expect("spawn a thread"),
            );
        }
        Tk01Stream {
            shared,
            stop,
            threads,
            epoch,
            seq: 0,
            tk: tk.clone(),
            period_ms: tk.cfg.period_ms,
            link_timeout,
            timing: Timing::default(),
        }
    }

    /// Open the two serial ports of a profile.
    pub fn open_ports(
        ports: &[String; 2],
        baud: u32,
        tk: &Tk01,
        epoch: Instant,
        link_timeout: Duration,
    ) -> Result<Tk01Stream, RigError> {
        let mut readers: Vec<Box<dyn Read + Send>> = Vec::new();
        for p in ports {
            let port = serialport::new(p, baud)
                .timeout(Duration::from_millis(20))
                .open()
                .map_err(|e| RigError::Sensor(format!("open {p}: {e}")))?;
            // Frames queued before we opened are stale.
            let _ = port.clear(serialport::ClearBuffer::Input);
            readers.push(Box::new(port));
        }
        let [a, b]: [Box<dyn Read + Send>; 2] = readers
            .try_into()
            .map_err(|_| RigError::Sensor("two ports expected".into()))?;
        Ok(Tk01Stream::start([a, b], tk, epoch, link_timeout))
    }

    /// Block until both fingers have a fresh frame; the sample time is the later arrival.
    pub fn next_sample(&mut self) -> Result<Sample, RigError> {
        let (lock, cv) = &*self.shared;
        let deadline = Instant::now() + self.link_timeout;
        let mut g = lock
            .lock()
            .map_err(|_| RigError::Sensor("poisoned".into()))?;
        loop {
            if g.fingers.iter().all(|f| f.fresh > 0) {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                let which: Vec<String> = g
                    .fingers
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| f.fresh == 0)
                    .map(|(i, _)| (i + 1).to_string())
                    .collect();
                return Err(RigError::Sensor(format!(
                    "no TK-01 frame from finger {} for {} ms",
                    which.join(" and "),
                    self.link_timeout.as_millis()
                )));
            }
            g = cv
                .wait_timeout(g, deadline - now)
                .map_err(|_| RigError::Sensor("poisoned".into()))?
                .0;
        }
        let mut readings = [FingerReading::default(); 2];
        let mut t: f64 = 0.0;
        for (i, f) in g.fingers.iter_mut().enumerate() {
            f.dropped += f.fresh - 1;
            f.fresh = 0;
            let (r, at) = f.latest.unwrap_or_default();
            readings[i] = r;
            t = t.max(at);
        }
        drop(g);
        let sample = Sample {
            seq: self.seq,
            t,
            fingers: readings,
            saturated: saturation_mask(&self.tk, &readings),
        };
        self.seq += 1;
        self.note_timing(t);
        Ok(sample)
    }

    fn note_timing(&mut self, t: f64) {
        let tm = &mut self.timing;
        tm.first_t.get_or_insert(t);
        if let Some(last) = tm.last_t {
            let p = (t - last) * 1e3;
            if p > 1.5 * self.period_ms {
                tm.missed += 1;
            }
            if tm.periods_ms.len() == JITTER_WINDOW {
                tm.periods_ms.remove(0);
            }
            tm.periods_ms.push(p);
        }
        tm.last_t = Some(t);
        tm.count += 1;
    }

    pub fn health(&self) -> LinkHealth {
        let g = crate::sync::lock(&self.shared.0);
        let sum = |f: fn(&FingerSlot) -> u64| g.fingers.iter().map(f).sum::<u64>();
        let tm = &self.timing;
        let rate_hz = match (tm.first_t, tm.last_t) {
            (Some(a), Some(b)) if b > a => (tm.count - 1) as f64 / (b - a),
            _ => 0.0,
        };
        let mut jit: Vec<f64> = tm
            .periods_ms
            .iter()
            .map(|p| (p - self.period_ms).abs())
            .collect();
        jit.sort_by(f64::total_cmp);
        let pct = |q: f64| {
            if jit.is_empty() {
                0.0
            } else {
                jit[((jit.len() - 1) as f64 * q).round() as usize]
            }
        };
        LinkHealth {
            frames_ok: sum(|f| f.ok),
            frames_malformed: sum(|f| f.malformed),
            frames_out_of_range: sum(|f| f.out_of_range),
            frames_dropped: sum(|f| f.dropped),
            rate_hz,
            jitter_p50_ms: pct(0.5),
            jitter_p99_ms: pct(0.99),
            jitter_max_ms: jit.last().copied().unwrap_or(0.0),
            missed_cycles: tm.missed,
        }
    }

    /// Host time of the stream, s since the rig's epoch.
    pub fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for Tk01Stream {
    fn drop(&mut self) {
        self.stop();
    }
}

fn reader_loop(
    finger: usize,
    mut r: Box<dyn Read + Send>,
    tk: Tk01,
    epoch: Instant,
    shared: Arc<(Mutex<Shared>, Condvar)>,
    stop: Arc<AtomicBool>,
) {
    let mut framer = LineFramer::new();
    let mut buf = [0u8; 256];
    let (lock, cv) = &*shared;
    while !stop.load(Ordering::Relaxed) {
        let n = match r.read(&mut buf) {
            Ok(0) => {
                // EOF: a pty whose writer went away reads 0; wait and retry, the watchdog decides.
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::WouldBlock
                        | std::io::ErrorKind::Interrupted
                ) =>
            {
                continue;
            }
            Err(e) => {
                // EIO: the other side of a pty closed; keep trying (it may come back) but slowly.
                tracing::debug!("TK-01 finger {}: read: {e}", finger + 1);
                std::thread::sleep(Duration::from_millis(5));
                continue;
            }
        };
        let t = epoch.elapsed().as_secs_f64();
        let Ok(mut g) = lock.lock() else { return };
        let slot = &mut g.fingers[finger];
        framer.push(&buf[..n], |line| match line {
            Line::TooLong => slot.malformed += 1,
            Line::Frame(bytes) => match parse_frame(&bytes, &tk) {
                Ok(reading) => {
                    slot.ok += 1;
                    slot.fresh += 1;
                    slot.latest = Some((reading, t));
                }
                Err(FrameError::Malformed(_)) => slot.malformed += 1,
                Err(FrameError::OutOfRange(_)) => slot.out_of_range += 1,
            },
        });
        drop(g);
        cv.notify_all();
    }
}
