//! Campaign records under `recordings/campaigns/NAME/`: append-only, resumable, replayable.
//! (Issue 5 — not built yet.)
