//! b-CAP: the DENSO ORiN binary protocol over TCP. [`codec`] is pure bytes; [`client`] adds the
//! socket, serial numbers, timeouts and S_EXECUTING keep-alives; [`wire`] reads whole packets off a
//! stream for both the client and the virtual COBOTTA.

pub mod client;
pub mod codec;
pub mod wire;

pub use client::{BcapClient, BcapError};
pub use codec::{CodecError, Packet, Variant};

/// HRESULT of a successful reply.
pub const S_OK: i32 = 0;
/// HRESULT of a keep-alive reply: the call is still running, keep waiting.
pub const S_EXECUTING: i32 = 0x0000_0900;
/// E_TIMEOUT-like failure the virtual COBOTTA answers with when told to fail.
pub const E_FAIL: i32 = 0x8000_4005u32 as i32;
/// The controller is not in a state to accept the command.
pub const E_INVALID_STATE: i32 = 0x8320_0000u32 as i32;
/// Unknown function id.
pub const E_NOTIMPL: i32 = 0x8000_4001u32 as i32;
/// Bad argument.
pub const E_INVALIDARG: i32 = 0x8007_0057u32 as i32;

/// The b-CAP functions ffpick calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    ServiceStart,
    ServiceStop,
    ControllerConnect,
    ControllerDisconnect,
    ControllerGetRobot,
    ControllerExecute,
    RobotExecute,
    RobotHalt,
    RobotMove,
    RobotRelease,
}

impl Func {
    pub const ALL: [Func; 10] = [
        Func::ServiceStart,
        Func::ServiceStop,
        Func::ControllerConnect,
        Func::ControllerDisconnect,
        Func::ControllerGetRobot,
        Func::ControllerExecute,
        Func::RobotExecute,
        Func::RobotHalt,
        Func::RobotMove,
        Func::RobotRelease,
    ];

    pub fn id(self) -> i32 {
        match self {
            Func::ServiceStart => 1,
            Func::ServiceStop => 2,
            Func::ControllerConnect => 3,
            Func::ControllerDisconnect => 4,
            Func::ControllerGetRobot => 7,
            Func::ControllerExecute => 17,
            Func::RobotExecute => 64,
            Func::RobotHalt => 70,
            Func::RobotMove => 72,
            Func::RobotRelease => 84,
        }
    }

    pub fn from_id(id: i32) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.id() == id)
    }

    pub fn name(self) -> &'static str {
        match self {
            Func::ServiceStart => "Service_Start",
            Func::ServiceStop => "Service_Stop",
            Func::ControllerConnect => "Controller_Connect",
            Func::ControllerDisconnect => "Controller_Disconnect",
            Func::ControllerGetRobot => "Controller_GetRobot",
            Func::ControllerExecute => "Controller_Execute",
            Func::RobotExecute => "Robot_Execute",
            Func::RobotHalt => "Robot_Halt",
            Func::RobotMove => "Robot_Move",
            Func::RobotRelease => "Robot_Release",
        }
    }
}

/// An HRESULT as the 8 hex digits the DENSO manuals print.
pub fn hresult_hex(h: i32) -> String {
    format!("0x{:08X}", h as u32)
}

pub fn is_failure(h: i32) -> bool {
    h < 0
}
