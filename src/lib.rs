//! ffpick — vision-sensorless bin picking with compliant F-Fingers (Ohara, Koyama, Harada).
//!
//! Pure core (no terminal, serial or network): [`profile`], [`sensor`], [`control`], [`grasp`],
//! [`pose`], [`trapezoid`], [`motion`], [`movestop`], [`trace`], [`estimate`], [`pipeline`],
//! [`campaign`], [`tune`] (gain search on simulated campaigns); [`sync`] (the poison-tolerant lock).
//! Rig traits and wrappers: [`rig`] (with [`forward_rig!`]); [`rigs`] opens them (and holds
//! [`rigs::kinematic`], the physics-free arm). Edges: [`sim`] (rapier3d), [`hw`] (b-CAP
//! COBOTTA, TK-01 serial), [`dataset`] and [`records`] (files), [`tui`] (ratatui),
//! [`bench`](mod@bench).

pub mod bench;
pub mod campaign;
pub mod clock;
pub mod control;
pub mod counting;
pub mod dataset;
pub mod estimate;
pub mod grasp;
pub mod hashing;
pub mod hw;
pub mod motion;
pub mod movestop;
pub mod pipeline;
pub mod pose;
pub mod profile;
pub mod records;
pub mod rig;
pub mod rigs;
pub mod rng;
pub mod safety;
pub mod sensor;
pub mod sim;
pub mod sync;
pub mod trace;
pub mod trapezoid;
pub mod tui;
pub mod tune;
