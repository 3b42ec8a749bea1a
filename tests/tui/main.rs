//! Integration tests, one binary per area (each binary links the whole crate once):
//! the TUI: keys, snapshots, the worker, the campaign row, end to end in a pty.

#[path = "../common/mod.rs"]
mod common;
#[path = "../tui_common/mod.rs"]
mod tui_common;

mod tui_campaign_resume;
mod tui_campaign_row;
mod tui_capture_choice;
mod tui_cell;
mod tui_doc_captures;
mod tui_e2e;
mod tui_keys;
mod tui_snapshots;
mod tui_worker;
