//! The hidden cell: a world profile W that differs from the client's profile as a real cell
//! differs from its typed-in numbers, a virtual COBOTTA serving W, and scratch folders.

use std::path::PathBuf;

/// An empty scratch folder for test `name` under the target dir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("world-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
