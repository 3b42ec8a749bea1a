//! The real rig: DENSO COBOTTA over b-CAP, TK-01 sensors over serial, and a virtual COBOTTA.
//! (Issue 7 — not built yet.)
