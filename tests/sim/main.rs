//! Integration tests, one binary per area (each binary links the whole crate once):
//! the simulated rig's physics: ringing, holds, the pile, Eq. 1-5 signs, the rig contract.

#[path = "../common/mod.rs"]
mod common;

mod sim_api;
mod sim_finger_world;
mod sim_hold;
mod sim_identify;
mod sim_pick_grasps;
mod sim_pile;
mod sim_ringing;
mod sim_seating;
mod sim_signs;
mod sim_tare;
