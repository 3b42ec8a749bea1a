//! A blocking b-CAP client: one request at a time, serial numbers 1..=65535 (0 skipped on wrap).
//!
//! Every call has a deadline: the reply must arrive within `timeout` of the request, however its
//! bytes trickle in. An S_EXECUTING keep-alive moves the deadline to `timeout` after itself, but
//! never past `keepalive_cap` after the request. Any failure of the link (timeout, lost
//! connection, garbage, a reply with another serial number) makes the client unusable: the stream
//! is out of sync, and the caller is expected to halt the arm another way
//! ([`crate::hw::cobotta::halt_on_fresh_connection`]) and tear down. A [`LinkWatch`] lets another
//! thread see a call overrun its deadline and cut the socket, so no thread can stay blocked on a
//! wedged peer.

use super::codec::{Packet, Variant};
use super::wire::{WireError, read_packet_until};
use super::{Func, S_EXECUTING, hresult_hex, is_failure};
use std::io::Write;
use std::net::{TcpStream, ToSocketAddrs};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A failed b-CAP call; every variant names the call (function and command) that failed.
#[derive(Debug, thiserror::Error)]
pub enum BcapError {
    #[error("b-CAP connect to {addr}: {reason}")]
    Connect { addr: String, reason: String },
    #[error("{call} failed: HRESULT {}", hresult_hex(*.hresult))]
    Failed { call: String, hresult: i32 },
    #[error("{call}: no reply within {ms} ms")]
    Timeout { call: String, ms: u64 },
    #[error("{call}: still executing after {ms} ms of keep-alives (the cap)")]
    KeepaliveCap { call: String, ms: u64 },
    #[error("{call}: connection lost")]
    Closed { call: String },
    #[error("{call}: {reason}")]
    Protocol { call: String, reason: String },
    /// A well-formed reply whose content is unusable (the link itself is still in sync).
    #[error("{call}: {reason}")]
    BadReply { call: String, reason: String },
}

impl BcapError {
    pub fn hresult(&self) -> Option<i32> {
        match self {
            BcapError::Failed { hresult, .. } => Some(*hresult),
            _ => None,
        }
    }

    /// True when the link itself is gone or unusable (no point sending more, e.g. a halt).
    pub fn link_dead(&self) -> bool {
        matches!(
            self,
            BcapError::Timeout { .. }
                | BcapError::KeepaliveCap { .. }
                | BcapError::Closed { .. }
                | BcapError::Protocol { .. }
        )
    }
}

/// Shared view of a client's call in flight, for a watchdog on another thread.
#[derive(Debug)]
pub struct LinkWatch {
    epoch: Instant,
    /// Deadline of the call in flight, µs after `epoch` (+1 so that 0 means idle).
    deadline_us: AtomicU64,
    /// When the call in flight was sent, µs after `epoch` (+1).
    since_us: AtomicU64,
    stream: TcpStream,
    cut: AtomicBool,
}

impl LinkWatch {
    fn us(&self, t: Instant) -> u64 {
        t.saturating_duration_since(self.epoch).as_micros() as u64 + 1
    }
    fn at(&self, us: u64) -> Option<Instant> {
        (us != 0).then(|| self.epoch + Duration::from_micros(us - 1))
    }

    /// How long past its deadline the call in flight is (None when idle or in time).
    pub fn overdue(&self) -> Option<Duration> {
        let d = self.at(self.deadline_us.load(Ordering::SeqCst))?;
        Instant::now().checked_duration_since(d)
    }

    /// How long the call in flight has been running (None when idle).
    pub fn busy_for(&self) -> Option<Duration> {
        let t = self.at(self.since_us.load(Ordering::SeqCst))?;
        Some(t.elapsed())
    }

    /// Shut the socket down both ways: a read or write blocked on it returns at once.
    pub fn cut(&self) {
        self.cut.store(true, Ordering::SeqCst);
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
    }

    pub fn was_cut(&self) -> bool {
        self.cut.load(Ordering::SeqCst)
    }
}

pub struct BcapClient {
    stream: TcpStream,
    addr: String,
    serial: u16,
    timeout: Duration,
    keepalive_cap: Duration,
    /// No call may run past this (a sequence with an overall budget, e.g. an emergency halt).
    outer_deadline: Option<Instant>,
    /// Set once a call timed out or the stream desynchronised: later calls fail fast.
    broken: Option<String>,
    watch: Arc<LinkWatch>,
    pub keepalives: u64,
}

impl BcapClient {
    /// Connect with `timeout` as the reply deadline and a keep-alive cap of 10 × `timeout`.
    pub fn connect(addr: &str, timeout: Duration) -> Result<BcapClient, BcapError> {
        Self::connect_capped(addr, timeout, timeout * 10)
    }

    /// Connect with a reply deadline of `timeout` and keep-alives capped at `keepalive_cap`.
    pub fn connect_capped(
        addr: &str,
        timeout: Duration,
        keepalive_cap: Duration,
    ) -> Result<BcapClient, BcapError> {
        let err = |reason: String| BcapError::Connect {
            addr: addr.to_string(),
            reason,
        };
        let sock = addr
            .to_socket_addrs()
            .map_err(|e| err(e.to_string()))?
            .next()
            .ok_or_else(|| err("no address".into()))?;
        let stream = TcpStream::connect_timeout(&sock, timeout.max(Duration::from_millis(100)))
            .map_err(|e| err(e.to_string()))?;
        stream.set_nodelay(true).map_err(|e| err(e.to_string()))?;
        stream
            .set_read_timeout(Some(timeout))
            .map_err(|e| err(e.to_string()))?;
        stream
            .set_write_timeout(Some(timeout))
            .map_err(|e| err(e.to_string()))?;
        let watch = Arc::new(LinkWatch {
            epoch: Instant::now(),
            deadline_us: AtomicU64::new(0),
            since_us: AtomicU64::new(0),
            stream: stream.try_clone().map_err(|e| err(e.to_string()))?,
            cut: AtomicBool::new(false),
        });
        Ok(BcapClient {
            stream,
            addr: addr.to_string(),
            serial: 1,
            timeout,
            keepalive_cap: keepalive_cap.max(timeout),
            outer_deadline: None,
            broken: None,
            watch,
            keepalives: 0,
        })
    }

