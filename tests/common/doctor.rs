//! Helpers of the doctor tests: a controller address nobody listens on, a TK-01 port that never
//! sends a frame, and a workspace box that fits the arm's reach.

use ffpick::hw::pty::Pty;
use ffpick::profile::RawProfile;
use std::net::TcpListener;

/// A loopback address that was just free: connecting to it is refused.
pub fn closed_port() -> String {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    drop(l);
    addr
}

/// A pseudo-terminal nobody writes to (keep it alive while the port is read).
pub fn silent_port() -> Pty {
    Pty::open().unwrap()
}

/// A workspace box around the shipped bins whose farthest corner is within the COBOTTA's reach.
pub fn box_within_reach(raw: &mut RawProfile) {
    raw.safety.workspace_min_mm = [150.0, -150.0, -5.0];
    raw.safety.workspace_max_mm = [300.0, 150.0, 250.0];
}
