//! The real rig: a DENSO COBOTTA over b-CAP ([`bcap`], [`cobotta`]), two TK-01 sensors over
//! serial ([`tk01`]), both behind the [`crate::rig`] traits as [`CobottaRig`]; and a virtual
//! COBOTTA ([`virtual_cobotta`]) that serves the same bytes from any simulated rig.

pub mod bcap;
pub mod cobotta;
pub mod cobotta_rig;
pub mod probe;
pub mod pty;
pub mod realtime;
pub mod signals;
pub mod tk01;
pub mod virtual_cobotta;

pub use cobotta_rig::CobottaRig;

use bcap::BcapError;

#[derive(Debug, thiserror::Error)]
pub enum HwError {
    #[error(transparent)]
    Bcap(#[from] BcapError),
    #[error("profile: {0}")]
    Profile(String),
    #[error("sensor: {0}")]
    Sensor(String),
    #[error("pty: {0}")]
    Pty(String),
    #[error("network: {0}")]
    Net(String),
}

impl From<HwError> for crate::rig::RigError {
    fn from(e: HwError) -> Self {
        match e {
            HwError::Sensor(s) => crate::rig::RigError::Sensor(s),
            other => crate::rig::RigError::Robot(other.to_string()),
        }
    }
}
