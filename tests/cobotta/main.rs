//! Integration tests, one binary per area (each binary links the whole crate once):
//! the COBOTTA edge: b-CAP codec and client over loopback TCP, TK-01 over pseudo-terminals, the virtual COBOTTA.

#[path = "../common/mod.rs"]
mod common;

mod bcap_client;
mod bcap_codec;
mod cell_first_run;
mod cell_motion;
mod cell_teach;
mod cobotta_campaign;
mod cobotta_chaos;
mod cobotta_cli;
mod cobotta_faults;
mod cobotta_finger_world;
mod cobotta_scored;
mod cobotta_sim;
mod cobotta_virtual;
mod doctor;
mod grip_width;
mod lateness;
mod serial_tk01;
mod sim_cobotta_links;
mod truth_scoring;
mod virtual_cobotta_server;
mod watchdog_campaign;
