//! N-trial campaigns and their statistics (paper Table II).
//! (Issue 5 — not built yet.)
