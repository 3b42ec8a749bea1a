//! A blocking b-CAP client: one request at a time, serial numbers 1..=65535 (0 skipped on wrap),
//! a reply timeout per read, and S_EXECUTING keep-alives that extend the wait.

use super::codec::{Packet, Variant};
use super::wire::{WireError, read_packet};
use super::{Func, S_EXECUTING, hresult_hex, is_failure};
use std::io::Write;
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// A failed b-CAP call; every variant names the call (function and command) that failed.
#[derive(Debug, thiserror::Error)]
pub enum BcapError {
    #[error("b-CAP connect to {addr}: {reason}")]
    Connect { addr: String, reason: String },
    #[error("{call} failed: HRESULT {}", hresult_hex(*.hresult))]
    Failed { call: String, hresult: i32 },
    #[error("{call}: no reply within {ms} ms")]
    Timeout { call: String, ms: u64 },
    #[error("{call}: connection lost")]
    Closed { call: String },
    #[error("{call}: {reason}")]
    Protocol { call: String, reason: String },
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
            BcapError::Timeout { .. } | BcapError::Closed { .. } | BcapError::Protocol { .. }
        )
    }
}

pub struct BcapClient {
    stream: TcpStream,
    serial: u16,
    timeout: Duration,
    /// Set once a call timed out or the stream desynchronised: later calls fail fast.
    broken: Option<String>,
    pub keepalives: u64,
}

impl BcapClient {
    pub fn connect(addr: &str, timeout: Duration) -> Result<BcapClient, BcapError> {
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
        Ok(BcapClient {
            stream,
            serial: 1,
            timeout,
            broken: None,
            keepalives: 0,
        })
    }

    /// The serial number the next request will carry.
    pub fn next_serial(&self) -> u16 {
        self.serial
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
        let serial = self.bump_serial();
        let bytes = Packet::new(serial, func.id(), args).encode();
        if let Err(e) = self.stream.write_all(&bytes) {
            self.broken = Some(e.to_string());
            return Err(match e.kind() {
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => {
                    BcapError::Timeout {
                        call,
                        ms: self.timeout.as_millis() as u64,
                    }
                }
                _ => BcapError::Closed { call },
            });
        }
        loop {
            let reply = match read_packet(&mut self.stream) {
                Ok(p) => p,
                Err(e) => {
                    self.broken = Some(e.to_string());
                    return Err(match e {
                        WireError::Timeout => BcapError::Timeout {
                            call,
                            ms: self.timeout.as_millis() as u64,
                        },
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
                // A late answer to a request we already gave up on; not ours.
                tracing::warn!(
                    "b-CAP: skipping reply with serial {} while waiting for {serial}",
                    reply.serial
                );
                continue;
            }
            if reply.id == S_EXECUTING {
                self.keepalives += 1;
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