    pub fn addr(&self) -> &str {
        &self.addr
    }

    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// The handle a watchdog thread uses to see this client's call in flight and cut it.
    pub fn watch(&self) -> Arc<LinkWatch> {
        self.watch.clone()
    }

    /// Bound every later call by `deadline` as well.
    pub fn set_outer_deadline(&mut self, deadline: Option<Instant>) {
        self.outer_deadline = deadline;
    }

    /// Why the link is unusable, if it is.
    pub fn broken(&self) -> Option<&str> {
        self.broken.as_deref()
    }

    /// Set the next serial number (0 is not a valid serial and becomes 1).
    pub fn set_next_serial(&mut self, serial: u16) {
        self.serial = serial.max(1);
    }

    fn bump_serial(&mut self) -> u16 {
        let s = self.serial;
        self.serial = if s == u16::MAX { 1 } else { s + 1 };
        s
    }

    fn clip(&self, t: Instant) -> Instant {
        self.outer_deadline.map_or(t, |o| t.min(o))
    }

    fn arm(&self, deadline: Instant) {
        self.watch
            .deadline_us
            .store(self.watch.us(deadline), Ordering::SeqCst);
    }

    /// Call `func`; `what` names the call in errors (e.g. `Robot_Execute "slvMove"`).
    pub fn call(
        &mut self,
        func: Func,
        what: &str,
        args: Vec<Variant>,
    ) -> Result<Vec<Variant>, BcapError> {
        let call = if what.is_empty() {
            func.name().to_string()
        } else {
            format!("{} {what}", func.name())
        };
        if let Some(why) = &self.broken {
            return Err(BcapError::Protocol {
                call,
                reason: format!("link unusable after an earlier failure ({why})"),
            });
        }
        let sent = Instant::now();
        self.watch
            .since_us
            .store(self.watch.us(sent), Ordering::SeqCst);
        let r = self.exchange(func, &call, args, sent);
        self.watch.deadline_us.store(0, Ordering::SeqCst);
        self.watch.since_us.store(0, Ordering::SeqCst);
        if let Err(e) = &r
            && e.link_dead()
        {
            self.broken.get_or_insert_with(|| e.to_string());
        }
        r
    }

    fn exchange(
        &mut self,
        func: Func,
        call: &str,
        args: Vec<Variant>,
        sent: Instant,
    ) -> Result<Vec<Variant>, BcapError> {
        let call = call.to_string();
        let cap = self.clip(sent + self.keepalive_cap);
        let mut deadline = self.clip(sent + self.timeout);
        let ms = |d: Duration| d.as_millis() as u64;
        let timeout = |call: String, deadline: Instant| BcapError::Timeout {
            call,
            ms: ms(deadline.saturating_duration_since(sent)),
        };
        self.arm(deadline);
        let serial = self.bump_serial();
        let bytes = Packet::new(serial, func.id(), args).encode();
        if let Err(e) = self.stream.write_all(&bytes) {
            return Err(match e.kind() {
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => {
                    timeout(call, deadline)
                }
                _ => BcapError::Closed { call },
            });
        }
        let mut kept_alive = false;
        loop {
            let reply = match read_packet_until(&mut self.stream, deadline) {
                Ok(p) => p,
                Err(WireError::Timeout) if kept_alive && deadline >= cap => {
                    return Err(BcapError::KeepaliveCap {
                        call,
                        ms: ms(cap.saturating_duration_since(sent)),
                    });
                }
                Err(e) => {
                    return Err(match e {
                        WireError::Timeout => timeout(call, deadline),
                        WireError::Closed => BcapError::Closed { call },
                        WireError::Io(e) => BcapError::Protocol {
                            call,
                            reason: e.to_string(),
                        },
                        WireError::Codec(e) => BcapError::Protocol {
                            call,
                            reason: format!("bad reply: {e}"),
                        },
                    });
                }
            };
            if reply.serial != serial {
                // One request at a time and no reuse after a failure: any other serial is a
                // confused or hostile peer, not a late answer.
                return Err(BcapError::Protocol {
                    call,
                    reason: format!(
                        "reply carries serial {} but the request was {serial}",
                        reply.serial
                    ),
                });
            }
            if reply.id == S_EXECUTING {
                self.keepalives += 1;
                kept_alive = true;
                if Instant::now() >= cap {
                    return Err(BcapError::KeepaliveCap {
                        call,
                        ms: ms(cap.saturating_duration_since(sent)),
                    });
                }
                deadline = (Instant::now() + self.timeout).min(cap);
                self.arm(deadline);
                continue;
            }
            if is_failure(reply.id) {
                return Err(BcapError::Failed {
                    call,
                    hresult: reply.id,
                });
            }
            return Ok(reply.args);
        }
    }

    /// Close the socket now (both directions).
    pub fn close(&mut self) {
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
        self.broken.get_or_insert_with(|| "closed".into());
    }
}
