//! Datasets of labelled move-and-stop traces under `recordings/datasets/NAME/`.
//! (Issue 4 — not built yet.)
