//! Count estimation: FFT band features, one-vs-one RBF SVM over 0/1/2 bolts, model files.
//! (Issue 4 — not built yet.)
