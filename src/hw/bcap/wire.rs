//! Reading whole packets off a byte stream: the header's length tells how much to read.

use super::codec::{CodecError, Packet, packet_len};
use std::io::Read;
use std::net::TcpStream;
use std::time::{Duration, Instant};

#[derive(Debug, thiserror::Error)]
pub enum WireError {
    #[error("connection closed by the peer")]
    Closed,
    #[error("timed out waiting for data")]
    Timeout,
    #[error("i/o: {0}")]
    Io(std::io::Error),
    #[error("bad packet: {0}")]
    Codec(#[from] CodecError),
}

/// One `read` into `buf` (which must not be empty), retried when interrupted: `Some(n)` bytes
/// read, `None` when the read timed out or would block; a closed or reset connection is
/// [`WireError::Closed`].
pub fn read_some(r: &mut impl Read, buf: &mut [u8]) -> Result<Option<usize>, WireError> {
    use std::io::ErrorKind;
    loop {
        return match r.read(buf) {
            Ok(0) => Err(WireError::Closed),
            Ok(n) => Ok(Some(n)),
            Err(e) => match e.kind() {
                ErrorKind::Interrupted => continue,
                ErrorKind::WouldBlock | ErrorKind::TimedOut => Ok(None),
                ErrorKind::ConnectionReset
                | ErrorKind::ConnectionAborted
                | ErrorKind::BrokenPipe
                | ErrorKind::UnexpectedEof => Err(WireError::Closed),
                _ => Err(WireError::Io(e)),
            },
        };
    }
}

fn read_exact(r: &mut impl Read, buf: &mut [u8]) -> Result<(), WireError> {
    let mut got = 0;
    while got < buf.len() {
        got += read_some(r, &mut buf[got..])?.ok_or(WireError::Timeout)?;
    }
    Ok(())
}

/// Read and decode one packet. A bad header is reported without reading further (the stream is
/// then out of sync and the caller should drop the connection).
pub fn read_packet(r: &mut impl Read) -> Result<Packet, WireError> {
    let mut head = [0u8; 5];
    read_exact(r, &mut head)?;
    let len = packet_len(&head)?;
    let mut buf = vec![0u8; len];
    buf[..5].copy_from_slice(&head);
    read_exact(r, &mut buf[5..])?;
    Ok(Packet::decode(&buf)?)
}

/// Read and decode one packet from a socket, giving up at `deadline` however the bytes arrive: the
/// socket timeout is re-armed to the time left before every read, so a peer trickling one byte
/// per read timeout cannot stretch the wait.
pub fn read_packet_until(s: &mut TcpStream, deadline: Instant) -> Result<Packet, WireError> {
    let mut r = Until { s, deadline };
    read_packet(&mut r)
}

struct Until<'a> {
    s: &'a mut TcpStream,
    deadline: Instant,
}

impl Read for Until<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let left = self.deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(std::io::ErrorKind::TimedOut.into());
        }
        // A zero timeout means "block forever" to the OS: keep at least 1 ms.
        self.s
            .set_read_timeout(Some(left.max(Duration::from_millis(1))))?;
        self.s.read(buf)
    }
}
