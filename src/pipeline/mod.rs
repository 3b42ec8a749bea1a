//! The pick → detect → estimate → place state machine on the rig traits (paper Fig. 1).
//! (Issue 5 — not built yet.)
