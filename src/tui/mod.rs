//! The teach-and-run terminal UI (ratatui): Live, Gains, Capture, Train and Campaign panes.
//!
//! Shape: keys become [`action::Action`]s ([`keymap::map_key`]); [`update::update`] changes the
//! state; [`ui::draw`] reads it. The rig (behind [`rig_handle::SharedRig`]) and the long jobs run
//! on worker threads ([`worker`]) behind the [`services::Services`] seam, whose real side
//! ([`library_services`]) calls the application layer (`crate::app`) as the CLI does, and report through one
//! [`event::AppEvent`] channel with plain [`view`] data; the run loop ([`run::run_loop`]) is
//! generic over the ratatui backend, so tests drive it on a `TestBackend`. Files are read and
//! written by the application layer and the library, never by TUI code itself.

pub mod action;
pub mod app;
pub mod apply;
pub mod binmap;
pub mod cell;
pub mod cell_state;
pub mod event;
pub mod keymap;
pub mod library_services;
pub mod messages;
pub mod pacing;
pub mod repeats;
pub mod rig_handle;
pub mod run;
pub mod services;
pub mod shared;
pub mod spectrum;
pub mod state;
pub mod tuning;
pub mod ui;
pub mod update;
pub mod view;
pub mod worker;

pub use app::{Action, App, Command, Pane};
pub use apply::{apply_event, live_l2};
pub use event::AppEvent;
pub use keymap::map_key;
/// The old name of [`library_services`], kept while branches that use it merge.
#[doc(hidden)]
pub use library_services as real;
pub use run::{handle_event, run, run_loop};
pub use services::Services;
pub use update::update;
