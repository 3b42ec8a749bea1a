//! ffpick — vision-sensorless bin picking with compliant F-Fingers (Ohara, Koyama, Harada).
//!
//! The layers, innermost first (each uses only the ones above it in this list):
//!
//! - **Pure core** — no terminal, serial, network or physics: [`pose`], [`rng`], [`hashing`],
//!   [`sync`] (the poison-tolerant lock), [`fsio`] (the bounded reader of outside files, the
//!   shared `FileError`, advisory locks), [`halt`] (the halt-now request), [`sensor`],
//!   [`trapezoid`], [`profile`] (also reads its TOML file), [`control`], [`grasp`], [`motion`],
//!   [`movestop`], [`trace`], [`counting`], [`bin_check`],
//!   [`estimate`] (also reads and writes its model file), [`pipeline`], [`campaign`] (runner and
//!   Table II statistics), [`safety`].
//! - **Rig traits and wrappers**: [`rig`] (with [`forward_rig!`]); [`rigs`] opens the profile's
//!   rig behind [`safety::Guarded`] (and holds [`rigs::kinematic`], the physics-free arm).
//! - **Edges**: [`sim`] (rapier3d), [`hw`] (b-CAP COBOTTA, TK-01 serial, virtual COBOTTA),
//!   [`dataset`] and [`records`] (the dataset and campaign-record files), [`clock`] (wall time
//!   for labels and names).
//! - **Application layer**: [`app`] — capture in every mode, discard, add a campaign's picks,
//!   train and save, save a profile, start a campaign record — the work the CLI and the TUI
//!   share; [`tune`] (gain search on simulated campaigns) and [`bench`](mod@bench) (speed
//!   measurements), run by the CLI.
//! - **Front-ends**: [`tui`] (ratatui) and the binary (`src/main.rs`, `src/cli/`): arguments or
//!   keys in, [`app`] calls, their own rendering out.

pub mod app;
pub mod bench;
pub mod bin_check;
pub mod campaign;
pub mod clock;
pub mod control;
pub mod counting;
pub mod dataset;
pub mod estimate;
pub mod fsio;
pub mod grasp;
pub mod halt;
pub mod hashing;
pub mod hw;
pub mod identify;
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
