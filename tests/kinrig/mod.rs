//! Moved to `tests/common/pile_rig.rs` (the pile rig, renamed from `KinRig`). This shim keeps
//! `mod kinrig;` in tests/teach.rs compiling until teach.rs says `mod common;` and
//! `use common::pile_rig::{FreqEstimator, PileRig, small_campaign};` — then delete this folder.
#![allow(unused_imports)]

#[path = "../common/mod.rs"]
mod common;

pub use common::pile_rig::{FreqEstimator, PileRig as KinRig, small_campaign as small};
pub use common::profile;
