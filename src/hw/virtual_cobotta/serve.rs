//! The virtual COBOTTA's network side: an acceptor, one thread per client (a few at most), and
//! the per-client loop that applies the fault plan and dispatches calls.
//!
//! Like the controller it serves several clients, but only the one holding the arm (TakeArm)
//! may move it; any client may halt it. A client that does not read is dropped after a write
//! timeout, one that sends nothing after an idle timeout; partial packets are kept across read
//! timeouts.

use super::dispatch::{call_name, dispatch};
use super::{Misbehave, Options, SLAVE_TARGETS_KEPT, State};
use crate::hw::bcap::codec::{CodecError, Packet, Variant, packet_len};
use crate::hw::bcap::wire::{WireError, read_some};
use crate::hw::bcap::{E_FAIL, E_INVALID_STATE, Func, S_EXECUTING, S_OK};
use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Clients served at once; more are refused (connection closed at once, logged).
pub const MAX_CLIENTS: usize = 4;
/// A client that takes no bytes for this long is dropped (it blocks nobody meanwhile).
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(1);
/// A client that sends no packet for this long is dropped.
pub const IDLE_TIMEOUT: Duration = Duration::from_secs(30);

pub(super) fn acceptor(
    listener: TcpListener,
    state: Arc<Mutex<State>>,
    opts: Options,
    stop: Arc<AtomicBool>,
) {
    let active = Arc::new(AtomicUsize::new(0));
    let mut clients: Vec<std::thread::JoinHandle<()>> = Vec::new();
    let mut next_id = 1u64;
    while !stop.load(Ordering::Relaxed) {
        clients.retain(|c| !c.is_finished());
        match listener.accept() {
            Ok((stream, peer)) => {
                if active.load(Ordering::SeqCst) >= MAX_CLIENTS {
                    if let Ok(mut s) = state.lock() {
                        s.note(format!(
                            "refused client {peer}: {MAX_CLIENTS} already connected"
                        ));
                    }
                    let _ = stream.shutdown(std::net::Shutdown::Both);
                    continue;
                }
                tracing::info!("virtual COBOTTA: client {peer}");
                let id = next_id;
                next_id += 1;
                active.fetch_add(1, Ordering::SeqCst);
                let (state, opts, stop, mine) =
                    (state.clone(), opts.clone(), stop.clone(), active.clone());
                let spawned = std::thread::Builder::new()
                    .name(format!("vcobotta-client-{id}"))
                    .spawn(move || {
                        serve(stream, id, &state, &opts, &stop);
                        disconnected(&state, id);
                        mine.fetch_sub(1, Ordering::SeqCst);
                    });
                match spawned {
                    Ok(h) => clients.push(h),
                    Err(e) => {
                        tracing::warn!("virtual COBOTTA: no thread for a client: {e}");
                        active.fetch_sub(1, Ordering::SeqCst);
                    }
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => {
                tracing::warn!("virtual COBOTTA: accept: {e}");
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    }
    for c in clients {
        let _ = c.join();
    }
}

/// A client went: if it held the arm, the controller halts it and frees it.
fn disconnected(state: &Mutex<State>, id: u64) {
    let Ok(mut s) = state.lock() else { return };
    if s.owner.is_none_or(|o| o == id) {
        if s.slave || s.plan.is_some() || s.motor {
            s.halt("connection lost");
        }
        s.slave = false;
        s.motor = false;
        s.armed = false;
        s.error_stop = false;
        s.owner = None;
    }
    s.note("disconnected");
}

/// Calls that move or configure the arm: only its owner may make them.
fn needs_arm(req: &Packet) -> bool {
    match Func::from_id(req.id) {
        Some(Func::RobotMove) => true,
        Some(Func::RobotExecute | Func::ControllerExecute) => matches!(
            req.args.get(1).and_then(Variant::as_str),
            Some(
                "TakeArm"
                    | "GiveArm"
                    | "Motor"
                    | "ExtSpeed"
                    | "slvChangeMode"
                    | "slvMove"
                    | "HandMoveA"
                    | "HandMoveH"
            )
        ),
        _ => false,
    }
}

/// Whole packets out of a byte stream read with a short timeout: bytes of a packet split by a
/// pause stay in the buffer until the rest arrives. The buffer never exceeds one packet's
/// declared length (itself bounded by the codec).
#[derive(Default)]
struct PacketReader {
    buf: Vec<u8>,
}

impl PacketReader {
    fn poll(&mut self, stream: &mut TcpStream) -> Result<Option<Packet>, WireError> {
        loop {
            if let Some(p) = self.take()? {
                return Ok(Some(p));
            }
            let want = if self.buf.len() < 5 {
                5 - self.buf.len()
            } else {
                packet_len(&self.buf)? - self.buf.len()
            };
            let mut chunk = vec![0u8; want.min(64 << 10)];
            match read_some(stream, &mut chunk)? {
                Some(n) => self.buf.extend_from_slice(&chunk[..n]),
                None => return Ok(None),
            }
        }
    }

    fn take(&mut self) -> Result<Option<Packet>, CodecError> {
        if self.buf.len() < 5 {
            return Ok(None);
        }
        let len = packet_len(&self.buf)?;
        if self.buf.len() < len {
            return Ok(None);
        }
        let p = Packet::decode(&self.buf[..len]);
        self.buf.drain(..len);
        p.map(Some)
    }
}

/// Serve one connection until it closes, fails, idles out, or a fault plan ends it.
fn serve(mut stream: TcpStream, id: u64, state: &Mutex<State>, opts: &Options, stop: &AtomicBool) {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_nodelay(true);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
    let _ = stream.set_write_timeout(Some(WRITE_TIMEOUT));
    let mut reader = PacketReader::default();
    let mut last_packet = Instant::now();
    let mut slv_moves = 0u64;
    let mut fail_seen = 0u64;
    let mut stalled = false;
    while !stop.load(Ordering::Relaxed) {
        let req = match reader.poll(&mut stream) {
            Ok(Some(p)) => p,
            Ok(None) => {
                if last_packet.elapsed() > IDLE_TIMEOUT {
                    if let Ok(mut s) = state.lock() {
                        s.note(format!(
                            "dropped an idle client (no packet for {IDLE_TIMEOUT:?})"
                        ));
                    }
                    return;
                }
                continue;
            }
            Err(WireError::Closed) => return,
            Err(e) => {
                tracing::warn!("virtual COBOTTA: {e}; dropping the connection");
                if let Ok(mut s) = state.lock() {
                    s.note(format!("dropped a client: {e}"));
                }
                return;
            }
        };
        last_packet = Instant::now();
        if stalled {
            // A frozen controller: packets vanish, the watchdog is not fed.
            continue;
        }
        let Ok(mut s) = state.lock() else { return };
        let name = call_name(&req);
        // Only the arm's owner feeds the watchdog (a second client's Robot_Halt does not).
        if s.owner.is_none_or(|o| o == id) {
            s.last_packet = Instant::now();
        }
        s.note(name.clone());
        if needs_arm(&req) && s.owner.is_some_and(|o| o != id) {
            s.note(format!("refused {name}: the arm is held by another client"));
            drop(s);
            if !reply(&mut stream, req.serial, E_INVALID_STATE, vec![]) {
                return;
            }
            continue;
        }
        if let Some((pat, nth, h)) = &opts.faults.fail
            && name.contains(pat.as_str())
        {
            fail_seen += 1;
            if fail_seen == *nth {
                s.note(format!("fault: answering {name} with an error"));
                drop(s);
                if !reply(&mut stream, req.serial, *h, vec![]) {
                    return;
                }
                continue;
            }
        }
        if name.contains("slvMove") {
            slv_moves += 1;
            if let Some((from, how)) = &opts.faults.misbehave
                && slv_moves >= *from
            {
                match how {
                    Misbehave::KeepaliveFlood => {
                        s.note("fault: keep-alive flood");
                        drop(s);
                        while !stop.load(Ordering::Relaxed)
                            && reply(&mut stream, req.serial, S_EXECUTING, vec![])
                            && peer_stays(&stream, Duration::from_millis(20))
                        {
                        }
                        return;
                    }
                    Misbehave::WrongSerial => {
                        s.note("fault: answering with a wrong serial");
                        drop(s);
                        if !reply(&mut stream, req.serial.wrapping_add(1), S_OK, vec![]) {
                            return;
                        }
                        continue;
                    }
                    Misbehave::Trickle => {
                        s.note("fault: trickling the answer");
                        drop(s);
                        for b in Packet::new(req.serial, S_OK, vec![]).encode() {
                            if stop.load(Ordering::Relaxed)
                                || stream.write_all(&[b]).is_err()
                                || !peer_stays(&stream, Duration::from_millis(400))
                            {
                                return;
                            }
                        }
                        continue;
                    }
                    Misbehave::ReportPosition(_) => {
                        if slv_moves == *from {
                            s.note("fault: reporting a false position");
                        }
                    }
                }
            }
            if opts.faults.drop_after_slv_moves == Some(slv_moves) {
                s.note("fault: dropping the connection");
                let _ = stream.shutdown(std::net::Shutdown::Both);
                return;
            }
            if opts.faults.stall_after_slv_moves == Some(slv_moves) {
                s.note("fault: stalling");
                stalled = true;
                continue;
            }
        }
        let is_move = Func::from_id(req.id) == Some(Func::RobotMove);
        let (h, mut out) = dispatch(&mut s, &req);
        if h == S_OK {
            match (Func::from_id(req.id), name.as_str()) {
                (Some(Func::RobotExecute), "Robot_Execute \"TakeArm\"") => s.owner = Some(id),
                (Some(Func::RobotExecute), "Robot_Execute \"GiveArm\"") => s.owner = None,
                (Some(Func::RobotMove), _) => s.plan_aborted = false,
                _ => {}
            }
        }
        if name.contains("slvMove") && h == S_OK {
            if let Some(sp) = s.setpoint {
                if s.slave_targets.len() >= SLAVE_TARGETS_KEPT {
                    s.slave_targets.pop_front();
                }
                s.slave_targets.push_back(sp.to);
            }
            if let Some((from, Misbehave::ReportPosition([x, y, z]))) = &opts.faults.misbehave
                && slv_moves >= *from
            {
                out = vec![Variant::R8Array(vec![*x, *y, *z, 180.0, 0.0, 0.0, 5.0])];
            }
        }
        drop(s);
        let mut h = h;
        if is_move && h == S_OK {
            // Keep-alives while the arm travels, then the final answer: an error if a halt
            // (watchdog, the backing rig refusing a set-point, Robot_Halt) cut the move short.
            let mut last = Instant::now();
            loop {
                std::thread::sleep(Duration::from_millis(5));
                let Ok(mut s) = state.lock() else { return };
                if stop.load(Ordering::Relaxed) {
                    h = E_FAIL;
                    break;
                }
                if s.plan.is_none() {
                    if s.plan_aborted {
                        h = E_FAIL;
                    }
                    break;
                }
                s.last_packet = Instant::now();
                drop(s);
                if last.elapsed() >= Duration::from_millis(50) {
                    last = Instant::now();
                    if !reply(&mut stream, req.serial, S_EXECUTING, vec![]) {
                        return;
                    }
                }
            }
        }
        if !reply(&mut stream, req.serial, h, out) {
            return;
        }
    }
}

/// Wait `d`, watching for the peer closing its end (so a misbehaving server lets go of a client
/// that gave up at once); false if it did.
fn peer_stays(stream: &TcpStream, d: Duration) -> bool {
    let until = Instant::now() + d;
    let mut b = [0u8; 1];
    while Instant::now() < until {
        let _ = stream.set_read_timeout(Some(Duration::from_millis(10)));
        match stream.peek(&mut b) {
            Ok(0) => return false,
            Err(e)
                if !matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return false;
            }
            // Data (a request ignored while misbehaving) or nothing yet.
            Ok(_) => std::thread::sleep(Duration::from_millis(10)),
            Err(_) => {}
        }
    }
    let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
    true
}

fn reply(stream: &mut TcpStream, serial: u16, hresult: i32, args: Vec<Variant>) -> bool {
    stream
        .write_all(&Packet::new(serial, hresult, args).encode())
        .is_ok()
}
