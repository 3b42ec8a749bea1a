//! Timing helpers for `ffpick bench` (wall-clock lives here, never in the rig's logic).
