//! The teach-and-run terminal UI (ratatui).
//! (Issue 6 — not built yet.)
