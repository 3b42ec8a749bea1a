//! `ffpick bench`: measured speed of the control step, estimation, simulation and campaigns.
//! (Issue 8 — not built yet.)
