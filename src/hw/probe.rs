//! Read-only probes of a real cell for `ffpick doctor`: the controller's b-CAP port, a session
//! that reads the arm and the gripper without taking the arm, and each TK-01 port listened to
//! for a while. Nothing here moves anything.

use super::bcap::{BcapClient, Func, Variant};
use super::cobotta::{from_cobotta, open_handles, parse_pose7};
use super::tk01::{FrameError, Line, LineFramer, parse_frame};
use crate::pose::Pose;
use crate::sensor::Tk01;
use std::io::Read;
use std::net::{TcpStream, ToSocketAddrs};
use std::path::Path;
use std::time::{Duration, Instant};

/// What a read-only session saw, step by step; a step is `None` when an earlier one failed.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionProbe {
    /// A TCP connection to the b-CAP port (how long it took).
    pub reach: Result<Duration, String>,
    /// Service_Start, Controller_Connect, Controller_GetRobot.
    pub session: Option<Result<(), String>>,
    /// CurPos: the hand pose (ffpick's convention) and the arm's figure.
    pub arm: Option<Result<(Pose, i32), String>>,
    /// HandCurPos: the jaw width, mm.
    pub gripper: Option<Result<f64, String>>,
}

/// Probe the controller at `addr` without taking the arm (no TakeArm, no motor).
pub fn probe_session(addr: &str, controller_host: &str, timeout: Duration) -> SessionProbe {
    let mut p = SessionProbe {
        reach: tcp_reach(addr, timeout),
        session: None,
        arm: None,
        gripper: None,
    };
    if p.reach.is_err() {
        return p;
    }
    let mut c = match BcapClient::connect(addr, timeout) {
        Ok(c) => c,
        Err(e) => {
            p.session = Some(Err(e.to_string()));
            return p;
        }
    };
    let (ctrl, robot) = match open_handles(&mut c, controller_host) {
        Ok(h) => h,
        Err(e) => {
            p.session = Some(Err(e.to_string()));
            c.close();
            return p;
        }
    };
    p.session = Some(Ok(()));
    let exec = |c: &mut BcapClient, func, handle: &Variant, cmd: &str| {
        c.call(
            func,
            &format!("{cmd:?}"),
            vec![handle.clone(), Variant::bstr(cmd), Variant::bstr("")],
        )
        .map_err(|e| e.to_string())
    };
    p.arm = Some(
        exec(&mut c, Func::RobotExecute, &robot, "CurPos").and_then(|r| {
            r.first()
                .and_then(parse_pose7)
                .map(|(pose, fig)| (from_cobotta(&pose), fig))
                .ok_or_else(|| "CurPos answered with no 7-vector".to_string())
        }),
    );
    p.gripper = Some(
        exec(&mut c, Func::ControllerExecute, &ctrl, "HandCurPos").and_then(|r| {
            r.first()
                .and_then(Variant::as_f64)
                .ok_or_else(|| "HandCurPos answered with no number".to_string())
        }),
    );
    // Tidy up, best effort.
    let _ = c
        .call(Func::RobotRelease, "", vec![robot])
        .and_then(|_| c.call(Func::ControllerDisconnect, "", vec![ctrl]))
        .and_then(|_| c.call(Func::ServiceStop, "", vec![]));
    c.close();
    p
}

fn tcp_reach(addr: &str, timeout: Duration) -> Result<Duration, String> {
    let sock = addr
        .to_socket_addrs()
        .map_err(|e| format!("{addr} is not an address: {e}"))?
        .next()
        .ok_or_else(|| format!("{addr} resolves to nothing"))?;
    let t0 = Instant::now();
    let s = TcpStream::connect_timeout(&sock, timeout).map_err(|e| format!("{addr}: {e}"))?;
    let took = t0.elapsed();
    let _ = s.shutdown(std::net::Shutdown::Both);
    Ok(took)
}

/// Frames one TK-01 port delivered while listened to.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortListen {
    pub frames_ok: u64,
    pub malformed: u64,
    pub out_of_range: u64,
    /// How long it was listened to, s.
    pub over_s: f64,
}

impl PortListen {
    pub fn rate_hz(&self) -> f64 {
        if self.over_s > 0.0 {
            self.frames_ok as f64 / self.over_s
        } else {
            0.0
        }
    }
}

/// Open `port` at `baud` (the error names the port), then count its frames for `over`.
pub fn listen_port(port: &str, baud: u32, tk: &Tk01, over: Duration) -> Result<PortListen, String> {
    if !Path::new(port).exists() {
        return Err(format!("{port} does not exist"));
    }
    let mut p = serialport::new(port, baud)
        .timeout(Duration::from_millis(20))
        .open()
        .map_err(|e| format!("open {port}: {e}"))?;
    let _ = p.clear(serialport::ClearBuffer::Input);
    let mut out = PortListen::default();
    let mut framer = LineFramer::new();
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    while t0.elapsed() < over {
        let n = match p.read(&mut buf) {
            Ok(n) => n,
            // Timeouts and a pty whose writer went away: nothing this time.
            Err(_) => {
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
        };
        framer.push(&buf[..n], |line| match line {
            Line::TooLong => out.malformed += 1,
            Line::Frame(bytes) => match parse_frame(&bytes, tk) {
                Ok(_) => out.frames_ok += 1,
                Err(FrameError::Malformed(_)) => out.malformed += 1,
                Err(FrameError::OutOfRange(_)) => out.out_of_range += 1,
            },
        });
    }
    out.over_s = t0.elapsed().as_secs_f64();
    Ok(out)
}
