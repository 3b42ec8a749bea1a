//! Integration tests, one binary per area (each binary links the whole crate once):
//! the pick pipeline on the pile rig and the sim, the guarded rig, teaching, properties of parsers and readers.

#[path = "../common/mod.rs"]
mod common;

mod pipeline_emptied_grip;
mod pipeline_lift_close;
mod pipeline_pile_rig;
mod pipeline_travel;
mod properties;
mod rigs_guarded;
mod teach;
