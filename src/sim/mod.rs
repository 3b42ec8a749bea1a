//! The simulated rig: a rapier3d bin of bolts, the F-Finger gripper and the TK-01 readout.
//! (Issue 3 — not built yet.)
